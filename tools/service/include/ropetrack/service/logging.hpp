#pragma once
// Journald-friendly logging to stderr for ropetrackd. Under systemd (stderr is the journal stream
// named by $JOURNAL_STREAM) each line is "<N>message" with N the syslog priority, which journald
// turns into the entry's level, and no timestamp (journald adds its own). Elsewhere each line is
// "2026-01-31T12:00:00.123 ropetrackd warning: message". One write(2) per line: lines from
// different threads never interleave.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <new>
#include <system_error>
#include <string>

#include "ropetrack/config/log_level.hpp"
#include "ropetrack/driver/frame_source.hpp"  // is_out_of_memory

namespace ropetrack::service {

/// True when stderr is the journal stream of $JOURNAL_STREAM ("device:inode" of the socket).
bool stderr_is_journal();

struct LogConfig {
  std::string program = "ropetrackd";
  config::LogLevel level = config::LogLevel::kInfo;
  bool journal = false;  ///< "<N>" prefixes, no timestamps
  int fd = 2;  ///< where lines go (tests use a pipe)
};
/// Sets the process-wide logger; call once at start (reads nothing from the environment itself).
void configure_logging(const LogConfig& config);
bool log_enabled(config::LogLevel level);
/// Formats one line as configured (exposed for tests).
std::string format_log_line(config::LogLevel level, const std::string& message);
void log(config::LogLevel level, const std::string& message);
inline void log_error(const std::string& m) { log(config::LogLevel::kError, m); }
inline void log_warning(const std::string& m) { log(config::LogLevel::kWarning, m); }
inline void log_info(const std::string& m) { log(config::LogLevel::kInfo, m); }
inline void log_debug(const std::string& m) { log(config::LogLevel::kDebug, m); }

/// Exit status of ropetrackd when memory runs out (EX_OSERR): logged, never an abort.
inline constexpr int kExitNoMemory = 71;
/// Logs "out of memory in WHERE" and ends the process with kExitNoMemory (no unwinding: the other
/// threads may hold locks; the recording is flushed event by event, so nothing written is lost).
[[noreturn]] void exit_out_of_memory(const char* where);
/// Runs `body` (a thread's or the frame loop's whole work); running out of memory there
/// (std::bad_alloc, OpenCV's StsNoMem, a thread that cannot be started: is_out_of_memory()) ends
/// the process through exit_out_of_memory instead of std::terminate's abort.
template <class F>
void run_or_exit_on_oom(const char* where, F&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    if (!driver::is_out_of_memory(e)) throw;
    exit_out_of_memory(where);
  }
}

/// At most one line per `period`; lines suppressed in between are counted and reported with the
/// next one ("... (12 more since the last report)"). For per-frame faults (publish failures,
/// drops, timeouts) that would otherwise flood the journal.
class RateLimitedLog {
 public:
  explicit RateLimitedLog(std::chrono::steady_clock::duration period) : period_(period) {}
  void log(config::LogLevel level, const std::string& message);
  /// Same, with an explicit clock for tests; returns true if a line was written.
  bool log_at(config::LogLevel level, const std::string& message, std::chrono::steady_clock::time_point now);

 private:
  std::mutex mutex_;
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point last_{};
  bool any_ = false;
  int64_t suppressed_ = 0;
};

}  // namespace ropetrack::service
