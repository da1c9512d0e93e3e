#include "ropetrack/service/logging.hpp"

#include "ropetrack/estimator/printable.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace ropetrack::service {
using ropetrack::config::LogLevel;

namespace {

std::mutex g_config_mutex;
LogConfig g_config;

}  // namespace

bool stderr_is_journal() {
  // systemd.exec(5): JOURNAL_STREAM is "device:inode" of stderr's socket when it is the journal.
  const char* env = std::getenv("JOURNAL_STREAM");
  if (!env) return false;
  unsigned long long device = 0, inode = 0;
  if (std::sscanf(env, "%llu:%llu", &device, &inode) != 2) return false;
  struct stat st {};
  if (fstat(STDERR_FILENO, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == device && static_cast<unsigned long long>(st.st_ino) == inode;
}

void configure_logging(const LogConfig& config) {
  std::lock_guard lock(g_config_mutex);
  g_config = config;
}

bool log_enabled(LogLevel level) {
  std::lock_guard lock(g_config_mutex);
  return static_cast<int>(level) <= static_cast<int>(g_config.level);
}

std::string format_log_line(LogLevel level, const std::string& message) {
  LogConfig config;
  {
    std::lock_guard lock(g_config_mutex);
    config = g_config;
  }
  std::string line;
  if (config.journal) {
    // GCC 12 warns (-Wrestrict, falsely) on a chain of string + here; build it by appending.
    line.reserve(message.size() + 4);
    line += '<';
    line += static_cast<char>('0' + static_cast<int>(level));
    line += '>';
    line += message;
  } else {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    tm local{};
    localtime_r(&ts.tv_sec, &local);
    char stamp[40];
    const size_t n = std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &local);
    std::snprintf(stamp + n, sizeof stamp - n, ".%03ld", ts.tv_nsec / 1000000);
    line.append(stamp).append(" ").append(config.program).append(" ").append(to_string(level)).append(": ");
    line.append(message);
  }
  // One entry per line: a message with newlines would otherwise split into unprefixed entries;
  // any other control byte (an escape sequence in a file name) is shown as \xNN.
  for (char& c : line) {
    if (c == '\n') c = ' ';
  }
  line = escape_control_bytes(line);
  line += '\n';
  return line;
}

void log(LogLevel level, const std::string& message) {
  if (!log_enabled(level)) return;
  const std::string line = format_log_line(level, message);
  int fd;
  {
    std::lock_guard lock(g_config_mutex);
    fd = g_config.fd;
  }
  const char* p = line.data();
  size_t left = line.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, p, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      return;  // nowhere left to report it
    }
    p += written;
    left -= static_cast<size_t>(written);
  }
}

void RateLimitedLog::log(LogLevel level, const std::string& message) {
  log_at(level, message, std::chrono::steady_clock::now());
}

bool RateLimitedLog::log_at(LogLevel level, const std::string& message, std::chrono::steady_clock::time_point now) {
  int64_t suppressed;
  {
    std::lock_guard lock(mutex_);
    if (any_ && now - last_ < period_) {
      ++suppressed_;
      return false;
    }
    any_ = true;
    last_ = now;
    suppressed = suppressed_;
    suppressed_ = 0;
  }
  if (suppressed > 0) {
    service::log(level, message + " (" + std::to_string(suppressed) + " more since the last report)");
  } else {
    service::log(level, message);
  }
  return true;
}

void exit_out_of_memory(const char* where) {
  // No allocation here: the message is written with write(2) from a fixed buffer.
  char line[160];
  const int n = std::snprintf(line, sizeof line, "%sropetrackd error: out of memory in %s: exiting with status %d\n",
                              stderr_is_journal() ? "<3>" : "", where, kExitNoMemory);
  if (n > 0) {
    const ssize_t ignored = ::write(2, line, static_cast<size_t>(std::min<int>(n, sizeof line - 1)));
    (void)ignored;
  }
  std::_Exit(kExitNoMemory);
}

}  // namespace ropetrack::service
