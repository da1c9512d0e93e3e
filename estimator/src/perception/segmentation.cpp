#include "ropetrack/estimator/perception/segmentation.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace ropetrack {

bool SegmentationOptions::is_valid(std::string* error) const {
  if (!validate_options(*this, error)) return false;
  if (value_min > value_max) {
    if (error) *error = "value_min > value_max";
    return false;
  }
  if (depth_min_mm >= depth_max_mm) {
    if (error) *error = "depth_min_mm must be below depth_max_mm";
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
  const bool hue_ok = o.hue_min <= o.hue_max ? (h >= o.hue_min && h <= o.hue_max)
                                             : (h >= o.hue_min || h <= o.hue_max);
  return hue_ok && s >= o.saturation_min && v >= o.value_min && v <= o.value_max;
}

ColorSegmenter::ColorSegmenter(const SegmentationOptions& options) : options_(options), lut_(32 * 32 * 32) {
  // Build the table by converting all cell centres at once.
  cv::Mat centres(1, 32 * 32 * 32, CV_8UC3);
  for (int b = 0; b < 32; ++b)
    for (int g = 0; g < 32; ++g)
      for (int r = 0; r < 32; ++r)
        centres.at<cv::Vec3b>(0, (b << 10) | (g << 5) | r) =
            cv::Vec3b(static_cast<uint8_t>(b * 8 + 4), static_cast<uint8_t>(g * 8 + 4),
                      static_cast<uint8_t>(r * 8 + 4));
  cv::Mat hsv;
  cv::cvtColor(centres, hsv, cv::COLOR_BGR2HSV);
  const auto& o = options_;
  for (int i = 0; i < hsv.cols; ++i) {
    const cv::Vec3b p = hsv.at<cv::Vec3b>(0, i);
    const int h = p[0], s = p[1], v = p[2];
    const bool hue_ok = o.hue_min <= o.hue_max ? (h >= o.hue_min && h <= o.hue_max)
                                               : (h >= o.hue_min || h <= o.hue_max);
    lut_[i] = hue_ok && s >= o.saturation_min && v >= o.value_min && v <= o.value_max;
  }
}

void ColorSegmenter::segment(const cv::Mat& bgr, const cv::Mat& depth_mm, cv::Mat& mask) const {
  CV_Assert(bgr.type() == CV_8UC3);
  const bool use_depth = !depth_mm.empty();
  if (use_depth) CV_Assert(depth_mm.type() == CV_16UC1 && depth_mm.size() == bgr.size());
  mask.create(bgr.size(), CV_8UC1);
  const auto dmin = static_cast<uint16_t>(std::min(options_.depth_min_mm, 65535));
  const auto dmax = static_cast<uint16_t>(std::min(options_.depth_max_mm, 65535));
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* c = bgr.ptr<uint8_t>(y);
    const uint16_t* d = use_depth ? depth_mm.ptr<uint16_t>(y) : nullptr;
    uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, c += 3) {
      const bool color = lut_[cell(c[0], c[1], c[2])] != 0;
      if (!use_depth) {
        m[x] = color ? 255 : 0;
      } else {
        m[x] = !color ? 0 : (d[x] >= dmin && d[x] <= dmax) ? 255 : (d[x] == 0 ? kRopeColorNoDepth : 0);
      }
    }
  }
}

}  // namespace ropetrack
