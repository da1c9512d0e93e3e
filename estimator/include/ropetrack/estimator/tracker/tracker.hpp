#pragma once
// The closed loop of the paper's Fig. 1: segmentation → foreground mask → recovery (Alg. 1) →
// downsampling → SPR warm-started from the simulated rope → resampling / inextensibility → IK →
// feedback linearization → Bullet → state (also the next prior).
//
// Phases (docs/design.md, "Phases"): capturing the background (CAPTURING_BACKGROUND, first K
// frames) → acquiring (INITIALIZING until a rope-like cloud is seen) → tracking (TRACKING / OCCLUDED
// by per-node visibility; LOST on a frame the image contradicts) → acquiring again after
// `lost_frames` bad frames (published LOST until the rope is clearly visible and re-initialised).
// Deterministic for a given input and config; only the timings vary.
#include <memory>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/tracker/track_result.hpp"
#include "ropetrack/estimator/tracker/tracker_config.hpp"

namespace ropetrack::tracker {

class Tracker {
 public:
  /// Throws std::invalid_argument naming the bad key when `config` is invalid.
  explicit Tracker(const TrackerConfig& config);
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;

  /// Never throws for a bad frame: a status and a diagnosis in the result instead (out of memory
  /// is thrown on).
  TrackResult step(const RgbdFrame& frame);
  void reset();  ///< back to CAPTURING_BACKGROUND
  const TrackerConfig& config() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// Rope-like clusters of a cloud: Euclidean clusters (linking distance `link`), kept when longer
/// than `min_length` (geodesic extent) and thinner than `max_width` on average (area / length).
/// Returns the indices of the kept points (in order). Used to refuse blobs and boxes of the rope's
/// colour at initialisation.
std::vector<int> rope_like_points(const Eigen::MatrixX3d& cloud, double link, double min_length, double max_width);

}  // namespace ropetrack::tracker
