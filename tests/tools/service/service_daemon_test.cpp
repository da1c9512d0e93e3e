// The daemon pipeline in-process, with scripted sources and a stand-in tracker step: ordering and
// no drops for recordings, drop-oldest for live sources, device loss and recovery, the watchdog
// rule (pings only while the pipeline makes progress or rides out a lost device), prompt stop.
#include <catch2/catch.hpp>

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "ropetrack/gripper_state_t.hpp"
#include "ropetrack/rgbd_frame_t.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/service/daemon.hpp"
#include "ropetrack/service/logging.hpp"
#include "service_test_util.hpp"

using ropetrack::config::DaemonOptions;
using ropetrack::config::LogLevel;
using ropetrack::driver::DeviceState;
using ropetrack::driver::FrameSource;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;

using namespace ropetrack;
using namespace ropetrack::service;
using namespace std::chrono_literals;

namespace {

RgbdFrame tiny_frame(int64_t sequence) {
  RgbdFrame f;
  f.sequence = sequence;
  f.utime = 1000000 + sequence * 33333;
  f.intrinsics.width = 8;
  f.intrinsics.height = 6;
  f.intrinsics.cx = 3.5;
  f.intrinsics.cy = 2.5;
  f.bgr = cv::Mat(6, 8, CV_8UC3, cv::Scalar(0, 0, 255));
  f.depth_mm = cv::Mat(6, 8, CV_16UC1, cv::Scalar(1000));
  return f;
}

tracker::TrackResult fake_step(const RgbdFrame& frame) {
  tracker::TrackResult r;
  r.utime = frame.utime;
  r.sequence = frame.sequence;
  r.status = tracker::TrackingStatus::kTracking;
  r.has_state = true;
  r.nodes = Eigen::MatrixX3d::Constant(4, 3, static_cast<double>(frame.sequence));
  r.timings = {{"segmentation", 0.5}, {"total", 1.0}};
  // Typed events and the end anchoring, as the tracker counts and measures them.
  r.counters.events[static_cast<size_t>(tracker::TrackEvent::kEndSlid)] = frame.sequence;
  r.end_slide.slide = 0.001 * static_cast<double>(frame.sequence);
  r.end_slide.first_seen = true;
  return r;
}

/// A tracker step that counts its calls, so a test can wait (on a condition variable, not a
/// sleep) until the daemon has tracked what it expects.
struct StepCounter {
  std::mutex m;
  std::condition_variable cv;
  int steps = 0;
  std::function<void(const RgbdFrame&)> before;  ///< optional, runs first (outside the lock)

  TrackStep step() {
    return [this](const RgbdFrame& f) {
      if (before) before(f);
      std::lock_guard lock(m);
      ++steps;
      cv.notify_all();
      return fake_step(f);
    };
  }
  /// Waits up to `timeout` for `done(steps)`; true if it came.
  template <class Pred>
  bool wait_for(std::chrono::milliseconds timeout, Pred done) {
    std::unique_lock lock(m);
    return cv.wait_for(lock, timeout, [&] { return done(steps); });
  }
};

/// A scripted source. Offline: the script, then end of stream. Live: the script, then whatever
/// `after_script` says (frames every few ms, timeouts, or blocking until interrupt()).
class ScriptedSource : public FrameSource {
 public:
  enum class After { kBlock, kFrames, kTimeouts, kLost };
  ScriptedSource(std::vector<SourceStatus> script, bool live) : script_(std::move(script)), live_(live) {}

