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
int percentile(const std::vector<int>& histogram, double fraction) {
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

ColourSurvey survey_colours(const cv::Mat& bgr, const cv::Mat& foreground, const cv::Mat& rope_mask,
                            const SegmentationOptions& current) {
  ColourSurvey out;
  out.proposed = current;
  if (bgr.empty() || bgr.type() != CV_8UC3 || foreground.type() != CV_8UC1 || foreground.size() != bgr.size() ||
      rope_mask.type() != CV_8UC1 || rope_mask.size() != bgr.size())
    return out;
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  std::array<int, kHues> hue{};
  // Saturation per hue, so the proposal can look at the pixels of its own hues only.
  std::vector<std::array<int, 256>> saturation(kHues, std::array<int, 256>{});
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* fg = foreground.ptr<uint8_t>(y);
    const uint8_t* rope = rope_mask.ptr<uint8_t>(y);
    const cv::Vec3b* px = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (!fg[x]) continue;
      ++out.foreground_pixels;
      out.rope_colour_pixels += rope[x] != 0;
      if (px[x][1] < kMinSaturation || px[x][2] < kMinValue) continue;
      ++out.coloured_pixels;
      ++hue[px[x][0]];
      ++saturation[px[x][0]][px[x][1]];
    }
  }
  if (out.coloured_pixels == 0) return out;

  // Windows of 10 hues, the fullest first, none overlapping a chosen one.
  std::array<bool, kHues> taken{};
  for (int pick = 0; pick < 3; ++pick) {
    int best = -1, best_count = 0;
    for (int start = 0; start < kHues; ++start) {
      int count = 0;
      bool free = true;
      for (int k = 0; k < kWindow; ++k) {
        free = free && !taken[static_cast<size_t>(wrap(start + k))];
        count += hue[static_cast<size_t>(wrap(start + k))];
      }
      if (free && count > best_count) best = start, best_count = count;
    }
    const double share = static_cast<double>(best_count) / out.coloured_pixels;
    if (best < 0 || share < 0.05) break;
    for (int k = 0; k < kWindow; ++k) taken[static_cast<size_t>(wrap(best + k))] = true;
    out.dominant_hues.push_back({best, wrap(best + kWindow - 1), share});
  }
  if (out.dominant_hues.empty()) return out;

  // The proposal: the hues within 10 of the largest window, unrolled so the range may wrap.
  const int first = out.dominant_hues.front().hue_min - kWindow;
  std::vector<int> near(3 * kWindow, 0);
  std::vector<int> near_saturation(256, 0);
  for (int k = 0; k < 3 * kWindow; ++k) {
    const auto h = static_cast<size_t>(wrap(first + k));
    near[static_cast<size_t>(k)] = hue[h];
    for (int s = 0; s < 256; ++s) near_saturation[static_cast<size_t>(s)] += saturation[h][static_cast<size_t>(s)];
  }
  out.proposed.hue_min = wrap(first + percentile(near, 0.02) - 3);
  out.proposed.hue_max = wrap(first + percentile(near, 0.98) + 3);
  const int saturation_p5 = std::max(0, percentile(near_saturation, 0.05) - 10);
  out.proposed.saturation_min = std::min(current.saturation_min, std::max(saturation_p5, kMinSaturation));
  return out;
}

}  // namespace ropetrack::perception
