#include "ropetrack/estimator/perception/colour_survey.hpp"

#include <algorithm>
#include <array>

#include <opencv2/imgproc.hpp>

namespace ropetrack::perception {
namespace {

constexpr int kHues = 180;
constexpr int kWindow = 10;
constexpr int kMinSaturation = 60, kMinValue = 50;

int wrap(int hue) { return ((hue % kHues) + kHues) % kHues; }

// The value below which `fraction` of the histogram lies (0..size-1).
int percentile(const std::vector<long>& histogram, double fraction) {
  long total = 0;
  for (int c : histogram) total += c;
  const double target = fraction * static_cast<double>(total);
  long seen = 0;
  for (size_t i = 0; i < histogram.size(); ++i) {
    seen += histogram[i];
    if (static_cast<double>(seen) >= target && seen > 0) return static_cast<int>(i);
  }
  return static_cast<int>(histogram.size()) - 1;
}

}  // namespace

void ColourHistogram::add(const cv::Mat& bgr, const cv::Mat& foreground, const cv::Mat& rope_mask) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || foreground.type() != CV_8UC1 || foreground.size() != bgr.size() ||
      rope_mask.type() != CV_8UC1 || rope_mask.size() != bgr.size())
    return;
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* fg = foreground.ptr<uint8_t>(y);
    const uint8_t* rope = rope_mask.ptr<uint8_t>(y);
    const cv::Vec3b* px = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (!fg[x]) continue;
      ++foreground_;
      rope_ += rope[x] != 0;
      if (px[x][1] < kMinSaturation || px[x][2] < kMinValue) continue;
      ++coloured_;
      ++hue_[px[x][0]];
      ++saturation_[static_cast<size_t>(px[x][0]) * 256 + px[x][1]];
    }
  }
}

ColourSurvey ColourHistogram::survey(const SegmentationOptions& current) const {
  ColourSurvey out;
  out.proposed = current;
  out.foreground_pixels = foreground_;
  out.rope_colour_pixels = rope_;
  out.coloured_pixels = coloured_;
  if (coloured_ == 0) return out;
  const std::vector<long>& hue = hue_;

  // Windows of 10 hues, the fullest first, none overlapping a chosen one.
  std::array<bool, kHues> taken{};
  for (int pick = 0; pick < 3; ++pick) {
    int best = -1;
    long best_count = 0;
    for (int start = 0; start < kHues; ++start) {
      long count = 0;
      bool free = true;
      for (int k = 0; k < kWindow; ++k) {
        free = free && !taken[static_cast<size_t>(wrap(start + k))];
        count += hue[static_cast<size_t>(wrap(start + k))];
      }
      if (free && count > best_count) best = start, best_count = count;
    }
    const double share = static_cast<double>(best_count) / static_cast<double>(coloured_);
    if (best < 0 || share < 0.05) break;
    for (int k = 0; k < kWindow; ++k) taken[static_cast<size_t>(wrap(best + k))] = true;
    HueShare window;
    window.hue_min = best;
    window.hue_max = wrap(best + kWindow - 1);
    window.share = share;
    out.dominant_hues.push_back(window);
  }
  if (out.dominant_hues.empty()) return out;

  for (HueShare& window : out.dominant_hues) propose(window, current);
  out.proposed = out.dominant_hues.front().proposed;
  out.proposed_share = out.dominant_hues.front().proposed_share;
  return out;
}

void ColourHistogram::propose(HueShare& window, const SegmentationOptions& current) const {
  // The hues within 10 of the window, unrolled so the range may wrap through red.
  const int first = window.hue_min - kWindow;
  std::vector<long> near(3 * kWindow, 0);
  std::vector<long> near_saturation(256, 0);
  for (int k = 0; k < 3 * kWindow; ++k) {
    const auto h = static_cast<size_t>(wrap(first + k));
    near[static_cast<size_t>(k)] = hue_[h];
    for (size_t sat = 0; sat < 256; ++sat) near_saturation[sat] += saturation_[h * 256 + sat];
  }
  window.proposed = current;
  window.proposed.hue_min = wrap(first + percentile(near, 0.02) - 3);
  window.proposed.hue_max = wrap(first + percentile(near, 0.98) + 3);
  const int saturation_p5 = std::max(0, percentile(near_saturation, 0.05) - 10);
  window.proposed.saturation_min = std::min(current.saturation_min, std::max(saturation_p5, kMinSaturation));
  long taken_pixels = 0;
  const SegmentationOptions& p = window.proposed;
  for (int h = 0; h < kHues; ++h) {
    const bool in_range = p.hue_min <= p.hue_max ? h >= p.hue_min && h <= p.hue_max : h >= p.hue_min || h <= p.hue_max;
    if (!in_range) continue;
    for (int sat = p.saturation_min; sat < 256; ++sat)
      taken_pixels += saturation_[static_cast<size_t>(h) * 256 + static_cast<size_t>(sat)];
  }
  window.proposed_share = static_cast<double>(taken_pixels) / static_cast<double>(coloured_);
}

ColourSurvey survey_colours(const cv::Mat& bgr, const cv::Mat& foreground, const cv::Mat& rope_mask,
                            const SegmentationOptions& current) {
  ColourHistogram histogram;
  histogram.add(bgr, foreground, rope_mask);
  return histogram.survey(current);
}

}  // namespace ropetrack::perception
