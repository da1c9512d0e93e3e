#pragma once
// The daemon's log levels (`daemon.log_level`), by name.
#include <string>

namespace ropetrack::config {

/// Values are the syslog priorities (sd-daemon(3) prefixes).
enum class LogLevel : int { kError = 3, kWarning = 4, kInfo = 6, kDebug = 7 };

/// "error", "warning" (or "warn"), "info", "debug".
bool parse_log_level(const std::string& text, LogLevel& level);
const char* to_string(LogLevel level);

}  // namespace ropetrack::config
