#pragma once
// Helpers of the service tests: child processes waited on with pidfd + poll (no sleeps), a test
// NOTIFY_SOCKET, temporary folders, LCM log reading.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

extern char** environ;

namespace svc_test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

inline fs::path make_temp_dir(const std::string& tag) {
  std::string pattern = (fs::temp_directory_path() / ("ropetrack-svc-" + tag + "-XXXXXX")).string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

/// A child process; its exit is waited for through a pidfd (poll with a timeout).
class Child {
 public:
  /// argv[0] is the program path. `env` entries "KEY=VALUE" are added to (or replace in) ours.
  Child(const std::vector<std::string>& argv, const std::vector<std::string>& env, const fs::path& stdout_path,
        const fs::path& stderr_path) {
    std::map<std::string, std::string> environment;
    for (char** e = environ; *e; ++e) {
      const std::string kv = *e;
      environment[kv.substr(0, kv.find('='))] = kv;
    }
    for (const auto& kv : env) environment[kv.substr(0, kv.find('='))] = kv;
    std::vector<std::string> env_strings;
    for (auto& [k, v] : environment) env_strings.push_back(v);
    std::vector<char*> envp, args;
    for (auto& s : env_strings) envp.push_back(s.data());
    envp.push_back(nullptr);
    std::vector<std::string> argv_copy = argv;
    for (auto& a : argv_copy) args.push_back(a.data());
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    // The child starts with no blocked signals (the test runner may block some).
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
    const int rc = posix_spawn(&pid_, args[0], &actions, &attr, args.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    if (rc != 0) throw std::runtime_error(std::string("posix_spawn ") + argv[0] + ": " + std::strerror(rc));
    pidfd_ = static_cast<int>(syscall(SYS_pidfd_open, pid_, 0));
    if (pidfd_ < 0) throw std::runtime_error("pidfd_open failed");
  }
  ~Child() {
    if (!exited_) {
      ::kill(pid_, SIGKILL);
      wait_exit(milliseconds(5000));
    }
    if (pidfd_ >= 0) ::close(pidfd_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  void signal(int sig) { ::kill(pid_, sig); }
  pid_t pid() const { return pid_; }

  /// The wait status once the child exits within `timeout`; nullopt if it is still running.
  std::optional<int> wait_exit(milliseconds timeout) {
    if (exited_) return status_;
    pollfd p{pidfd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
    int status = 0;
    if (::waitpid(pid_, &status, 0) != pid_) return std::nullopt;
    exited_ = true;
    status_ = status;
    return status;
  }

 private:
  pid_t pid_ = -1;
  int pidfd_ = -1;
  bool exited_ = false;
  int status_ = 0;
};

inline int exit_code(int wait_status) {
  return WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
}

/// A test NOTIFY_SOCKET: a bound AF_UNIX datagram socket.
class NotifySocket {
 public:
  explicit NotifySocket(const fs::path& path) : path_(path.string()) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path_.c_str(), sizeof(a.sun_path) - 1);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("bind " + path_);
  }
  ~NotifySocket() {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  const std::string& path() const { return path_; }
  /// The next datagram within `timeout`.
  std::optional<std::string> receive(milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
    char buffer[4096];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n < 0) return std::nullopt;
    std::string message(buffer, static_cast<size_t>(n));
    received.push_back(message);
    return message;
  }
  /// Receives until a datagram contains `text` (true) or `timeout` passes (false).
  bool wait_for(const std::string& text, milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) return false;
      const auto m = receive(left);
      if (!m) return false;
      if (m->find(text) != std::string::npos) return true;
    }
  }
  /// Counts datagrams containing `text` that arrive within `window`.
  int count_for(const std::string& text, milliseconds window) {
    const auto deadline = Clock::now() + window;
    int n = 0;
    for (;;) {
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) return n;
      const auto m = receive(left);
      if (!m) return n;
      if (m->find(text) != std::string::npos) ++n;
    }
  }
  std::vector<std::string> received;

 private:
  std::string path_;
  int fd_ = -1;
};

struct LogEvent {
  std::string channel;
  std::vector<uint8_t> data;
};

inline std::vector<LogEvent> read_lcm_log(const fs::path& path) {
  std::vector<LogEvent> out;
  lcm::LogFile log(path.string(), "r");
  if (!log.good()) throw std::runtime_error("cannot read LCM log " + path.string());
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    const auto* bytes = static_cast<const uint8_t*>(e->data);
    out.push_back({e->channel, std::vector<uint8_t>(bytes, bytes + e->datalen)});
  }
  return out;
}

template <class Msg>
std::vector<Msg> decode_channel(const std::vector<LogEvent>& events, const std::string& channel) {
  std::vector<Msg> out;
  for (const auto& e : events) {
    if (e.channel != channel) continue;
    Msg m;
    if (m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) < 0)
      throw std::runtime_error("bad message on " + channel);
    out.push_back(std::move(m));
  }
  return out;
}

/// Runs a shell command, returns its exit status and its combined output.
inline int run_command(const std::string& command, std::string* output) {
  const std::string full = command + " 2>&1";
  FILE* pipe = ::popen(full.c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) text.append(buffer, n);
  const int status = ::pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string ropetrackd_path() { return std::string(ROPETRACK_BINARY_DIR) + "/tools/ropetrackd"; }
inline std::string ropetrack_path() { return std::string(ROPETRACK_BINARY_DIR) + "/tools/ropetrack"; }

}  // namespace svc_test
