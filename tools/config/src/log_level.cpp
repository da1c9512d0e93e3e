#include "ropetrack/config/log_level.hpp"

namespace ropetrack::config {

bool parse_log_level(const std::string& text, LogLevel& level) {
  if (text == "error")
    level = LogLevel::kError;
  else if (text == "warning" || text == "warn")
    level = LogLevel::kWarning;
  else if (text == "info")
    level = LogLevel::kInfo;
  else if (text == "debug")
    level = LogLevel::kDebug;
  else
    return false;
  return true;
}

const char* to_string(LogLevel level) {
  switch (level) {
    case LogLevel::kError: return "error";
    case LogLevel::kWarning: return "warning";
    case LogLevel::kInfo: return "info";
    case LogLevel::kDebug: return "debug";
  }
  return "?";
}

}  // namespace ropetrack::config
