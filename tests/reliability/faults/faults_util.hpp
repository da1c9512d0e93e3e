#pragma once
// Helpers of the fault tests, on top of tests/tools/service/service_test_util.hpp (Child, NotifySocket):
// a child's stderr through a FIFO, read with poll (waiting on a log line without sleeping), the
// numbers ropetrackd prints at exit, and every event of a recording folder.
#include <sys/stat.h>

#include <algorithm>
#include <regex>

#include "service_test_util.hpp"

namespace faults_test {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using svc_test::Clock;

/// A FIFO a child writes its stderr to (pass path() as the Child's stderr_path; make the pipe
/// before the child: posix_spawn returns only once the child has opened it, which needs a
/// reader). Everything read is kept in text().
class StderrPipe {
 public:
  explicit StderrPipe(const fs::path& path) : path_(path) {
    if (::mkfifo(path.c_str(), 0600) != 0) throw std::runtime_error("mkfifo " + path.string());
    // O_NONBLOCK: opens without a writer; Linux reports no hang-up before a writer has come.
    fd_ = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  }
  ~StderrPipe() {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(path_.c_str());
  }
  const fs::path& path() const { return path_; }
  /// Reads until `text` has appeared (true) or `timeout` passes / the child closes stderr (false).
  bool wait_for(const std::string& text, milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (text_.find(text, scanned_) != std::string::npos) {
        scanned_ = text_.find(text, scanned_) + text.size();
        return true;
      }
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
      if (left.count() <= 0 || !read_some(left)) return false;
    }
  }
  /// Reads to the end (the child has exited) or `timeout`.
  const std::string& drain(milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
      if (left.count() <= 0 || !read_some(left)) return text_;
    }
  }
  const std::string& text() const { return text_; }

 private:
  // False at end of file (writer gone) or timeout.
  bool read_some(milliseconds timeout) {
    if (fd_ < 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    char buffer[4096];
    const ssize_t n = ::read(fd_, buffer, sizeof buffer);
    if (n < 0) return errno == EAGAIN || errno == EINTR;
    if (n == 0) return false;  // the child closed stderr (exited)
    text_.append(buffer, static_cast<size_t>(n));
    return true;
  }
  fs::path path_;
  int fd_ = -1;
  std::string text_;
  size_t scanned_ = 0;
};

/// The first integer captured by `pattern` in `text`, or -1.
inline int64_t find_number(const std::string& text, const std::string& pattern) {
  std::smatch m;
  const std::regex re(pattern);
  return std::regex_search(text, m, re) ? std::stoll(m[1]) : -1;
}

/// The recording files of a folder, oldest first (the names sort by time).
inline std::vector<fs::path> recordings(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".lcmlog") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// Every event of every recording in `dir`, in order.
inline std::vector<svc_test::LogEvent> read_recordings(const fs::path& dir) {
  std::vector<svc_test::LogEvent> all;
  for (const auto& f : recordings(dir)) {
    auto events = svc_test::read_lcm_log(f);
    all.insert(all.end(), std::make_move_iterator(events.begin()), std::make_move_iterator(events.end()));
  }
  return all;
}

/// Runs `command` through sh; true if it exited 0 (output in *output).
inline bool shell_ok(const std::string& command, std::string* output = nullptr) {
  std::string out;
  const bool ok = svc_test::run_command(command, &out) == 0;
  if (output) *output = out;
  return ok;
}

/// SIGTERM to the daemon, then its exit status within 2 s (nullopt if it did not exit) with its
/// stderr read to the end.
inline std::optional<int> stop_daemon(svc_test::Child& child, StderrPipe& err) {
  child.signal(SIGTERM);
  const auto status = child.wait_exit(std::chrono::seconds(2));
  err.drain(std::chrono::seconds(1));
  if (!status) return std::nullopt;
  return svc_test::exit_code(*status);
}

/// Detects (does not assume) that a private mount namespace with a tmpfs on `at` can be made
/// here: the disk-full tests need one and are skipped, saying why, only when it cannot.
inline bool private_tmpfs_available(const fs::path& at, std::string* why) {
  return shell_ok("unshare -m --propagation private sh -c 'mount -t tmpfs -o size=64k tmpfs " + at.string() + "'", why);
}

}  // namespace faults_test
