// ropetrackd's signals (README, Service): TERM, INT and QUIT stop; HUP reloads the config (a bad
// one is logged and the old one kept); USR1, USR2 and ALRM are logged and ignored. No signal can
// leave the daemon unstoppable. Out of memory ends it with status 71, never an abort.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <thread>
#include <fstream>

#include "faults_util.hpp"
#include <opencv2/core.hpp>

#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/service/logging.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using faults_test::StderrPipe;
using svc_test::Child;
using svc_test::NotifySocket;

namespace {

fs::path write_yaml(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

struct RunningDaemon {
  fs::path dir;
  std::unique_ptr<NotifySocket> notify;
  std::unique_ptr<StderrPipe> err;
  std::unique_ptr<Child> child;
  explicit RunningDaemon(const std::string& tag, const std::vector<std::string>& extra = {})
      : dir(svc_test::make_temp_dir(tag)) {
    notify = std::make_unique<NotifySocket>(dir / "notify.sock");
    err = std::make_unique<StderrPipe>(dir / "err.fifo");
    const auto config = write_yaml(dir / "c.yaml", "daemon:\n  source: synthetic:slow_motion\n  realtime: true\n");
    std::vector<std::string> args{svc_test::ropetrackd_path(), "--config", config.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    child = std::make_unique<Child>(
        args, std::vector<std::string>{"NOTIFY_SOCKET=" + notify->path(), "LCM_DEFAULT_URL=memq://"}, dir / "out",
        err->path());
  }
  /// SIGTERM, then the exit status within `timeout` (nullopt: still running).
  std::optional<int> stop(std::chrono::milliseconds timeout = 3000ms) {
    child->signal(SIGTERM);
    const auto status = child->wait_exit(timeout);
    if (!status) return std::nullopt;
    return svc_test::exit_code(*status);
  }
  ~RunningDaemon() {
    child.reset();
    fs::remove_all(dir);
  }
};

}  // namespace

TEST_CASE("ropetrackd: USR1, USR2 and ALRM are logged and ignored, and SIGTERM still stops it", "[faults][signals]") {
  RunningDaemon d("sig-ignored");
  REQUIRE(d.notify->wait_for("READY=1", 30s));
  for (const int sig : {SIGUSR1, SIGUSR2, SIGALRM}) {
    d.child->signal(sig);
    const std::string name = sig == SIGUSR1 ? "SIGUSR1" : sig == SIGUSR2 ? "SIGUSR2" : "SIGALRM";
    CHECK(d.err->wait_for("received " + name + ": ignored", 5s));
  }
  CHECK_FALSE(d.child->wait_exit(0ms));  // still running
  d.child->signal(SIGTERM);
  const auto status = d.child->wait_exit(2000ms);
  REQUIRE(status);
  CHECK(svc_test::exit_code(*status) == 0);
  CHECK(d.err->wait_for("stopped:", 2s));
}

TEST_CASE("ropetrackd: SIGQUIT stops it like SIGTERM", "[faults][signals]") {
  RunningDaemon d("sig-quit");
  REQUIRE(d.notify->wait_for("READY=1", 30s));
  d.child->signal(SIGQUIT);
  const auto status = d.child->wait_exit(2000ms);
  REQUIRE(status);
  CHECK(svc_test::exit_code(*status) == 0);
  CHECK(d.err->wait_for("received SIGQUIT: stopping", 2s));
}

TEST_CASE("ropetrackd: SIGHUP restarts with a valid new config and keeps the old one when it is bad",
          "[faults][signals]") {
  RunningDaemon d("sig-hup");
  REQUIRE(d.notify->wait_for("READY=1", 30s));
  // A bad config: logged, the daemon goes on (still publishing WATCHDOG-less status: alive).
  write_yaml(d.dir / "c.yaml", "daemon:\n  source: synthetic:slow_motion\n  queue_depth: 99\n");
  d.child->signal(SIGHUP);
  CHECK(d.err->wait_for("the new config is not used", 5s));
  CHECK(d.err->wait_for("daemon.queue_depth = 99", 1s));
  CHECK_FALSE(d.child->wait_exit(0ms));
  // A valid one: the source and tracker restart with it (the new channel prefix shows it is used).
  write_yaml(d.dir / "c.yaml", "daemon:\n  source: synthetic:static\n  realtime: true\n  channel_prefix: RELOADED\n");
  d.child->signal(SIGHUP);
  CHECK(d.err->wait_for("restarting the source and the tracker", 5s));
  CHECK(d.err->wait_for("channels RELOADED_*", 10s));
  CHECK(d.notify->wait_for("READY=1", 30s));  // the new pipeline tracked its first frame
  d.child->signal(SIGTERM);
  const auto status = d.child->wait_exit(2000ms);
  REQUIRE(status);
  CHECK(svc_test::exit_code(*status) == 0);
}

TEST_CASE("ropetrackd: a reload appends to a file:// log in mode w instead of truncating it", "[faults][signals]") {
  // Issue 23, item 1: the README's own `--lcm-url "file://…?mode=w"`, SIGHUP, SIGTERM left only
  // what came after the reload. Both runs are in the log: the synthetic scene starts again after
  // the reload, so its rope-state sequence numbers start again once.
  const fs::path dir = svc_test::make_temp_dir("sig-hup-log");
  const fs::path log = dir / "out.lcmlog";
  RunningDaemon d("sig-hup-log-d", {"--lcm-url", "file://" + log.string() + "?mode=w"});
  REQUIRE(d.notify->wait_for("READY=1", 30s));
  REQUIRE(d.notify->wait_for("STATUS=", 5s));  // a status period of states written
  d.child->signal(SIGHUP);
  CHECK(d.err->wait_for("appending to the log, a reload never truncates it", 10s));
  REQUIRE(d.notify->wait_for("READY=1", 30s));
  REQUIRE(d.notify->wait_for("STATUS=", 5s));
  CHECK(d.stop() == std::optional<int>(0));
  const auto states =
      svc_test::decode_channel<ropetrack::rope_state_t>(svc_test::read_lcm_log(log), "ROPETRACK_ROPE_STATE");
  REQUIRE(states.size() > 2);
  int restarts = 0;
  for (size_t i = 1; i < states.size(); ++i) restarts += states[i].sequence < states[i - 1].sequence;
  CHECK(restarts == 1);
  fs::remove_all(dir);
}

TEST_CASE("ropetrackd: a reload whose source or LCM URL cannot be used is refused and the daemon goes on",
          "[faults][signals]") {
  // Issue 23, item 2: the config was "valid; restarting", the new source failed to open and the
  // daemon exited 78, which the units do not restart.
  RunningDaemon d("sig-hup-unusable");
  REQUIRE(d.notify->wait_for("READY=1", 30s));
  for (const std::string& daemon_keys : {std::string("  source: tum:") + (d.dir / "no-such-folder").string() + "\n",
                                         "  source: synthetic:slow_motion\n  lcm_url: \"file://" +
                                             (d.dir / "no-such-folder" / "x.lcmlog").string() + "?mode=w\"\n"}) {
    INFO(daemon_keys);
    write_yaml(d.dir / "c.yaml", "daemon:\n" + daemon_keys + "  realtime: true\n");
    d.child->signal(SIGHUP);
    CHECK(d.err->wait_for("the new config is not used, the daemon goes on with the old one", 10s));
    CHECK(d.err->wait_for("no-such-folder", 1s));
    CHECK_FALSE(d.child->wait_exit(0ms));
    CHECK(d.notify->wait_for("STATUS=", 5s));  // the old pipeline goes on
  }
  CHECK(d.err->text().find("restarting the source") == std::string::npos);
  CHECK(d.stop() == std::optional<int>(0));
}

TEST_CASE("ropetrackd: a stop wins over a reload, whatever the order and the phase", "[faults][signals]") {
  // Issue 23, item 3: SIGTERM then SIGHUP 5 ms later, or SIGTERM in the restart window, left the
  // daemon running. Each trial: a running daemon, the two signals, and an exit 0 within 3 s.
  struct Trial {
    const char* what;
    bool hup_first;
    std::chrono::milliseconds gap;
    const char* wait_line;  // with hup_first: SIGTERM once this line is logged (nullptr: after `gap`)
  };
  const Trial trials[] = {
      {"SIGTERM, SIGHUP 5 ms later", false, 5ms, nullptr},
      {"SIGTERM, SIGHUP at once", false, 0ms, nullptr},
      {"SIGHUP, SIGTERM 5 ms later (while the new config is checked)", true, 5ms, nullptr},
      {"SIGHUP, SIGTERM once the reload is taken", true, 0ms, "restarting the source and the tracker"},
      {"SIGHUP, SIGTERM in the restart window", true, 0ms, "reloaded: starting again"},
      {"SIGHUP, SIGTERM while the new pipeline starts", true, 0ms, "channels ROPETRACK_*"},
  };
  for (const Trial& t : trials) {
    INFO(t.what);
    RunningDaemon d("sig-race");
    REQUIRE(d.notify->wait_for("READY=1", 30s));
    if (t.hup_first) {
      d.child->signal(SIGHUP);
      if (t.wait_line) {
        REQUIRE(d.err->wait_for("received SIGHUP", 10s));
        REQUIRE(d.err->wait_for(t.wait_line, 10s));
      } else {
        std::this_thread::sleep_for(t.gap);  // the gap between two signals is the test's input
      }
      d.child->signal(SIGTERM);
    } else {
      d.child->signal(SIGTERM);
      std::this_thread::sleep_for(t.gap);
      d.child->signal(SIGHUP);
    }
    const auto status = d.child->wait_exit(3000ms);
    REQUIRE(status);
    CHECK(svc_test::exit_code(*status) == 0);
  }
}

namespace {
// Runs `body` under run_or_exit_on_oom in a thread of a forked child; the child's wait status.
int oom_child_status(void (*body)()) {
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    std::thread t([body] { ropetrack::service::run_or_exit_on_oom("a test thread", body); });
    t.join();
    _exit(0);  // not reached
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  return status;
}
}  // namespace

TEST_CASE("out of memory in a daemon thread ends the process with status 71 and a line, not an abort",
          "[faults][signals]") {
  const int status = oom_child_status([] { throw std::bad_alloc(); });
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == ropetrack::service::kExitNoMemory);
}

TEST_CASE("an OpenCV out-of-memory error in a daemon thread ends the process with status 71", "[faults][signals]") {
  // cv::Mat allocates through fastMalloc, which throws cv::Exception (StsNoMem), not bad_alloc:
  // it escaped the thread (std::terminate, an abort) or was reported as a bad source (78).
  const int status = oom_child_status([] { cv::Mat huge(1 << 30, 1 << 30, CV_8UC3); });
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == ropetrack::service::kExitNoMemory);
  CHECK(ropetrack::driver::is_out_of_memory(cv::Exception(cv::Error::StsNoMem, "x", "f", "file", 1)));
  CHECK_FALSE(ropetrack::driver::is_out_of_memory(cv::Exception(cv::Error::StsBadArg, "x", "f", "file", 1)));
  CHECK(ropetrack::driver::is_out_of_memory(
      std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again))));
  // TBB's (OpenCV's parallel loops) thread that cannot start, seen at ulimit -v 280000.
  CHECK(ropetrack::driver::is_out_of_memory(
      std::runtime_error("pthread_create has failed: Resource temporarily unavailable")));
  CHECK_FALSE(ropetrack::driver::is_out_of_memory(std::runtime_error("pthread_create has failed: Invalid argument")));
}

