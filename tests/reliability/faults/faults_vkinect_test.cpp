// The camera faults of ropetrackd on the virtual Kinect (driver/virtual_kinect, controlled by
// $ROPETRACK_VKINECT_CONTROL). tests/tools/service/service_vkinect_test.cpp already asserts that a
// frozen camera stops the WATCHDOG=1 pings and that an unplugged camera gives DEVICE_LOST and
// recovers. This adds what it does not check:
// - a stall: the daemon itself stays up and responsive (STATUS= keeps coming, the frame count
//   frozen), says why it withholds the ping (one rate-limited warning), and tracks again after;
// - the camera lost twice and back: both losses counted (STATUS= and the exit summary), tracking
//   resumes after each (frames counted, rope states with STATUS_TRACKING recorded after the last
//   return), the recording (daemon.record_dir) holds the device history; SIGTERM exits 0.
#include <catch2/catch.hpp>

#include "faults_util.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/tracker_status_t.hpp"

using namespace std::chrono_literals;
using faults_test::StderrPipe;
using svc_test::Child;
using svc_test::NotifySocket;
namespace fs = std::filesystem;

namespace {

void control(const fs::path& dir, const std::string& commands) {
  const fs::path tmp = dir / "control.tmp";
  std::ofstream(tmp) << commands;
  fs::rename(tmp, dir / "control");  // the driver polls the file; replace it in one step
}

struct Status {
  std::string text;
  int64_t frames = -1;
  int64_t device_losses = 0;
};

// Reads notifications until a STATUS= line satisfies `done`; counts WATCHDOG=1 pings on the way.
class Monitor {
 public:
  explicit Monitor(NotifySocket& notify) : notify_(notify) {}
  template <class Pred>
  std::optional<Status> until(Pred done, std::chrono::milliseconds timeout) {
    const auto deadline = svc_test::Clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - svc_test::Clock::now());
      if (left.count() <= 0) return std::nullopt;
      const auto m = notify_.receive(left);
      if (!m) return std::nullopt;
      if (m->find("WATCHDOG=1") != std::string::npos) ++pings;
      if (m->rfind("STATUS=", 0) != 0) continue;
      Status s;
      s.text = *m;
      s.frames = faults_test::find_number(*m, ", ([0-9]+) frames,");
      const int64_t losses = faults_test::find_number(*m, ", ([0-9]+) device losses");
      s.device_losses = losses < 0 ? 0 : losses;
      ++statuses;
      if (done(s)) return s;
    }
  }
  int pings = 0;
  int statuses = 0;

 private:
  NotifySocket& notify_;
};

bool has(const Status& s, const std::string& text) { return s.text.find(text) != std::string::npos; }

}  // namespace

