#include "ropetrack/estimator/perception/segmentation.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace ropetrack::perception {

bool SegmentationOptions::check_fields(std::string* error) const {
  if (value_min > value_max) {
    if (error) *error = "value_min: must not exceed value_max";
    return false;
  }
  if (depth_min_mm >= depth_max_mm) {
    if (error) *error = "depth_min_mm: must be below depth_max_mm";
    return false;
  }
  return true;
}

bool hsv_in_range(uint8_t b, uint8_t g, uint8_t r, const SegmentationOptions& o) {
  // Same conversion as cv::cvtColor(COLOR_BGR2HSV) for 8-bit images.
  cv::Mat bgr(1, 1, CV_8UC3, cv::Scalar(b, g, r));
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  const cv::Vec3b p = hsv.at<cv::Vec3b>(0, 0);
  const int h = p[0], s = p[1], v = p[2];
  const bool hue_ok = o.hue_min <= o.hue_max ? (h >= o.hue_min && h <= o.hue_max) : (h >= o.hue_min || h <= o.hue_max);
  return hue_ok && s >= o.saturation_min && v >= o.value_min && v <= o.value_max;
}

ColorSegmenter::ColorSegmenter(const SegmentationOptions& options) : options_(options), lut_(32 * 32 * 32) {
  // Build the table by converting all cell centres at once.
  cv::Mat centres(1, 32 * 32 * 32, CV_8UC3);
  for (int b = 0; b < 32; ++b)
    for (int g = 0; g < 32; ++g)
      for (int r = 0; r < 32; ++r)
        centres.at<cv::Vec3b>(0, (b << 10) | (g << 5) | r) = cv::Vec3b(
            static_cast<uint8_t>(b * 8 + 4), static_cast<uint8_t>(g * 8 + 4), static_cast<uint8_t>(r * 8 + 4));
  cv::Mat hsv;
  cv::cvtColor(centres, hsv, cv::COLOR_BGR2HSV);
  const auto& o = options_;
  for (int i = 0; i < hsv.cols; ++i) {
    const cv::Vec3b p = hsv.at<cv::Vec3b>(0, i);
    const int h = p[0], s = p[1], v = p[2];
    const bool hue_ok =
        o.hue_min <= o.hue_max ? (h >= o.hue_min && h <= o.hue_max) : (h >= o.hue_min || h <= o.hue_max);
    lut_[i] = hue_ok && s >= o.saturation_min && v >= o.value_min && v <= o.value_max;
  }
}

void ColorSegmenter::segment(const cv::Mat& bgr, const cv::Mat& depth_mm, cv::Mat& mask) const {
  segment(bgr, depth_mm, cv::Mat(), mask);
}

void ColorSegmenter::segment(const cv::Mat& bgr, const cv::Mat& depth_mm, const cv::Mat& gate, cv::Mat& mask) const {
  CV_Assert(bgr.type() == CV_8UC3);
  const bool use_depth = !depth_mm.empty();
  if (use_depth) CV_Assert(depth_mm.type() == CV_16UC1 && depth_mm.size() == bgr.size());
  const bool gated = !gate.empty();
  if (gated) CV_Assert(gate.type() == CV_8UC1 && gate.size() == bgr.size());
  mask.create(bgr.size(), CV_8UC1);
  const auto dmin = static_cast<uint16_t>(std::min(options_.depth_min_mm, 65535));
  const auto dmax = static_cast<uint16_t>(std::min(options_.depth_max_mm, 65535));
  auto classify = [&](const uint8_t* c, const uint16_t* d, int x) -> uint8_t {
    const bool color = lut_[cell(c[3 * x], c[3 * x + 1], c[3 * x + 2])] != 0;
    if (!use_depth) return color ? 255 : 0;
    return !color ? 0 : (d[x] >= dmin && d[x] <= dmax) ? 255 : (d[x] == 0 ? kRopeColorNoDepth : 0);
  };
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* c = bgr.ptr<uint8_t>(y);
    const uint16_t* d = use_depth ? depth_mm.ptr<uint16_t>(y) : nullptr;
    uint8_t* m = mask.ptr<uint8_t>(y);
    if (!gated) {
      for (int x = 0; x < bgr.cols; ++x) m[x] = classify(c, d, x);
      continue;
    }
    const uint8_t* g = gate.ptr<uint8_t>(y);
    int x = 0;
    // Eight gate bytes at a time: most of a row is background, skipped without a lookup.
    for (; x + 8 <= bgr.cols; x += 8) {
      uint64_t word;
      std::memcpy(&word, g + x, sizeof word);
      if (word == 0) {
        std::memset(m + x, 0, 8);
        continue;
      }
      for (int k = x; k < x + 8; ++k) m[k] = g[k] ? classify(c, d, k) : 0;
    }
    for (; x < bgr.cols; ++x) m[x] = g[x] ? classify(c, d, x) : 0;
  }
}

}  // namespace ropetrack::perception