#if !defined(__SANITIZE_ADDRESS__)  // ASan reserves terabytes of address space: no ulimit -v run
TEST_CASE("ropetrackd under an address-space limit exits 0 or 71 and never aborts", "[faults][signals]") {
  // Out of memory strikes a different place at each limit: the source's first image, the
  // publisher's thread, the daemon's threads, Bullet's pools, the capture thread. Every one must
  // end in status 71 with a line (or 0 when the limit is enough). Below about 205 MB the loader
  // cannot map the libraries (127); a library's own static initialiser that runs out (before
  // main, no ropetrackd line) is outside the daemon and allowed.
  const auto dir = svc_test::make_temp_dir("oom-limits");
  const auto config = write_yaml(dir / "c.yaml", "daemon:\n  source: synthetic:static\n");
  int out_of_memory = 0;
  for (int limit_kb = 214000; limit_kb <= 304000; limit_kb += 6000) {
    INFO("ulimit -v " << limit_kb);
    Child child({"/bin/bash", "-c", "ulimit -v " + std::to_string(limit_kb) + " && exec \"$0\" \"$@\"",
                 svc_test::ropetrackd_path(), "--config", config.string()},
                {"LCM_DEFAULT_URL=memq://"}, dir / "out", dir / "err");
    const auto status = child.wait_exit(60s);
    REQUIRE(status);
    const std::string err = svc_test::read_text(dir / "err");
    INFO("stderr: " << err);
    const bool before_main = err.find("ropetrackd") == std::string::npos;
    if (WIFSIGNALED(*status) || (WIFEXITED(*status) && WEXITSTATUS(*status) == 134)) {
      CHECK(before_main);
      continue;
    }
    REQUIRE(WIFEXITED(*status));
    const int code = WEXITSTATUS(*status);
    CHECK((code == 0 || code == ropetrack::service::kExitNoMemory || (code == 127 && before_main)));
    if (code == ropetrack::service::kExitNoMemory) {
      ++out_of_memory;
      CHECK_THAT(err, Catch::Contains("out of memory in "));
    }
  }
  CHECK(out_of_memory >= 3);  // the sweep reached the daemon's own allocations
  fs::remove_all(dir);
}
#endif
