#pragma once
// Point-cloud recovery, the paper's Algorithm 1, per pixel on the image grid:
//   keep a pixel if the rope is seen there now (colour filter and valid depth);
//   else keep the previous *recovered* point at that pixel if the foreground mask says something
//   is there (an occluder: the rope is hidden, not gone);
//   else discard it (the background shows through: the rope moved away).
// The state is two images (label and depth), so the previous recovered cloud costs no search.
//
// One addition to Algorithm 1: a rope is one connected curve, so a recovered (hidden) piece must
// touch the rope seen now. When the rope slides out from under a still occluder, the piece kept
// under it no longer meets the visible rope at the occluder's edge; Algorithm 1 alone would keep
// that ghost for as long as the occluder stays. Recovered connected components farther than
// `connection_px` from every observed pixel are dropped (unless nothing is observed at all: a
// rope fully covered keeps its history).
#include <cstdint>
#include <functional>
#include <string>

#include <Eigen/Core>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/params.hpp"

namespace ropetrack::perception {

struct RecoveryOptions {
  bool enabled = true;  ///< false: the raw colour-filtered cloud (the ablation of Fig. 5)
  /// A recovered point not re-observed for this many frames is dropped (0 = never, as in the paper).
  int max_age_frames = 0;
  /// A recovered piece must come this close (pixels) to the observed rope (0 = no such check).
  int connection_px = 4;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "keep occluded rope points from the previous recovered cloud (Algorithm 1)", false, true);
    v("max_age_frames", max_age_frames, "drop a recovered point after this many frames unseen (0 = never)", 0, 100000);
    v("connection_px", connection_px,
      "drop recovered pieces farther than this from the observed rope, pixels (0 = off)", 0, 100);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// Pixel labels of the recovered cloud.
enum PixelSource : uint8_t { kPixelNone = 0, kPixelObserved = 1, kPixelRecovered = 2 };

struct RecoveryCounts {
  int observed = 0;  ///< rope pixels seen in this frame
  int recovered = 0;  ///< pixels kept from the previous recovered cloud (occluded)
  int discarded = 0;  ///< previous pixels dropped (not seen, not occluded)
};

class CloudRecovery {
 public:
  explicit CloudRecovery(const RecoveryOptions& options) : options_(options) {}

  /// One step of Algorithm 1. `rope_mask` (CV_8UC1, 255 = rope colour with valid depth, any other
  /// non-zero value = rope colour without depth, see ColorSegmenter),
  /// `depth_mm` (CV_16UC1), `foreground` (CV_8UC1, 255 = not background), all the same size.
  /// A size change resets the history.
  RecoveryCounts update(const cv::Mat& rope_mask, const cv::Mat& depth_mm, const cv::Mat& foreground);
  void reset();

  /// Drops recovered (not observed) pixels for which `stale(p, age)` says the back-projected point
  /// p, last observed `age` frames ago (>= 1), is inconsistent with the estimated rope; the tracker
  /// closes the loop with it (a piece left under a still occluder after the rope slid out).
  /// Returns the number dropped.
  int drop_recovered_if(const CameraIntrinsics& intrinsics,
                        const std::function<bool(const Eigen::Vector3d&, int)>& stale);

  /// Per-pixel labels (PixelSource) and depth (mm) of the current recovered cloud.
  const cv::Mat& labels() const { return labels_; }
  const cv::Mat& depth_mm() const { return depth_; }

 private:
  RecoveryOptions options_;
  cv::Mat labels_;  // CV_8UC1, PixelSource
  cv::Mat depth_;  // CV_16UC1
  cv::Mat age_;  // CV_16UC1, frames since the pixel was last observed
  cv::Mat scratch_recovered_, scratch_observed_, scratch_grown_, scratch_components_;  // reused by the connection check
  int drop_unconnected(const cv::Rect& roi, const cv::Mat& rope_mask);
};

}  // namespace ropetrack::perception
