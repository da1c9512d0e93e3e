#pragma once
// The robot's grippers as ropetrackd hears them (PREFIX_GRIPPERS, ropetrack.gripper_state_t;
// docs/design.md "Grippers"): each message decoded with bounds, mapped into the camera optical
// frame, and added to a GripperTimeline the tracking thread reads at each frame's capture time.
// A message that cannot be used is counted by reason and skipped, with a rate-limited log line;
// nothing a message holds can throw out of receive().
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ropetrack/estimator/grippers.hpp"
#include "ropetrack/service/logging.hpp"

namespace ropetrack::service {

class GripperInput {
 public:
  struct Options {
    std::string channel;  ///< for the log lines
    GripperTimeline::Options timeline;  ///< max_age_us from daemon.gripper_max_age_ms
    std::string robot_frame;  ///< empty: only camera_optical messages
    Eigen::Isometry3d camera_from_robot = Eigen::Isometry3d::Identity();
  };
  /// Why a message was skipped.
  enum class Drop : int {
    kUndecodable = 0,
    kBadContent,
    kUnknownFrame,
    kOutOfOrder,
    kNotFinite,
    kFuture,
    kTooManyGrippers
  };
  static constexpr int kDropReasons = 7;
  struct Counters {
    int64_t messages = 0;  ///< received, used or not
    int64_t dropped = 0;  ///< messages with at least one gripper sample skipped
    std::array<int64_t, kDropReasons> by_reason{};
    int grippers_seen = 0;  ///< distinct gripper ids in the timeline
  };

  explicit GripperInput(Options options);
  /// One message's bytes as LCM delivered them; `now_utime` is the host clock (future check).
  void receive(const void* data, size_t size, int64_t now_utime);
  /// Every gripper's state at `utime` (the frames' clock), in id order.
  std::vector<GripperState> at(int64_t utime) const;
  Counters counters() const;
  /// Waits until `messages` messages have been received (for at most `timeout`); true if so.
  bool wait_for_messages(int64_t messages, std::chrono::milliseconds timeout) const;

 private:
  void drop(Drop reason, const std::string& why);

  Options options_;
  mutable std::mutex mutex_;
  mutable std::condition_variable received_;
  GripperTimeline timeline_;
  Counters counters_;
  RateLimitedLog log_{std::chrono::seconds(10)};
};

const char* to_string(GripperInput::Drop reason);

}  // namespace ropetrack::service
