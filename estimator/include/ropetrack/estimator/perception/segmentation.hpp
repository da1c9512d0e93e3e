#pragma once
// Colour segmentation of the rope in HSV (paper III.A: "a color filter").
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/params.hpp"

namespace ropetrack::perception {

/// Mask value of a rope-coloured pixel without valid depth.
inline constexpr uint8_t kRopeColorNoDepth = 128;

/// HSV thresholds in OpenCV's 8-bit convention (H in [0, 180), S and V in [0, 255]).
/// A hue range with hue_min > hue_max wraps around 0, as red does (e.g. 170..10).
struct SegmentationOptions {
  int hue_min = 170;
  int hue_max = 10;
  int saturation_min = 120;
  int value_min = 50;
  int value_max = 255;
  /// Depth window (mm) of valid rope points; outside it pixels are not rope.
  int depth_min_mm = 300;
  int depth_max_mm = 3000;

  template <class V>
  void visit(V& v) {
    v("hue_min", hue_min, "lower hue bound (OpenCV H, 0..179); > hue_max wraps around 0 (red)", 0, 179);
    v("hue_max", hue_max, "upper hue bound (OpenCV H, 0..179)", 0, 179);
    v("saturation_min", saturation_min, "minimum saturation (0..255)", 0, 255);
    v("value_min", value_min, "minimum value/brightness (0..255)", 0, 255);
    v("value_max", value_max, "maximum value/brightness (0..255)", 0, 255);
    v("depth_min_mm", depth_min_mm, "nearest valid rope depth, mm", 0, 20000);
    v("depth_max_mm", depth_max_mm, "farthest valid rope depth, mm", 1, 20000);
  }
  bool check_fields(std::string* error) const;
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// Classifies BGR colours with a lookup table over 5-bit-per-channel colour cells (32³ entries):
/// one load per pixel instead of an HSV conversion. A cell is "rope" when its centre colour is in
/// the HSV range, so colours within half a cell (4 levels of 255) of a threshold can go either way.
class ColorSegmenter {
 public:
  explicit ColorSegmenter(const SegmentationOptions& options);
  /// mask (CV_8UC1): 255 = rope colour with depth within the window, kRopeColorNoDepth = rope
  /// colour where the depth is invalid (seen, but not back-projectable), 0 = not rope. `depth_mm`
  /// may be empty (colour only: 255/0). Images must be the same size; mask is reallocated only
  /// when the size changes.
  void segment(const cv::Mat& bgr, const cv::Mat& depth_mm, cv::Mat& mask) const;
  /// The same, only where `gate` (CV_8UC1, same size) is non-zero; 0 elsewhere. Equal to
  /// segment() AND gate, without the colour lookup for gated-out pixels (the front end gates by
  /// the raw foreground, which rules out most of an image: the table).
  void segment(const cv::Mat& bgr, const cv::Mat& depth_mm, const cv::Mat& gate, cv::Mat& mask) const;
  bool is_rope_color(uint8_t b, uint8_t g, uint8_t r) const { return lut_[cell(b, g, r)] != 0; }

 private:
  static int cell(uint8_t b, uint8_t g, uint8_t r) { return ((b >> 3) << 10) | ((g >> 3) << 5) | (r >> 3); }
  SegmentationOptions options_;
  std::vector<uint8_t> lut_;
};

/// Reference classification of one colour by the HSV rule (used to build the table and by tests).
bool hsv_in_range(uint8_t b, uint8_t g, uint8_t r, const SegmentationOptions& options);

}  // namespace ropetrack::perception
