#pragma once
// The ropetrackd pipeline: a capture thread (FrameSource) and a tracking thread joined by a
// bounded frame queue (live sources drop the oldest frame and count it; recordings never drop),
// an LCM publishing thread (LcmPublisher), and the caller's thread supervising: status messages
// about once per period, systemd notifications, shutdown.
//
// systemd (sd_notify(3)): READY=1 after the first tracked frame; WATCHDOG=1 from the tracking
// thread at half of WATCHDOG_USEC, but only while the pipeline makes progress — a frame was
// tracked since the last ping, or the source is reporting a lost device it is reconnecting to
// (a known fault the daemon rides out). A source that stops delivering without saying so (frozen
// camera, hung driver) or a hung tracker stops the pings and systemd restarts the service.
// STATUS= about once per status period and at each device change; while there is no camera (not
// opened yet, or lost) it starts "waiting for camera: <reason>"; STOPPING=1 when asked to stop.
//
// Recording (daemon.record_dir): every message handed to LCM is also given to a Recorder, which
// writes it from its own thread to an LCM log in that directory (see recorder.hpp); a full disk
// or a write error is logged, counted and retried while tracking and publishing go on.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <utility>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/estimator/tracker/track_result.hpp"
#include "ropetrack/config/daemon_options.hpp"
#include "ropetrack/service/frame_queue.hpp"
#include "ropetrack/service/gripper_input.hpp"
#include "ropetrack/service/lcm_publisher.hpp"
#include "ropetrack/service/recorder.hpp"
#include "ropetrack/service/sd_notify.hpp"

namespace ropetrack::service {

/// Exit statuses of ropetrackd.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< runtime failure (LCM cannot start, ...): worth a restart
inline constexpr int kExitConfig = 78;  ///< EX_CONFIG: bad config, unknown source URI; a restart cannot help

/// One tracker step (Tracker::step in the daemon; a stand-in in tests).
using TrackStep = std::function<tracker::TrackResult(const RgbdFrame&)>;
using SourceOpener =
    std::function<std::unique_ptr<driver::FrameSource>(const std::string&, const driver::SourceOptions&)>;

struct DaemonStats {
  int64_t frames_received = 0;
  int64_t frames_tracked = 0;
  int64_t frames_dropped = 0;  ///< by the capture queue
  int64_t publish_queue_drops = 0;  ///< results the LCM thread could not keep up with
  int64_t publish_failures = 0;
  int64_t results_published = 0;
  int64_t watchdog_pings = 0;
  int64_t source_timeouts = 0;
  int64_t source_events = 0;  ///< files skipped by a recording source, size changes, ... (logged)
  int64_t device_losses = 0;  ///< transitions streaming -> lost or reconnecting
  int64_t record_events_written = 0;  ///< daemon.record_dir: events in the recording files
  int64_t record_events_dropped = 0;  ///< not recorded: queue full, write failing, left at stop
  int64_t record_write_errors = 0;  ///< failed writes / file creations (disk full, I/O error)
  int64_t record_files = 0;
  int64_t gripper_messages = 0;  ///< PREFIX_GRIPPERS messages received ...
  int64_t gripper_messages_dropped = 0;  ///< ... and skipped (GripperInput)
  int grippers_seen = 0;
  driver::DeviceState device = driver::DeviceState::kStarting;
  std::vector<double> latencies_ms;  ///< capture -> publish of every published rope state (capped)
};

/// The source options the daemon opens `options.source` with.
driver::SourceOptions daemon_source_options(const config::DaemonOptions& options);

/// `ropetrackd --check-config` beyond the config file: the source URI is opened once (and closed)
/// and the LCM URL is tried. `error`: why the daemon would exit 78 (a fatal SourceError, an LCM URL
/// LCM cannot open); `note`: a camera that is absent or busy now (the daemon would wait for it).
/// A file:// LCM URL is checked without creating or truncating its file: mode w (LCM's default
/// for publishing is r) needs a writable existing folder, mode r or a a readable file.
struct StartupCheck {
  std::string error;
  std::string note;
};
StartupCheck check_startup(
    const config::DaemonOptions& options,
    const SourceOpener& opener = [](const std::string& uri, const driver::SourceOptions& o) {
      return driver::open_source(uri, o);
    });

/// The LCM URL a restart after a reload uses in place of `url` (already resolved): a file:// URL
/// in mode w whose file exists becomes mode a, so that a reload appends to the log the daemon
/// has been writing instead of truncating it (README, Service). Any other URL is returned as is.
/// `changed` (optional) is set when the URL was rewritten.
std::string lcm_url_for_reload(const std::string& url, bool* changed = nullptr);

class Daemon {
 public:
  Daemon(
      config::DaemonOptions options, TrackStep step, SystemdNotifier notifier = SystemdNotifier(),
      SourceOpener opener = [](const std::string& uri, const driver::SourceOptions& o) {
        return driver::open_source(uri, o);
      });
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Runs until request_stop() or the end of a recording. Returns kExitOk, kExitFailure or
  /// kExitConfig; the reason has been logged.
  int run();
  /// Thread-safe; run() returns soon after (well within a second).
  void request_stop();
  DaemonStats stats() const;
  /// True if the capture thread was still inside FrameSource::read when run() returned (a driver
  /// that ignores interrupt()); the caller should then exit the process without destructors.
  bool capture_stuck() const { return capture_stuck_; }
  /// True once run() opened the source and the LCM URL and started the pipeline: false when it
  /// returned because they could not be (a reloaded config that cannot start).
  bool started() const { return started_; }
  /// The LCM instance maker for the publisher (a test's memq:// instance); call before run().
  void set_lcm_maker(std::function<std::unique_ptr<lcm::LCM>(const std::string&)> maker) {
    lcm_maker_ = std::move(maker);
  }
  /// The tracker's segmentation, which a colour hint's text names (STATUS=, the log); call before run().
  void set_segmentation(const perception::SegmentationOptions& segmentation) { segmentation_ = segmentation; }
  /// The robot's grippers as heard on PREFIX_GRIPPERS; null before run() starts the pipeline.
  const GripperInput* gripper_input() const { return gripper_input_.get(); }

