#include "ropetrack/driver/frame_source.hpp"

namespace ropetrack::driver {
const char* to_string(SourceStatus status) {
  switch (status) {
    case SourceStatus::kFrame: return "FRAME";
    case SourceStatus::kEndOfStream: return "END_OF_STREAM";
    case SourceStatus::kTimeout: return "TIMEOUT";
    case SourceStatus::kDeviceLost: return "DEVICE_LOST";
    case SourceStatus::kReconnecting: return "RECONNECTING";
  }
  return "UNKNOWN";
}

const char* to_string(DeviceState state) {
  switch (state) {
    case DeviceState::kStreaming: return "streaming";
    case DeviceState::kLost: return "lost";
    case DeviceState::kReconnecting: return "reconnecting";
    case DeviceState::kEndOfStream: return "end of stream";
    case DeviceState::kStarting: return "starting";
  }
  return "?";
}
}  // namespace ropetrack::driver
