#include "ropetrack/service/gripper_input.hpp"

#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/wire/codec.hpp"

namespace ropetrack::service {
using ropetrack::config::LogLevel;

const char* to_string(GripperInput::Drop reason) {
  switch (reason) {
    case GripperInput::Drop::kUndecodable: return "undecodable";
    case GripperInput::Drop::kBadContent: return "bad content";
    case GripperInput::Drop::kUnknownFrame: return "unknown frame";
    case GripperInput::Drop::kOutOfOrder: return "out of order";
    case GripperInput::Drop::kNotFinite: return "not finite";
    case GripperInput::Drop::kFuture: return "in the future";
    case GripperInput::Drop::kTooManyGrippers: return "too many grippers";
  }
  return "unknown";
}

GripperInput::GripperInput(Options options) : options_(std::move(options)), timeline_(options_.timeline) {}

void GripperInput::drop(Drop reason, const std::string& why) {
  ++counters_.by_reason[static_cast<size_t>(reason)];
  log_.log(LogLevel::kWarning, options_.channel + ": gripper message skipped (" + to_string(reason) + "): " + why +
                                   " (" + std::to_string(counters_.dropped) + " skipped so far)");
}

void GripperInput::receive(const void* data, size_t size, int64_t now_utime) {
  ropetrack::gripper_state_t msg;
  std::string error;
  std::vector<GripperSample> samples;
  const bool decoded = wire::safe_decode(data, size, msg, &error);
  const bool usable = decoded && wire::from_lcm(msg, samples, &error);
  std::lock_guard lock(mutex_);
  ++counters_.messages;
  received_.notify_all();
  if (!usable) {
    ++counters_.dropped;
    drop(decoded ? Drop::kBadContent : Drop::kUndecodable, escape_control_bytes(error));
    return;
  }
  const bool in_camera = msg.frame_name == "camera_optical";
  if (!in_camera && (options_.robot_frame.empty() || msg.frame_name != options_.robot_frame)) {
    ++counters_.dropped;
    std::string why = "frame_name ";
    why += quote_input(msg.frame_name);
    why += " is neither camera_optical nor daemon.robot_frame ";
    why += options_.robot_frame.empty() ? std::string("(not set)") : quote_input(options_.robot_frame);
    drop(Drop::kUnknownFrame, why);
    return;
  }
  bool skipped = false;
  for (GripperSample& s : samples) {
    if (!in_camera) {
      s.state.position = options_.camera_from_robot * s.state.position;
      s.state.orientation =
          Eigen::Quaterniond(options_.camera_from_robot.linear() * s.state.orientation.toRotationMatrix());
    }
    const GripperTimeline::Added added = timeline_.add(s, now_utime);
    if (added == GripperTimeline::Added::kAdded) continue;
    if (!skipped) ++counters_.dropped;  // before the log line, whose "N skipped so far" counts this one
    skipped = true;
    const Drop reason = added == GripperTimeline::Added::kOutOfOrder  ? Drop::kOutOfOrder
                        : added == GripperTimeline::Added::kNotFinite ? Drop::kNotFinite
                        : added == GripperTimeline::Added::kFuture    ? Drop::kFuture
                                                                      : Drop::kTooManyGrippers;
    drop(reason, "gripper " + std::to_string(s.state.id) + " at " + std::to_string(s.utime) + " us");
  }
  counters_.grippers_seen = timeline_.grippers();
}

std::vector<GripperState> GripperInput::at(int64_t utime) const {
  std::lock_guard lock(mutex_);
  return timeline_.at(utime);
}

GripperInput::Counters GripperInput::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

bool GripperInput::wait_for_messages(int64_t messages, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return received_.wait_for(lock, timeout, [&] { return counters_.messages >= messages; });
}

}  // namespace ropetrack::service
