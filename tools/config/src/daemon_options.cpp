#include "ropetrack/config/daemon_options.hpp"

#include <filesystem>
#include <system_error>

#include "ropetrack/config/log_level.hpp"
#include "ropetrack/estimator/printable.hpp"

namespace ropetrack::tools {

std::string channel_prefix_problem(const std::string& channel_prefix) {
  if (channel_prefix.empty()) return ": must not be empty";
  for (const char c : channel_prefix) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return " = " + quote_input(channel_prefix) + ": only letters, digits and '_' are allowed";
  }
  // LCM refuses channel names over 63 characters (LCM_MAX_CHANNEL_NAME_LENGTH); the longest of
  // ours is PREFIX_ROPE_STATE.
  constexpr size_t kMaxChannel = 63, kLongestSuffix = sizeof("_ROPE_STATE") - 1;
  if (channel_prefix.size() + kLongestSuffix > kMaxChannel) {
    return ": " + std::to_string(channel_prefix.size()) + " characters is too long: LCM channel names are at most " +
           std::to_string(kMaxChannel) + " characters, and " + printable(channel_prefix.substr(0, 8)) + "..._ROPE_STATE would be " +
           std::to_string(channel_prefix.size() + kLongestSuffix);
  }
  return {};
}

bool DaemonOptions::check_fields(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (source.empty()) return fail("source: must not be empty (e.g. openni or synthetic:static)");
  if (const std::string problem = channel_prefix_problem(channel_prefix); !problem.empty()) {
    return fail("channel_prefix" + problem);
  }
  if (frame_name.empty()) return fail("frame_name: must not be empty");
  if (frame_name.size() > 256) {
    return fail("frame_name: " + std::to_string(frame_name.size()) + " characters is too long (at most 256; it is sent with every message)");
  }
  LogLevel level;
  if (!parse_log_level(log_level, level)) {
    return fail("log_level = " + quote_input(log_level) + ": expected error, warning, info or debug");
  }
  if (!record_dir.empty()) {
    const std::string what = "record_dir = " + quote_input(record_dir) + ": ";
    if (record_dir.front() != '/') return fail(what + "must be an absolute path of an existing directory");
    std::error_code ec;
    const auto status = std::filesystem::status(record_dir, ec);  // follows a symlinked directory
    if (!std::filesystem::exists(status)) return fail(what + "no such directory");
    if (!std::filesystem::is_directory(status)) return fail(what + "not a directory");
  }
  return true;
}

}  // namespace ropetrack::tools