TEST_CASE("faults: virtual Kinect stalls and is lost twice - the daemon stays up and counts and tracks again",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("vkf");
  const fs::path rec = dir / "rec";
  fs::create_directory(rec);
  NotifySocket notify(dir / "notify.sock");
  std::ofstream(dir / "c.yaml") << "daemon:\n  source: openni\n  status_period: 0.2\n  read_timeout_ms: 300\n";
  control(dir, "plug\n");
  StderrPipe err(dir / "err.fifo");
  Child child({svc_test::ropetrackd_path(), "--config", (dir / "c.yaml").string(), "--record-dir", rec.string()},
              {"LD_LIBRARY_PATH=" + std::string(ROPETRACK_OPENNI2_PRIVATE_DIR), "ROPETRACK_VKINECT_SCENE=static",
               "ROPETRACK_VKINECT_CONTROL=" + (dir / "control").string(), "NOTIFY_SOCKET=" + notify.path(),
               "WATCHDOG_USEC=600000", "LCM_DEFAULT_URL=memq://"},
              dir / "out", err.path());
  Monitor monitor(notify);
  REQUIRE(notify.wait_for("READY=1", 30s));
  REQUIRE(monitor.until([](const Status& s) { return s.frames >= 10; }, 10s));

  // Stall: connected, no frames.
  control(dir, "freeze\n");
  REQUIRE(err.wait_for("pipeline stalled: no frame tracked for 0.3 s; withholding the watchdog ping", 5s));
  // Notifications sent before the stall may still be queued: skip until four STATUS= lines in a row
  // show the same count (0.6 s without a frame, more than the 0.3 s ping interval).
  int same = 0;
  int64_t count = -1;
  const auto settled = monitor.until(
      [&](const Status& s) {
        same = s.frames == count ? same + 1 : 1;
        count = s.frames;
        return same >= 4;
      },
      5s);
  REQUIRE(settled);
  // From here no pings, yet STATUS= lines keep coming (the supervisor is not hung) with a frozen count.
  monitor.pings = 0;
  monitor.statuses = 0;
  CHECK_FALSE(monitor.until([&](const Status& s) { return s.frames != count; }, 1500ms));
  CHECK(monitor.pings == 0);
  CHECK(monitor.statuses >= 4);
  const auto still = monitor.until([](const Status&) { return true; }, 1s);
  REQUIRE(still);
  CHECK(still->frames == count);
  CHECK_FALSE(child.wait_exit(0ms));
  control(dir, "thaw\n");
  const auto thawed = monitor.until([&](const Status& s) { return s.frames >= still->frames + 10; }, 10s);
  REQUIRE(thawed);
  CHECK(notify.wait_for("WATCHDOG=1", 2s));

  // Lost twice and back.
  int64_t frames = thawed->frames;
  for (int loss = 1; loss <= 2; ++loss) {
    INFO("loss " << loss);
    control(dir, "unplug\n");
    const auto lost =
        monitor.until([](const Status& s) { return has(s, "device lost") || has(s, "device reconnecting"); }, 10s);
    REQUIRE(lost);
    CHECK_FALSE(child.wait_exit(0ms));
    control(dir, "plug\n");
    const auto back = monitor.until([](const Status& s) { return has(s, "device streaming"); }, 20s);
    REQUIRE(back);
    // Tracking again (the tracker may re-initialise first): 30 more frames.
    const auto tracking = monitor.until([&](const Status& s) { return s.frames >= back->frames + 30; }, 10s);
    REQUIRE(tracking);
    CHECK(tracking->device_losses == loss);
    CHECK(tracking->frames > frames);
    frames = tracking->frames;
  }

  const auto exit_code = faults_test::stop_daemon(child, err);
  REQUIRE(exit_code);
  INFO(err.text());
  CHECK(*exit_code == 0);
  CHECK(faults_test::find_number(err.text(), "([0-9]+) device losses") == 2);
  int stall_warnings = 0;
  for (const auto& line : svc_test::lines_of(err.text()))
    stall_warnings += line.find("pipeline stalled") != std::string::npos;
  CHECK(stall_warnings >= 1);
  CHECK(stall_warnings <= 2);  // rate-limited (one per 10 s)

  // The recording: two losses in the device history, and tracked rope states after the last return.
  const auto events = faults_test::read_recordings(rec);
  int losses = 0;
  int8_t previous = -1;
  size_t last_return = 0;
  for (size_t i = 0; i < events.size(); ++i) {
    if (events[i].channel != "ROPETRACK_STATUS") continue;
    ropetrack::tracker_status_t st;
    REQUIRE(st.decode(events[i].data.data(), 0, static_cast<int>(events[i].data.size())) >= 0);
    if (st.device_state == ropetrack::tracker_status_t::DEVICE_LOST && previous != st.device_state) ++losses;
    if (st.device_state == ropetrack::tracker_status_t::DEVICE_STREAMING && previous != st.device_state)
      last_return = i;
    previous = st.device_state;
  }
  CHECK(losses == 2);
  int tracked_after = 0;
  for (size_t i = last_return; i < events.size(); ++i) {
    if (events[i].channel != "ROPETRACK_ROPE_STATE") continue;
    ropetrack::rope_state_t m;
    REQUIRE(m.decode(events[i].data.data(), 0, static_cast<int>(events[i].data.size())) >= 0);
    tracked_after += m.status == ropetrack::rope_state_t::STATUS_TRACKING;
  }
  CHECK(tracked_after >= 10);
  fs::remove_all(dir);
}

