#include "ropetrack/driver/lcmlog_source.hpp"

#include <filesystem>

#include <lcm/lcm-cpp.hpp>

#include "ropetrack/driver/lcm_frame_codec.hpp"

namespace ropetrack {

LcmLogSource::LcmLogSource(const std::string& path, const SourceOptions& options)
    : path_(path), channel_(options.lcm_channel), pacer_(options.realtime) {
  if (path.empty() || !std::filesystem::is_regular_file(path)) {
    throw SourceError(SourceError::Kind::kFatal, "source 'lcmlog:" + path + "': not a file");
  }
  log_ = std::make_unique<lcm::LogFile>(path, "r");
  if (!log_->good()) throw SourceError(SourceError::Kind::kFatal, "source 'lcmlog:" + path + "': cannot open as an LCM log");
}

LcmLogSource::~LcmLogSource() = default;

SourceStatus LcmLogSource::read(RgbdFrame& frame) {
  // readNextEvent returns NULL at the end and on a truncated or corrupt event (the reader cannot
  // resynchronise reliably past one), which ends the stream.
  while (const lcm::LogEvent* event = log_->readNextEvent()) {
    if (event->channel != channel_) continue;
    std::string error;
    if (!decode_rgbd_frame(event->data, static_cast<size_t>(event->datalen), frame, &error)) {
      ++malformed_;
      last_error_ = "event " + std::to_string(event->eventnum) + ": " + error;
      continue;
    }
    pacer_.wait_for(frame.utime);
    return SourceStatus::kFrame;
  }
  return SourceStatus::kEndOfStream;
}

}  // namespace ropetrack
