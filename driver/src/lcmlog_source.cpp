#include "ropetrack/driver/lcmlog_source.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <istream>
#include <limits>

#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/formats/input_file.hpp"
#include "ropetrack/wire/codec.hpp"

namespace ropetrack::driver {
using ropetrack::formats::input_file_problem;

namespace {

// Opens the file first so that the reader's stream is ready when it is constructed.
std::ifstream& opened(std::ifstream& file, const std::string& path) {
  if (const std::string problem = input_file_problem(path); !problem.empty()) {
    throw SourceError(SourceError::Kind::kFatal, "source 'lcmlog:" + path + "': not a file: " + problem);
  }
  file.open(path, std::ios::binary);
  if (!file) throw SourceError(SourceError::Kind::kFatal, "source 'lcmlog:" + path + "': cannot open");
  return file;
}

}  // namespace

LcmLogSource::LcmLogSource(const std::string& path, const SourceOptions& options)
    : path_(path), channel_(options.lcm_channel), reader_(opened(file_, path), path), pacer_(options.realtime) {
  // The first event header must be at byte 0: anything else is not an LCM log (a wrong file).
  const auto fatal = [&](const std::string& what) {
    throw SourceError(SourceError::Kind::kFatal, "source 'lcmlog:" + path + "': " + what);
  };
  if (reader_.size_bytes() == 0) fatal("empty file (no LCM events)");
  if (!reader_.starts_with_event()) fatal("not an LCM log (no event header at byte 0: wrong magic)");
  read_grippers();
}

LcmLogSource::~LcmLogSource() = default;

namespace {

// Walks the event headers of the LCM log at `path` without reading the data (LCM's header: magic
// 0xEDA1DA01, eventnum, timestamp, channel length, data length, big-endian; then the channel and
// the data). `on_event(channel, in)` may read the event's data from `in` (positioned at it); a
// corrupt header ends the walk there.
template <class OnEvent>
void walk_event_headers(const std::string& path, OnEvent on_event) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const auto size = static_cast<int64_t>(std::filesystem::file_size(path, ec));
  int64_t at = 0;
  auto be = [](const unsigned char* p, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
    return v;
  };
  std::array<unsigned char, 28> header{};
  std::string channel;
  while (!ec && in && at + 28 <= size) {
    if (!in.read(reinterpret_cast<char*>(header.data()), 28) || be(header.data(), 4) != 0xEDA1DA01u) break;
    const auto channel_len = static_cast<int64_t>(static_cast<int32_t>(be(header.data() + 20, 4)));
    const auto data_len = static_cast<int64_t>(static_cast<int32_t>(be(header.data() + 24, 4)));
    if (channel_len < 0 || channel_len > 1024 || data_len < 0 || at + 28 + channel_len + data_len > size) break;
    channel.resize(static_cast<size_t>(channel_len));
    if (!in.read(channel.data(), channel_len)) break;
    on_event(channel, data_len, in);
    at += 28 + channel_len + data_len;
    in.seekg(at);
  }
}

}  // namespace

int64_t LcmLogSource::length() const {
  if (length_ != -2) return length_;
  int64_t count = 0;
  walk_event_headers(path_, [&](const std::string& channel, int64_t, std::istream&) { count += channel == channel_; });
  length_ = count;
  return length_;
}

void LcmLogSource::read_grippers() {
  // A log is kept whole (a live stream's timeline keeps its last samples only). At most 64 MB of
  // gripper messages are read (a robot at 1 kHz for hours); the rest is skipped, said once.
  GripperTimeline::Options whole_log;
  whole_log.max_samples = std::numeric_limits<size_t>::max();
  grippers_ = GripperTimeline(whole_log);
  const std::string channel = wire::grippers_channel_for(channel_);
  constexpr int64_t kMaxGripperBytes = int64_t{64} << 20;
  int64_t bytes = 0, skipped = 0;
  std::string first_error;
  std::vector<uint8_t> data;
  walk_event_headers(path_, [&](const std::string& c, int64_t size, std::istream& in) {
    if (c != channel) return;
    if (size > (int64_t{1} << 20) || bytes + size > kMaxGripperBytes) {
      if (skipped++ == 0) first_error = "a gripper message of " + std::to_string(size) + " bytes is over the bound";
      return;
    }
    bytes += size;
    data.resize(static_cast<size_t>(size));
    if (!in.read(reinterpret_cast<char*>(data.data()), size)) return;
    ropetrack::gripper_state_t msg;
    std::vector<GripperSample> samples;
    std::string error;
    if (!wire::safe_decode(data.data(), data.size(), msg, &error) || !wire::from_lcm(msg, samples, &error)) {
      if (skipped++ == 0) first_error = error;
      return;
    }
    if (msg.frame_name != "camera_optical") {
      if (skipped++ == 0) first_error = "frame_name " + printable(msg.frame_name) + " is not camera_optical";
      return;
    }
    for (const GripperSample& sample : samples)
      if (grippers_.add(sample) != GripperTimeline::Added::kAdded && skipped++ == 0)
        first_error = "gripper " + std::to_string(sample.state.id) + " at " + std::to_string(sample.utime) +
                      " us: out of order, not finite or a ninth gripper";
  });
  if (skipped > 0)
    events_.push_back(
        {"", std::to_string(skipped) + " gripper message(s) on " + channel + " skipped; the first: " + first_error});
}