TEST_CASE("faults: a wall-clock step back or forward is not a camera event: frames stay in order and tracked",
          "[faults]") {
  // Issue 23, item 4: under a wall clock stepped back 60 s (libfaketime, the monotonic clock
  // untouched) a still rope in full view gave 0 TRACKING and 296 LOST of the next 300 states:
  // frame times followed the wall clock and the tracker skips frames not after the last. A step
  // forward left frames seconds apart.
  const fs::path faketime = ROPETRACK_LIBFAKETIME;
  REQUIRE(fs::exists(faketime));
  // Under ASan the preloaded libfaketime comes before the ASan runtime: allowed, the rest of the
  // test run's ASAN_OPTIONS kept.
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string asan_options =
      "ASAN_OPTIONS=" + std::string(asan && *asan ? std::string(asan) + ":" : "") + "verify_asan_link_order=0";
  for (const std::string step : {"-60", "+60"}) {
    INFO("wall clock stepped by " << step << " s");
    const auto dir = svc_test::make_temp_dir("vk-clock");
    NotifySocket notify(dir / "notify.sock");
    std::ofstream(dir / "c.yaml") << "daemon:\n  source: openni\n  status_period: 0.2\n";
    std::ofstream(dir / "faketime") << "+0\n";
    control(dir, "plug\n");
    StderrPipe err(dir / "err.fifo");
    const fs::path log = dir / "out.lcmlog";
    Child child({svc_test::ropetrackd_path(), "--config", (dir / "c.yaml").string()},
                {"LD_LIBRARY_PATH=" + std::string(ROPETRACK_OPENNI2_PRIVATE_DIR), "ROPETRACK_VKINECT_SCENE=static",
                 "ROPETRACK_VKINECT_CONTROL=" + (dir / "control").string(), "NOTIFY_SOCKET=" + notify.path(),
                 "LCM_DEFAULT_URL=file://" + log.string() + "?mode=w", "LD_PRELOAD=" + faketime.string(),
                 "FAKETIME_TIMESTAMP_FILE=" + (dir / "faketime").string(), "FAKETIME_NO_CACHE=1",
                 "FAKETIME_DONT_FAKE_MONOTONIC=1", asan_options},
                dir / "out", err.path());
    Monitor monitor(notify);
    REQUIRE(notify.wait_for("READY=1", 30s));
    // The scene is 150 frames and loops; its first 10 show an empty table (LOST, rightly), so a
    // state counts from scene frame 30 on (its sequence is the camera's frame index, from 1).
    const auto before = monitor.until([](const Status& s) { return s.frames >= 15; }, 20s);
    REQUIRE(before);
    std::ofstream(dir / "faketime.tmp") << step << "\n";
    fs::rename(dir / "faketime.tmp", dir / "faketime");
    REQUIRE(monitor.until([&](const Status& s) { return s.frames >= before->frames + 100; }, 30s));
    const auto exit_code = faults_test::stop_daemon(child, err);
    REQUIRE(exit_code);
    INFO(err.text());
    CHECK(*exit_code == 0);
    const auto states =
        svc_test::decode_channel<ropetrack::rope_state_t>(svc_test::read_lcm_log(log), "ROPETRACK_ROPE_STATE");
    REQUIRE(static_cast<int64_t>(states.size()) >= before->frames + 100);
    // Every state after the first ones: later than the one before, about a frame apart, TRACKING.
    int out_of_order = 0, far_apart = 0, tracking_after = 0, after = 0;
    for (size_t i = 1; i < states.size(); ++i) {
      const int64_t dt = states[i].utime - states[i - 1].utime;
      out_of_order += dt <= 0;
      // A live source drops frames under load (the ASan build tracks a few a second), but the
      // step forward left gaps of 2.5-3.6 s.
      far_apart += dt > 1000000;
      const int64_t scene_frame = (states[i].sequence - 1) % 150;
      if (static_cast<int64_t>(i) > before->frames + 10 && scene_frame >= 30) {
        ++after;
        tracking_after += states[i].status == ropetrack::rope_state_t::STATUS_TRACKING;
      }
    }
    CHECK(out_of_order == 0);
    CHECK(far_apart == 0);
    REQUIRE(after >= 50);
    std::string statuses;
    for (const auto& m : states) statuses += static_cast<char>('0' + m.status);
    INFO("statuses " << statuses << ", the step after " << before->frames << " frames");
    CHECK(tracking_after == after);
  }
}