  SourceStatus read(RgbdFrame& frame) override {
    std::unique_lock lock(mutex_);
    if (next_ == 1 && hold_after_first_) changed_.wait(lock, [&] { return !hold_after_first_ || interrupted_; });
    if (next_ < script_.size()) {
      const SourceStatus s = script_[next_++];
      if (s == SourceStatus::kFrame) frame = tiny_frame(sequence_++);
      if (next_ == script_.size()) script_done_.notify_all();
      return s;
    }
    if (!live_) return SourceStatus::kEndOfStream;
    switch (after_) {
      case After::kFrames:
        // A 200 Hz camera: the wait is the camera's frame period, not a synchronisation.
        changed_.wait_for(lock, 5ms, [&] { return interrupted_; });
        if (interrupted_) return SourceStatus::kTimeout;
        frame = tiny_frame(sequence_++);
        return SourceStatus::kFrame;
      case After::kTimeouts:
        changed_.wait_for(lock, 20ms, [&] { return interrupted_ || after_ != After::kTimeouts; });
        return SourceStatus::kTimeout;
      case After::kLost:
        changed_.wait_for(lock, 20ms, [&] { return interrupted_ || after_ != After::kLost; });
        return SourceStatus::kReconnecting;
      case After::kBlock:
        changed_.wait(lock, [&] { return interrupted_ || after_ != After::kBlock; });
        return SourceStatus::kTimeout;
    }
    return SourceStatus::kTimeout;
  }
  bool is_live() const override { return live_; }
  std::string uri() const override { return "scripted:"; }
  void interrupt() override {
    std::lock_guard lock(mutex_);
    interrupted_ = true;
    changed_.notify_all();
  }
  void set_after(After after) {
    std::lock_guard lock(mutex_);
    after_ = after;
    changed_.notify_all();
  }
  /// The second read waits for release(): the first frame is then surely with the tracker.
  void hold_after_first() { hold_after_first_ = true; }
  void release() {
    std::lock_guard lock(mutex_);
    hold_after_first_ = false;
    changed_.notify_all();
  }
  void wait_script_done() {
    std::unique_lock lock(mutex_);
    script_done_.wait(lock, [&] { return next_ >= script_.size(); });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_, script_done_;
  std::vector<SourceStatus> script_;
  size_t next_ = 0;
  int64_t sequence_ = 0;
  bool live_;
  bool interrupted_ = false;
  bool hold_after_first_ = false;
  After after_ = After::kBlock;
};

std::vector<SourceStatus> frames(int n) {
  return std::vector<SourceStatus>(static_cast<size_t>(n), SourceStatus::kFrame);
}

/// Hands the daemon a source the test keeps a pointer to.
SourceOpener give(std::unique_ptr<ScriptedSource>& holder) {
  return [&holder](const std::string&, const SourceOptions&) -> std::unique_ptr<FrameSource> {
    if (!holder) throw SourceError(SourceError::Kind::kFatal, "source given twice");
    return std::move(holder);
  };
}

DaemonOptions test_options(const std::filesystem::path& log) {
  DaemonOptions o;
  o.source = "scripted:";
  o.lcm_url = "file://" + log.string() + "?mode=w";
  o.status_period_s = 0.1;
  o.reopen_interval_s = 0.05;
  return o;
}

struct QuietLogs {
  QuietLogs() {
    LogConfig c;
    c.level = std::getenv("SVC_TEST_LOGS") ? LogLevel::kDebug : LogLevel::kError;
    configure_logging(c);
  }
  ~QuietLogs() { configure_logging(LogConfig{}); }
};

}  // namespace

TEST_CASE("daemon: a recording is tracked in order, nothing dropped, READY once, exit 0", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("daemon");
  svc_test::NotifySocket notify(dir / "notify.sock");
  auto source = std::make_unique<ScriptedSource>(frames(40), false);
  DaemonOptions options = test_options(dir / "out.lcmlog");
  options.queue_depth = 1;
  Daemon daemon(options, fake_step, SystemdNotifier(notify.path(), std::nullopt), give(source));
  REQUIRE(daemon.run() == kExitOk);
  const DaemonStats s = daemon.stats();
  CHECK(s.frames_received == 40);
  CHECK(s.frames_tracked == 40);
  CHECK(s.frames_dropped == 0);
  CHECK(s.publish_queue_drops == 0);
  CHECK(s.results_published == 40);
  CHECK(s.latencies_ms.size() == 40);

  const auto events = svc_test::read_lcm_log(dir / "out.lcmlog");
  const auto states = svc_test::decode_channel<ropetrack::rope_state_t>(events, "ROPETRACK_ROPE_STATE");
  REQUIRE(states.size() == 40);
  for (size_t i = 0; i < states.size(); ++i) {
    CHECK(states[i].sequence == static_cast<int64_t>(i));
    CHECK(states[i].num_nodes == 4);
    CHECK(states[i].positions[0][0] == static_cast<double>(i));
  }
  CHECK(svc_test::decode_channel<ropetrack::point_cloud_t>(events, "ROPETRACK_CLOUD").size() == 40);
  CHECK(svc_test::decode_channel<ropetrack::rgbd_frame_t>(events, "ROPETRACK_FRAME").empty());
  const auto statuses = svc_test::decode_channel<ropetrack::tracker_status_t>(events, "ROPETRACK_STATUS");
  REQUIRE_FALSE(statuses.empty());
  CHECK(statuses.back().frames_tracked == 40);
  CHECK(statuses.back().device_state == +ropetrack::tracker_status_t::DEVICE_END_OF_STREAM);
  CHECK(statuses.back().stage_names == std::vector<std::string>{"segmentation", "total"});
  // Every event kind by name with its count, and the last frame's end anchoring.
  const ropetrack::tracker_status_t& last = statuses.back();
  REQUIRE(last.num_event_kinds == tracker::kNumTrackEvents);
  const auto slid = std::find(last.event_names.begin(), last.event_names.end(), "end_slid");
  REQUIRE(slid != last.event_names.end());
  CHECK(last.event_counts[static_cast<size_t>(slid - last.event_names.begin())] == 39);
  CHECK(last.simulation_restarts == 0);
  CHECK(last.end_slide_m == Approx(0.039));
  CHECK(last.first_end_seen == 1);
  CHECK(last.last_end_seen == 0);

  int ready = 0;
  while (auto m = notify.receive(0ms)) ready += m->find("READY=1") != std::string::npos;
  CHECK(ready == 1);
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: its threads are named, so top -H and ps -L show which one costs what", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("daemon-names");
  auto source = std::make_unique<ScriptedSource>(frames(3), false);
  std::mutex mutex;
  std::set<std::string> step_threads;
  auto named_step = [&](const RgbdFrame& frame) {
    char name[16] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    std::lock_guard<std::mutex> lock(mutex);
    step_threads.insert(name);
    return fake_step(frame);
  };
  Daemon daemon(test_options(dir / "out.lcmlog"), named_step, SystemdNotifier(), give(source));
  REQUIRE(daemon.run() == kExitOk);
  CHECK(step_threads == std::set<std::string>{"rt-tracking"});
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: raw frames are published only when asked, before their state", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("frames");
  auto source = std::make_unique<ScriptedSource>(frames(5), false);
  DaemonOptions options = test_options(dir / "out.lcmlog");
  options.publish_frames = true;
  options.channel_prefix = "CAM2";
  Daemon daemon(options, fake_step, SystemdNotifier("", std::nullopt), give(source));
  REQUIRE(daemon.run() == kExitOk);
  const auto events = svc_test::read_lcm_log(dir / "out.lcmlog");
  const auto frames_out = svc_test::decode_channel<ropetrack::rgbd_frame_t>(events, "CAM2_FRAME");
  REQUIRE(frames_out.size() == 5);
  CHECK(frames_out[3].sequence == 3);
  CHECK(frames_out[3].depth.width == 8);
  // Each frame precedes the rope state computed from it.
  std::vector<std::string> order;
  for (const auto& e : events) {
    if (e.channel == "CAM2_FRAME" || e.channel == "CAM2_ROPE_STATE") order.push_back(e.channel);
  }
  REQUIRE(order.size() == 10);
  for (size_t i = 0; i < order.size(); i += 2) {
    CHECK(order[i] == "CAM2_FRAME");
    CHECK(order[i + 1] == "CAM2_ROPE_STATE");
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: frame_compression lossless publishes frames that decode bit for bit", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("framezstd");
  auto source = std::make_unique<ScriptedSource>(frames(3), false);
  DaemonOptions options = test_options(dir / "out.lcmlog");
  options.publish_frames = true;
  options.frame_compression = "lossless";
  Daemon daemon(options, fake_step, SystemdNotifier("", std::nullopt), give(source));
  REQUIRE(daemon.run() == kExitOk);
  const auto events = svc_test::read_lcm_log(dir / "out.lcmlog");
  int decoded = 0;
  for (const auto& e : events) {
    if (e.channel != "ROPETRACK_FRAME") continue;
    RgbdFrame out;
    std::string error;
    REQUIRE(ropetrack::wire::decode_rgbd_frame(e.data.data(), e.data.size(), out, &error));
    ropetrack::rgbd_frame_t msg;
    REQUIRE(ropetrack::wire::safe_decode(e.data.data(), e.data.size(), msg, &error));
    std::string codec;
    CHECK(ropetrack::wire::image_compression(msg.depth, codec));
    const RgbdFrame expected = tiny_frame(out.sequence);
    CHECK(cv::countNonZero(out.depth_mm != expected.depth_mm) == 0);
    cv::Mat diff;
    cv::absdiff(out.bgr, expected.bgr, diff);
    CHECK(cv::countNonZero(diff.reshape(1)) == 0);
    ++decoded;
  }
  CHECK(decoded == 3);
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: a live source faster than the tracker loses the oldest frames, counted", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("drops");
  // Ten frames, then a timeout: reading the timeout means the tenth frame has been queued.
  std::vector<SourceStatus> script = frames(10);
  script.push_back(SourceStatus::kTimeout);
  auto source = std::make_unique<ScriptedSource>(script, true);
  ScriptedSource* src = source.get();
  src->hold_after_first();
  // The first step holds the tracker until the camera has delivered all ten frames: frame 0 is
  // tracked, 1..7 are pushed out of the two-frame queue by the newer ones, 8 and 9 are tracked.
  StepCounter counter;
  counter.before = [src](const RgbdFrame& f) {
    if (f.sequence == 0) {
      src->release();
      src->wait_script_done();
    }
  };
  DaemonOptions options = test_options(dir / "out.lcmlog");
  options.queue_depth = 2;
  Daemon daemon(options, counter.step(), SystemdNotifier("", std::nullopt), give(source));
  int status = -1;
  std::thread runner([&] { status = daemon.run(); });
  // Frame 0, then the two newest.
  if (!counter.wait_for(10s, [](int steps) { return steps == 3; })) {
    const DaemonStats s = daemon.stats();
    FAIL_CHECK("steps " << counter.steps << ", received " << s.frames_received << ", dropped " << s.frames_dropped);
  }
  const DaemonStats s = daemon.stats();
  CHECK(s.frames_received == 10);
  CHECK(s.frames_dropped == 7);
  daemon.request_stop();
  runner.join();
  CHECK(status == kExitOk);
  const auto events = svc_test::read_lcm_log(dir / "out.lcmlog");
  const auto states = svc_test::decode_channel<ropetrack::rope_state_t>(events, "ROPETRACK_ROPE_STATE");
  REQUIRE(states.size() == 3);
  CHECK(states[0].sequence == 0);
  CHECK(states[1].sequence == 8);
  CHECK(states[2].sequence == 9);
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: a lost device is reported and recovered from without exiting", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("lost");
  std::vector<SourceStatus> script = frames(3);
  for (auto s : {SourceStatus::kDeviceLost, SourceStatus::kReconnecting, SourceStatus::kReconnecting})
    script.push_back(s);
  for (auto s : frames(3)) script.push_back(s);
  auto source = std::make_unique<ScriptedSource>(script, true);
  StepCounter counter;
  Daemon daemon(test_options(dir / "out.lcmlog"), counter.step(), SystemdNotifier("", std::nullopt), give(source));
  int status = -1;
  std::thread runner([&] { status = daemon.run(); });
  // All six frames delivered, and every one not dropped by the live queue tracked.
  REQUIRE(counter.wait_for(10s, [&](int steps) {
    const DaemonStats s = daemon.stats();
    return s.frames_received == 6 && steps == s.frames_received - s.frames_dropped;
  }));
  const DaemonStats s = daemon.stats();
  CHECK(s.device_losses == 1);
  CHECK(s.device == DeviceState::kStreaming);
  daemon.request_stop();
  runner.join();
  CHECK(status == kExitOk);
  const auto events = svc_test::read_lcm_log(dir / "out.lcmlog");
  std::vector<int8_t> states;
  for (const auto& st : svc_test::decode_channel<ropetrack::tracker_status_t>(events, "ROPETRACK_STATUS")) {
    if (states.empty() || states.back() != st.device_state) states.push_back(st.device_state);
  }
  // streaming -> lost -> reconnecting -> streaming, each published as it happened.
  const std::vector<int8_t> expected{
      ropetrack::tracker_status_t::DEVICE_STREAMING, ropetrack::tracker_status_t::DEVICE_LOST,
      ropetrack::tracker_status_t::DEVICE_RECONNECTING, ropetrack::tracker_status_t::DEVICE_STREAMING};
  CHECK(std::search(states.begin(), states.end(), expected.begin(), expected.end()) != states.end());
  // Without a camera the last frame's TRACKING is stale: every status says LOST meanwhile.
  int without_camera = 0, promised = 0;
  for (const auto& st : svc_test::decode_channel<ropetrack::tracker_status_t>(events, "ROPETRACK_STATUS")) {
    if (st.device_state != ropetrack::tracker_status_t::DEVICE_LOST &&
        st.device_state != ropetrack::tracker_status_t::DEVICE_RECONNECTING)
      continue;
    ++without_camera;
    promised += st.tracking_status != ropetrack::rope_state_t::STATUS_LOST;
  }
  CHECK(without_camera >= 2);
  CHECK(promised == 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: the watchdog is pinged while frames flow or a lost device is being reconnected, not when stalled",
          "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("watchdog");
  svc_test::NotifySocket notify(dir / "notify.sock");
  auto source = std::make_unique<ScriptedSource>(frames(1), true);
  ScriptedSource* src = source.get();
  src->set_after(ScriptedSource::After::kFrames);
  DaemonOptions options = test_options(dir / "out.lcmlog");
  options.publish_cloud = false;
  options.stale_after_ms = 300;
  // WATCHDOG_USEC = 200 ms: pings due every 100 ms.
  Daemon daemon(options, fake_step, SystemdNotifier(notify.path(), std::chrono::microseconds(200000)), give(source));
  int status = -1;
  std::thread runner([&] { status = daemon.run(); });

  REQUIRE(notify.wait_for("READY=1", 5s));
  CHECK(notify.count_for("WATCHDOG=1", 600ms) >= 3);

  src->set_after(ScriptedSource::After::kTimeouts);  // frozen camera: connected, no frames
  notify.count_for("WATCHDOG=1", 250ms);  // a ping for the last interval with frames may still come
  CHECK(notify.count_for("WATCHDOG=1", 600ms) == 0);
  // No frame for stale_after_ms: the last TRACKING is not promised any more.
  CHECK(notify.wait_for("STATUS=lost (no frame tracked for ", 2s));

  src->set_after(ScriptedSource::After::kLost);  // unplugged: the source reconnects
  CHECK(notify.wait_for("STATUS=waiting for camera: scripted: lost, device reconnecting, ", 2s));
  CHECK(notify.wait_for("WATCHDOG=1", 2s));

  src->set_after(ScriptedSource::After::kFrames);  // back
  CHECK(notify.wait_for("STATUS=tracking at ", 2s));
  CHECK(notify.count_for("WATCHDOG=1", 600ms) >= 3);

  // Read while it stops: the notify socket queues only net.unix.max_dgram_qlen (10 here)
  // datagrams, and the pings and STATUS= lines of a slow stop would crowd STOPPING=1 out.
  std::chrono::steady_clock::duration stop_took{};
  std::thread stopper([&] {
    const auto before = std::chrono::steady_clock::now();
    daemon.request_stop();
    runner.join();
    stop_took = std::chrono::steady_clock::now() - before;
  });
  CHECK(notify.wait_for("STOPPING=1", 2s));
  stopper.join();
  CHECK(stop_took < 1s);
  CHECK(status == kExitOk);
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: stop interrupts a blocking read well within a second", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("stop");
  auto source = std::make_unique<ScriptedSource>(frames(2), true);  // then blocks until interrupt()
  StepCounter counter;
  Daemon daemon(test_options(dir / "out.lcmlog"), counter.step(), SystemdNotifier("", std::nullopt), give(source));
  int status = -1;
  std::thread runner([&] { status = daemon.run(); });
  REQUIRE(counter.wait_for(10s, [](int steps) { return steps == 2; }));
  const auto before = std::chrono::steady_clock::now();
  daemon.request_stop();
  runner.join();
  CHECK(std::chrono::steady_clock::now() - before < 1s);
  CHECK(status == kExitOk);
  CHECK_FALSE(daemon.capture_stuck());
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: an unusable source or LCM URL is fatal (78), an absent camera is retried", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("open");
  {
    auto opener = [](const std::string& uri, const SourceOptions&) -> std::unique_ptr<FrameSource> {
      throw SourceError(SourceError::Kind::kFatal, "source '" + uri + "': unknown scheme");
    };
    Daemon daemon(test_options(dir / "a.lcmlog"), fake_step, SystemdNotifier("", std::nullopt), opener);
    CHECK(daemon.run() == kExitConfig);
  }
  {
    int attempts = 0;
    auto opener = [&](const std::string&, const SourceOptions&) -> std::unique_ptr<FrameSource> {
      if (++attempts < 3) throw SourceError(SourceError::Kind::kRecoverable, "no device");
      return std::make_unique<ScriptedSource>(frames(4), false);
    };
    Daemon daemon(test_options(dir / "b.lcmlog"), fake_step, SystemdNotifier("", std::nullopt), opener);
    CHECK(daemon.run() == kExitOk);
    CHECK(attempts == 3);
    CHECK(daemon.stats().frames_tracked == 4);
  }
  {
    DaemonOptions options = test_options(dir / "c.lcmlog");
    options.lcm_url = "nonsense://";
    auto source = std::make_unique<ScriptedSource>(frames(1), false);
    Daemon daemon(options, fake_step, SystemdNotifier("", std::nullopt), give(source));
    CHECK(daemon.run() == kExitConfig);  // an LCM URL LCM cannot open: a config error, not retried
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: a rope of another colour: STATUS= says what the camera sees and which keys to set", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("colour");
  svc_test::NotifySocket notify(dir / "notify.sock");
  auto source = std::make_unique<ScriptedSource>(frames(1), true);
  source->set_after(ScriptedSource::After::kFrames);
  // The tracker's hint as Tracker::step gives it for a blue rope (tracker tests: colour_hint_test).
  auto no_rope_colour = [](const RgbdFrame& frame) {
    tracker::TrackResult r = fake_step(frame);
    r.status = tracker::TrackingStatus::kInitializing;
    r.has_state = false;
    r.nodes.resize(0, 3);
    tracker::ColourHint hint;
    hint.seconds = 3.5;
    hint.survey.foreground_pixels = 2000;
    hint.survey.coloured_pixels = 1900;
    hint.survey.dominant_hues.resize(1);
    hint.survey.dominant_hues[0].hue_min = 114;
    hint.survey.dominant_hues[0].hue_max = 123;
    hint.survey.dominant_hues[0].share = 0.95;
    hint.survey.proposed.hue_min = 116;
    hint.survey.proposed.hue_max = 124;
    hint.survey.dominant_hues[0].proposed = hint.survey.proposed;  // as the survey has it: the largest's
    r.colour_hint = hint;
    return r;
  };
  Daemon daemon(test_options(dir / "out.lcmlog"), no_rope_colour, SystemdNotifier(notify.path(), std::nullopt),
                give(source));
  int status = -1;
  std::thread runner([&] { status = daemon.run(); });
  CHECK(notify.wait_for("STATUS=initializing at ", 5s));
  CHECK(
      notify.wait_for("; no rope colour in view for 3.5 s: 0 of 2000 foreground pixels match perception.segmentation "
                      "(hue 170..10, saturation >= 120, value 50..255); the foreground's hues: 114..123 95 %; if the "
                      "largest is the rope, set perception.segmentation hue_min: 116, hue_max: 124",
                      5s));
  daemon.request_stop();
  runner.join();
  CHECK(status == kExitOk);
  // The same hint on the status channel, as numbers (tracker_status_t's colour hint fields).
  const auto statuses = svc_test::decode_channel<ropetrack::tracker_status_t>(
      svc_test::read_lcm_log(dir / "out.lcmlog"), "ROPETRACK_STATUS");
  const auto hinted =
      std::find_if(statuses.begin(), statuses.end(), [](const auto& st) { return st.colour_hint != 0; });
  REQUIRE(hinted != statuses.end());
  CHECK(hinted->colour_hint_seconds == 3.5f);
  CHECK(hinted->foreground_pixels == 2000);
  CHECK(hinted->rope_colour_pixels == 0);
  REQUIRE(hinted->num_hue_windows == 1);
  CHECK(hinted->hue_window_min[0] == 114);
  CHECK(hinted->hue_window_max[0] == 123);
  CHECK(hinted->hue_window_share[0] == 0.95f);
  CHECK(hinted->proposed_hue_min[0] == 116);
  CHECK(hinted->proposed_hue_max[0] == 124);
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: with no camera STATUS= says waiting for camera and why until it streams", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("nocamera");
  svc_test::NotifySocket notify(dir / "notify.sock");
  std::atomic<bool> plugged{false};
  auto opener = [&](const std::string&, const SourceOptions&) -> std::unique_ptr<FrameSource> {
    if (!plugged) throw SourceError(SourceError::Kind::kRecoverable, "source 'openni': no OpenNI2 device attached");
    return std::make_unique<ScriptedSource>(frames(3), false);
  };
  Daemon daemon(test_options(dir / "out.lcmlog"), fake_step, SystemdNotifier(notify.path(), std::nullopt), opener);
  int status = -1;
  std::thread runner([&] { status = daemon.run(); });
  std::string line;
  for (int i = 0; i < 50 && line.empty(); ++i) {
    const auto m = notify.receive(2s);
    if (m && m->rfind("STATUS=", 0) == 0) line = *m;
  }
  CHECK(line.rfind(
            "STATUS=waiting for camera: source 'openni': no OpenNI2 device attached, device reconnecting, 0 frames",
            0) == 0);
  CHECK(line.find("capturing background") == std::string::npos);
  plugged = true;  // the next retry opens it
  CHECK(notify.wait_for("READY=1", 5s));
  runner.join();  // the recording ends
  CHECK(status == kExitOk);
  std::filesystem::remove_all(dir);
}

TEST_CASE("check_startup: the source is opened and the LCM URL tried without touching a log file", "[service]") {
  QuietLogs quiet;
  const auto dir = svc_test::make_temp_dir("check");
  DaemonOptions options = test_options(dir / "out.lcmlog");
  int opened = 0;
  auto ok = [&](const std::string&, const SourceOptions& o) -> std::unique_ptr<FrameSource> {
    ++opened;
    CHECK(o.camera_info_path == "/calib.yaml");
    return std::make_unique<ScriptedSource>(frames(1), false);
  };
  options.camera_info = "/calib.yaml";
  StartupCheck check = check_startup(options, ok);
  CHECK(check.error.empty());
  CHECK(check.note.empty());
  CHECK(opened == 1);
  CHECK_FALSE(std::filesystem::exists(dir / "out.lcmlog"));  // mode=w would have created (or truncated) it

  auto fatal = [](const std::string& uri, const SourceOptions&) -> std::unique_ptr<FrameSource> {
    throw SourceError(SourceError::Kind::kFatal, "source '" + uri + "': no such scene");
  };
  CHECK(check_startup(options, fatal).error == "source 'scripted:': no such scene");
  auto absent = [](const std::string&, const SourceOptions&) -> std::unique_ptr<FrameSource> {
    throw SourceError(SourceError::Kind::kRecoverable, "no device");
  };
  check = check_startup(options, absent);
  CHECK(check.error.empty());
  CHECK(check.note == "waiting for camera: no device");

  const std::vector<std::pair<std::string, std::string>> bad_urls{
      {"nonsense://", "cannot initialise LCM"},
      {"file://" + (dir / "missing" / "x.lcmlog").string() + "?mode=w", "cannot create a file in"},
      {"file://" + dir.string() + "?mode=w", "is a directory"},
      {"file://" + (dir / "absent.lcmlog").string(), "No such file or directory"},
      {"file://" + (dir / "x.lcmlog").string() + "?mode=q", "mode 'q' is not one of r, w or a"},
  };
  for (const auto& [url, expect] : bad_urls) {
    options.lcm_url = url;
    check = check_startup(options, ok);
    INFO(url << " -> " << check.error);
    CHECK_THAT(check.error, Catch::Contains("LCM URL '" + url + "'") && Catch::Contains(expect));
  }
  options.lcm_url = "memq://";
  CHECK(check_startup(options, ok).error.empty());
  std::filesystem::remove_all(dir);
}

TEST_CASE("lcm_url_for_reload: a file:// log in mode w that exists is appended to; any other URL is kept",
          "[service]") {
  const auto dir = svc_test::make_temp_dir("reload-url");
  const std::string log = (dir / "out.lcmlog").string();
  bool changed = true;
  // Not written yet: mode w creates it, as at start.
  CHECK(lcm_url_for_reload("file://" + log + "?mode=w", &changed) == "file://" + log + "?mode=w");
  CHECK_FALSE(changed);
  std::ofstream(log) << "x";
  CHECK(lcm_url_for_reload("file://" + log + "?mode=w", &changed) == "file://" + log + "?mode=a");
  CHECK(changed);
  CHECK(lcm_url_for_reload("file://" + log + "?speed=0&mode=w", &changed) == "file://" + log + "?speed=0&mode=a");
  CHECK(lcm_url_for_reload("file://" + log + "?mode=w&speed=0") == "file://" + log + "?mode=a&speed=0");
  // Only the mode pair: a path or another value that holds "mode=w" is left alone.
  CHECK(lcm_url_for_reload("file://" + log + "?xmode=w", &changed) == "file://" + log + "?xmode=w");
  CHECK_FALSE(changed);
  for (const std::string& kept : {"file://" + log, "file://" + log + "?mode=r", "file://" + log + "?mode=a",
                                  std::string("memq://"), std::string("udpm://239.255.76.67:7667?ttl=0")}) {
    CHECK(lcm_url_for_reload(kept, &changed) == kept);
    CHECK_FALSE(changed);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("daemon: gripper messages on PREFIX_GRIPPERS reach each frame at its time, bad ones counted",
          "[service][grippers]") {
  // In process over memq://: the test publishes on the daemon's own LCM instance.
  const auto dir = svc_test::make_temp_dir("grippers");
  auto source = std::make_unique<ScriptedSource>(frames(8), /*live=*/false);
  ScriptedSource* script = source.get();
  script->hold_after_first();
  DaemonOptions options = test_options(dir / "unused.lcmlog");
  options.lcm_url = "memq://";
  options.grippers = true;
  options.record_dir = (dir / "rec").string();  // the recording holds what the daemon heard
  std::filesystem::create_directories(options.record_dir);
  options.robot_frame = "base";
  options.camera_from_robot = "0.1 0 0 0 0 0 1";  // the robot's base is 10 cm along the camera's x
  std::mutex m;
  std::map<int64_t, std::vector<GripperState>> seen;  // by frame sequence
  StepCounter counter;
  counter.before = [&](const RgbdFrame& f) {
    std::lock_guard lock(m);
    seen[f.sequence] = f.grippers;
  };
  Daemon daemon(options, counter.step(), SystemdNotifier("", std::nullopt), give(source));
  lcm::LCM* bus = nullptr;
  daemon.set_lcm_maker([&](const std::string& url) {
    auto instance = std::make_unique<lcm::LCM>(url);
    bus = instance.get();
    return instance;
  });
  int status = -1;
  std::thread runner([&] { status = daemon.run(); });
  // Frame 0 tracked: the pipeline, its LCM and the subscription are up.
  REQUIRE(counter.wait_for(10s, [](int n) { return n >= 1; }));
  REQUIRE(bus);
  REQUIRE(daemon.gripper_input());
  const std::string channel = "ROPETRACK_GRIPPERS";
  auto send = [&](int64_t utime, const std::string& frame, int id, Eigen::Vector3d at) {
    GripperState g;
    g.id = id;
    g.closed = true;
    g.position = at;
    ropetrack::gripper_state_t msg = wire::to_lcm(utime, frame, {g});
    bus->publish(channel, &msg);
  };
  // Frames are at 1,000,000 + 33,333 k µs (tiny_frame).
  send(1033333, "camera_optical", 0, {0.0, 0.0, 1.0});
  send(1100000, "camera_optical", 0, {0.0, 0.1, 1.0});
  send(1066666, "base", 1, {0.0, 0.0, 1.0});
  const uint8_t garbage[5] = {1, 2, 3, 4, 5};
  bus->publish(channel, garbage, sizeof garbage);  // undecodable
  send(1000000, "camera_optical", 0, {0.0, 0.0, 1.0});  // out of order
  send(1200000, "camera_optical", 0, {std::nan(""), 0.0, 1.0});  // not finite
  send(1200000, "elsewhere", 2, {0.0, 0.0, 1.0});  // unknown frame
  REQUIRE(daemon.gripper_input()->wait_for_messages(7, 10s));
  script->release();
  runner.join();
  CHECK(status == kExitOk);

  std::lock_guard lock(m);
  REQUIRE(seen.size() == 8);
  CHECK(seen[0].empty());  // before the first message
  REQUIRE(seen[1].size() == 1);
  CHECK(seen[1][0].closed);
  CHECK(seen[1][0].position.isApprox(Eigen::Vector3d(0, 0, 1)));
  // Frame 2 (1,066,666): gripper 0 halfway between its two messages, gripper 1 mapped from the base.
  REQUIRE(seen[2].size() == 2);
  CHECK(seen[2][0].position.y() == Approx(0.05).margin(1e-4));
  CHECK(seen[2][1].id == 1);
  CHECK(seen[2][1].position.isApprox(Eigen::Vector3d(0.1, 0, 1)));
  // Frame 7 (1,233,331): both last messages over 100 ms old: absent.
  CHECK(seen[7].empty());
  const GripperInput::Counters c = daemon.gripper_input()->counters();
  CHECK(c.messages == 7);
  CHECK(c.dropped == 4);
  CHECK(c.grippers_seen == 2);
  CHECK(c.by_reason[static_cast<size_t>(GripperInput::Drop::kUndecodable)] == 1);
  CHECK(c.by_reason[static_cast<size_t>(GripperInput::Drop::kOutOfOrder)] == 1);
  CHECK(c.by_reason[static_cast<size_t>(GripperInput::Drop::kBadContent)] == 1);
  CHECK(c.by_reason[static_cast<size_t>(GripperInput::Drop::kUnknownFrame)] == 1);
  const DaemonStats stats = daemon.stats();
  CHECK(stats.gripper_messages == 7);
  CHECK(stats.gripper_messages_dropped == 4);
  int recorded = 0;
  for (const auto& file : std::filesystem::directory_iterator(dir / "rec"))
    for (const auto& e : svc_test::read_lcm_log(file.path())) recorded += e.channel == channel;
  CHECK(recorded == 7);  // every message heard, the bad ones too (the recording is the evidence)
  std::filesystem::remove_all(dir);
}
