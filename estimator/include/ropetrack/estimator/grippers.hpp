#pragma once
// The robot's grippers as input (docs/design.md, "Grippers"): where each gripper's tool centre
// point is and whether it is closed, in the camera optical frame. Sources deliver them with each
// frame (RgbdFrame::grippers), taken from a GripperTimeline at the frame's capture time.
#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ropetrack {

/// One gripper at one time.
struct GripperState {
  int id = 0;
  bool closed = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< tool centre point, camera optical frame, m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

struct GripperSample {
  int64_t utime = 0;  ///< µs, the frames' clock
  GripperState state;
};

/// The samples of every gripper, and their states at any time: between the two samples around it
/// the position is interpolated linearly and the orientation by slerp, `closed` is the earlier
/// sample's (a gripper is not taken as closed before a message says so); after the last sample
/// it is held for at most `max_age_us`. A gripper is absent before its first sample, and between
/// two samples when both are more than `max_age_us` away.
class GripperTimeline {
 public:
  struct Options {
    int64_t max_age_us = 100000;  ///< a sample farther than this from a frame is not used for it
    int64_t max_future_us = 1000000;  ///< a sample this far after `now` is refused (a clock gone wrong)
    int max_grippers = 8;  ///< distinct ids kept; more are refused
    size_t max_samples = 512;  ///< per gripper; the oldest are dropped (a live stream)
  };
  enum class Added { kAdded, kOutOfOrder, kNotFinite, kFuture, kTooManyGrippers };

  GripperTimeline() = default;
  explicit GripperTimeline(const Options& options) : options_(options) {}

  /// Adds a sample. Refused (and counted by the caller): a time not after the same gripper's last
  /// one, a non-finite or non-unit pose, a time more than max_future_us after `now_utime`, an id
  /// beyond max_grippers distinct ones.
  Added add(const GripperSample& sample, int64_t now_utime = INT64_MAX);
  /// Every gripper's state at `utime` (absent ones left out), in id order.
  std::vector<GripperState> at(int64_t utime) const;
  bool empty() const { return samples_.empty(); }
  int grippers() const { return static_cast<int>(samples_.size()); }
  const Options& options() const { return options_; }

 private:
  Options options_;
  std::map<int, std::vector<GripperSample>> samples_;  // by id, in time order
};

}  // namespace ropetrack