void LcmLogSource::count_other_channel(const std::string& channel) {
  auto it =
      std::find_if(other_channels_.begin(), other_channels_.end(), [&](const auto& c) { return c.first == channel; });
  if (it != other_channels_.end())
    ++it->second;
  else if (other_channels_.size() < kMaxChannelsNamed)
    other_channels_.emplace_back(channel, 1);
  else
    ++other_events_unnamed_;
}

// What the log holds instead of frames, e.g. "no camera frame on ROPETRACK_FRAME: the log holds
// 150 x ROPETRACK_ROPE_STATE, 150 x ROPETRACK_CLOUD (a log of states ...)".
std::string LcmLogSource::no_frame_text() const {
  std::string out = "no camera frame on " + printable(channel_) + ": the log holds ";
  if (other_channels_.empty()) return out + "no other event either";
  for (size_t i = 0; i < other_channels_.size(); ++i) {
    out += (i ? ", " : "") + std::to_string(other_channels_[i].second) + " x " + printable(other_channels_[i].first);
  }
  if (other_events_unnamed_ > 0) out += " and " + std::to_string(other_events_unnamed_) + " events on further channels";
  const bool states = std::any_of(other_channels_.begin(), other_channels_.end(), [](const auto& c) {
    return c.first.size() > 11 && c.first.compare(c.first.size() - 11, 11, "_ROPE_STATE") == 0;
  });
  if (states) {
    out +=
        " (states, as `ropetrack play --out-log` writes them; camera frames are in `ropetrack record` files "
        "and in the daemon's recordings with daemon.publish_frames)";
  } else {
    out += " (another frame channel? ropetrack's frames are rgbd_frame_t on " + printable(channel_) + ")";
  }
  return out;
}

void LcmLogSource::note_corrupt_regions() {
  if (reader_.corrupt_regions() == corrupt_seen_) return;
  corrupt_seen_ = reader_.corrupt_regions();
  events_.push_back({"", "corrupt region of the log skipped: " + reader_.last_error()});
}

SourceStatus LcmLogSource::read(RgbdFrame& frame) {
  // A truncated last event ends the stream; a corrupt header is skipped (counted in
  // malformed_messages(), named in last_error()); both, and a frame message that does not
  // decode, are source events (a skipped frame is not a gap in the camera's sequence).
  while (reader_.next(event_)) {
    note_corrupt_regions();
    if (event_.channel != channel_) {
      if (frames_read_ == 0) count_other_channel(event_.channel);
      continue;
    }
    std::string error;
    if (!wire::decode_rgbd_frame(event_.data.data(), event_.data.size(), frame, &error)) {
      ++malformed_;
      last_error_ =
          path_ + ": event " + std::to_string(event_.eventnum) + " on " + printable(event_.channel) + ": " + error;
      events_.push_back({"", "frame message skipped: " + last_error_});
      continue;
    }
    if (!grippers_.empty()) frame.grippers = grippers_.at(frame.utime);
    pacer_.wait_for(frame.utime);
    ++frames_read_;
    return SourceStatus::kFrame;
  }
  note_corrupt_regions();
  if (frames_read_ == 0 && !no_frame_said_) {
    no_frame_said_ = true;
    events_.push_back({"", no_frame_text()});
  }
  return SourceStatus::kEndOfStream;
}

}  // namespace ropetrack::driver