 private:
  // The phases of run().
  int start();  ///< open the source, recorder and publisher; start the threads
  bool supervise();  ///< status until stop/end/fatal; true when a stop was asked
  void stop_and_report(bool stop_asked);  ///< join, flush, and log the summary
  struct Captured {
    RgbdFrame frame;
    std::chrono::steady_clock::time_point received;
  };
  enum class OpenResult { kOpened, kRetry, kFatal, kFailed };
  driver::SourceOptions source_options() const;
  OpenResult try_open_source(bool log_recoverable);
  void capture_loop();
  void tracking_loop();
  bool open_source_with_retry();
  void set_device_state(driver::DeviceState state);
  void record_timings(const tracker::TrackResult& result);
  /// `periodic`: a status period ended (frame rate over it); otherwise an extra status for an event.
  // Sets s.stale (and the status LOST) from s.device and s.since_last_frame_s.
  void mark_stale(StatusSnapshot& s, bool tracked_any) const;
  StatusSnapshot snapshot(std::chrono::steady_clock::time_point now, bool periodic);
  std::string status_text(const StatusSnapshot& s) const;
  void shutdown_threads();

  config::DaemonOptions options_;
  TrackStep step_;
  SystemdNotifier notifier_;
  SourceOpener opener_;
  std::unique_ptr<Recorder> recorder_;  // before publisher_: the publisher's tap feeds it
  std::unique_ptr<GripperInput> gripper_input_;  // before publisher_: its receiving thread feeds it
  std::unique_ptr<LcmPublisher> publisher_;
  std::function<std::unique_ptr<lcm::LCM>(const std::string&)> lcm_maker_;
  BoundedQueue<Captured> queue_;

  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable wake_;  // supervisor: stop, finish, fatal, device change
  std::condition_variable capture_wake_;  // capture thread: stop during reopen back-off
  std::unique_ptr<driver::FrameSource> source_;
  std::string source_uri_;
  std::string last_open_error_;  // why the source could not be opened (absent, busy), for STATUS=
  bool source_live_ = false;
  bool stop_requested_ = false;
  bool tracking_finished_ = false;
  bool capture_finished_ = false;
  bool fatal_ = false;
  int fatal_exit_ = kExitOk;
  std::vector<driver::DeviceState> device_changes_;  // each change gets its own status message
  driver::DeviceState device_ = driver::DeviceState::kStarting;
  tracker::TrackingStatus tracking_ = tracker::TrackingStatus::kCapturingBackground;
  tracker::TrackCounters tracker_counters_;
  tracker::EndSlide end_slide_;  // of the last tracked frame
  perception::TablePlane table_;
  std::vector<std::pair<std::string, std::vector<double>>> stage_ms_;  // pipeline order; rolling windows
  DaemonStats stats_;
  int64_t tracked_at_last_status_ = 0;
  std::chrono::steady_clock::time_point last_status_time_;
  std::chrono::steady_clock::time_point last_tracked_time_;  // of the last tracked frame
  std::optional<tracker::ColourHint> colour_hint_;  // of the last tracked frame
  perception::SegmentationOptions segmentation_;  // the tracker's (the hint's text names it)
  bool capture_stuck_ = false;
  bool started_ = false;

  std::thread capture_thread_;
  std::thread tracking_thread_;
};

}  // namespace ropetrack::service
