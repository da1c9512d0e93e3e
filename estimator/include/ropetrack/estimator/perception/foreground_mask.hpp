#pragma once
// Background model from the first K frames and the foreground mask of a frame (paper III.A, Fig. 3:
// "the foreground mask is constructed by subtracting background from frame t"), eroded so that the
// mask errs towards false negatives: a recovered point may be dropped, but none is invented.
#include <string>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/params.hpp"

namespace ropetrack::perception {

struct BackgroundOptions {
  int frames = 10;  ///< K: frames averaged into the background
  /// A pixel is foreground when it is nearer than the background by more than
  /// depth_threshold_mm + depth_threshold_per_m2_mm * z² (Kinect noise grows with z²) ...
  int depth_threshold_mm = 12;
  double depth_threshold_per_m2_mm = 6.0;
  /// ... or its colour differs from the background's by more than this (sum of |ΔB|+|ΔG|+|ΔR|).
  int color_threshold = 60;
  int erosion_px = 2;  ///< erosion radius (square kernel of 2r+1)
  int max_background_invalid_percent = 90;  ///< refuse a background with more invalid depth
  /// Rope pixels must also differ from the background (before erosion): an object of the rope's
  /// colour already on the table during background capture is never taken for the rope.
  bool rope_must_be_foreground = true;

  template <class V>
  void visit(V& v) {
    v("frames", frames, "frames averaged into the background at start-up (K)", 1, 1000);
    v("depth_threshold_mm", depth_threshold_mm, "foreground if nearer than background by this (mm) ...", 1, 1000);
    v("depth_threshold_per_m2_mm", depth_threshold_per_m2_mm, "... plus this times z² (mm per m²), for depth noise",
      0.0, 100.0);
    v("color_threshold", color_threshold, "or if |dB|+|dG|+|dR| to the background exceeds this", 1, 765);
    v("erosion_px", erosion_px, "erosion radius of the foreground mask, pixels (false negatives over false positives)",
      0, 20);
    v("max_background_invalid_percent", max_background_invalid_percent,
      "a background with more invalid depth pixels is refused", 1, 100);
    v("rope_must_be_foreground", rope_must_be_foreground,
      "ignore rope-coloured pixels that match the background (objects present at start-up)", false, true);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

enum class BackgroundStatus { kCapturing, kReady, kRejected };

/// Per-pixel mean colour and mean valid depth of the first K frames.
class BackgroundModel {
 public:
  explicit BackgroundModel(const BackgroundOptions& options);
  /// Adds a frame while capturing; returns kReady once K frames are in. A frame of another size
  /// than the first one is ignored (returns kRejected, `error` says why).
  BackgroundStatus add(const cv::Mat& bgr, const cv::Mat& depth_mm, std::string* error = nullptr);
  bool ready() const { return ready_; }
  int frames_added() const { return count_; }
  void reset();

  const cv::Mat& mean_bgr() const { return mean_bgr_; }  ///< CV_8UC3
  const cv::Mat& mean_depth_mm() const { return mean_depth_; }  ///< CV_16UC1, 0 = never valid
  cv::Size size() const { return mean_bgr_.size(); }

  /// Foreground mask (CV_8UC1, 255 = something not in the background), eroded. Requires ready()
  /// and images of the background's size.
  void foreground(const cv::Mat& bgr, const cv::Mat& depth_mm, cv::Mat& mask) const;
  /// The last foreground mask before erosion.
  const cv::Mat& raw_foreground() const { return raw_; }

 private:
  BackgroundOptions options_;
  cv::Mat sum_bgr_;  // CV_32SC3
  cv::Mat sum_depth_;  // CV_32SC1
  cv::Mat count_depth_;  // CV_16UC1
  cv::Mat mean_bgr_, mean_depth_;
  cv::Mat depth_threshold_;  // CV_16UC1, mm, per pixel (65535: no background depth)
  cv::Mat kernel_;
  mutable cv::Mat raw_;  // scratch, reused between frames
  int count_ = 0;
  bool ready_ = false;
};

}  // namespace ropetrack::perception
