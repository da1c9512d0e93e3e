#pragma once
#include <utility>
#include <vector>
// `lcmlog:PATH`: an LCM log holding ropetrack.rgbd_frame_t on ROPETRACK_FRAME (or the configured
// channel), as the daemon records it. Events on other channels are skipped; a malformed frame
// message is skipped and counted, never fatal; a log with no frame at all says, as a source event
// at its end, which channels it holds instead (a state log is not a recording). Gripper states (gripper_state_t on the
// frame channel's GRIPPERS twin, wire::grippers_channel_for) are read ahead at open and give each frame the robot's
// grippers at its time (docs/design.md "Grippers").
#include <cstdint>
#include <fstream>
#include <iosfwd>
#include <string>
#include <vector>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/pacer.hpp"
#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/estimator/grippers.hpp"
#include "ropetrack/wire/lcm_log.hpp"

namespace ropetrack::driver {

class LcmLogSource : public FrameSource {
 public:
  /// Throws SourceError(kFatal) naming the path if the file cannot be opened, is empty or does not
  /// start with an LCM event header.
  LcmLogSource(const std::string& path, const SourceOptions& options);
  ~LcmLogSource() override;
  SourceStatus read(RgbdFrame& frame) override;
  bool is_live() const override { return false; }
  std::string uri() const override { return "lcmlog:" + path_; }
  /// The events on the frame channel, counted from the event headers alone (data skipped) on the
  /// first call; a corrupt header ends the count there.
  int64_t length() const override;
  /// Frame messages that did not decode plus corrupt regions of the log.
  int64_t malformed_messages() const { return malformed_ + reader_.corrupt_regions(); }
  const std::string& last_error() const { return last_error_.empty() ? reader_.last_error() : last_error_; }
  /// Each corrupt region of the log and each frame message that does not decode, as it is skipped.
  std::vector<SourceEvent> take_events() override { return std::exchange(events_, {}); }

 private:
  void note_corrupt_regions();
  void count_other_channel(const std::string& channel);
  std::string no_frame_text() const;
  static constexpr size_t kMaxChannelsNamed = 8;
  void read_grippers();
  std::string path_;
  std::string channel_;
  std::ifstream file_;
  wire::LcmLogReader reader_;
  wire::LcmLogEvent event_;
  Pacer pacer_;
  int64_t malformed_ = 0;
  std::string last_error_;
  mutable int64_t length_ = -2;  // -2: not counted yet
  int64_t corrupt_seen_ = 0;  // corrupt regions already reported as events
  std::vector<SourceEvent> events_;
  int64_t frames_read_ = 0;
  std::vector<std::pair<std::string, int64_t>> other_channels_;  // events per channel, while no frame was read
  int64_t other_events_unnamed_ = 0;  // beyond kMaxChannelsNamed channels
  bool no_frame_said_ = false;
  GripperTimeline grippers_;  // the log's gripper states, whole
};

}  // namespace ropetrack::driver
