#include "ropetrack/driver/frame_source.hpp"

namespace ropetrack {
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
}  // namespace ropetrack
