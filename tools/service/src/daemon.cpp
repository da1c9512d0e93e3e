#include "ropetrack/service/daemon.hpp"

#include "ropetrack/config/colour_hint.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <cstdio>
#include <exception>
#include <pthread.h>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include "ropetrack/service/logging.hpp"
#include "ropetrack/estimator/statistics.hpp"

namespace ropetrack::service {
using ropetrack::config::colour_hint_text;
using ropetrack::config::DaemonOptions;
using ropetrack::config::LogLevel;
using ropetrack::config::parse_rigid_transform;
using ropetrack::driver::DeviceState;
using ropetrack::driver::FrameSource;
using ropetrack::driver::is_out_of_memory;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceEvent;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;

namespace {

using Clock = std::chrono::steady_clock;

constexpr size_t kStageWindow = 300;  // frames in the per-stage timing statistics
constexpr size_t kMaxLatencySamples = 1000000;  // about 9 h at 30 Hz
constexpr auto kStopGrace = std::chrono::milliseconds(600);  // for the capture thread to return
// A source that reports lost/timeout without blocking must not make the capture thread spin.
constexpr auto kMinFaultPeriod = std::chrono::milliseconds(50);
constexpr int64_t kEventLines = 10;  // source events logged one line each before rate limiting

const char* tracking_name(tracker::TrackingStatus status) {
  switch (status) {
    case tracker::TrackingStatus::kCapturingBackground: return "capturing background";
    case tracker::TrackingStatus::kInitializing: return "initializing";
    case tracker::TrackingStatus::kTracking: return "tracking";
    case tracker::TrackingStatus::kOccluded: return "occluded";
    case tracker::TrackingStatus::kLost: return "lost";
  }
  return "?";
}

std::string fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

}  // namespace

Daemon::Daemon(DaemonOptions options, TrackStep step, SystemdNotifier notifier, SourceOpener opener)
    : options_(std::move(options)),
      step_(std::move(step)),
      notifier_(std::move(notifier)),
      opener_(std::move(opener)),
      queue_(static_cast<size_t>(std::clamp(options_.queue_depth, 1, 2))) {}

Daemon::~Daemon() {
  request_stop();
  queue_.close();
  if (capture_thread_.joinable()) capture_thread_.join();
  if (tracking_thread_.joinable()) tracking_thread_.join();
}

void Daemon::request_stop() {
  {
    std::lock_guard lock(mutex_);
    stop_requested_ = true;
  }
  wake_.notify_all();
  capture_wake_.notify_all();
}

DaemonStats Daemon::stats() const {
  std::lock_guard lock(mutex_);
  DaemonStats out = stats_;
  out.frames_dropped = queue_.dropped();
  out.device = device_;
  if (gripper_input_) {
    const GripperInput::Counters g = gripper_input_->counters();
    out.gripper_messages = g.messages;
    out.gripper_messages_dropped = g.dropped;
    out.grippers_seen = g.grippers_seen;
  }
  if (publisher_) {
    const auto c = publisher_->counters();
    out.publish_queue_drops = c.queue_drops;
    out.publish_failures = c.publish_failures;
    out.results_published = c.results_published;
  }
  if (recorder_) {
    const auto r = recorder_->counters();
    out.record_events_written = r.events_written;
    out.record_events_dropped = r.events_dropped;
    out.record_write_errors = r.write_errors;
    out.record_files = r.files;
  }
  return out;
}

void Daemon::set_device_state(DeviceState state) {
  DeviceState previous;
  {
    std::lock_guard lock(mutex_);
    if (device_ == state) return;
    previous = device_;
    device_ = state;
    stats_.device = state;
    device_changes_.push_back(state);
    // A loss is leaving streaming involuntarily, whichever of the two the source reports first.
    if ((state == DeviceState::kLost || state == DeviceState::kReconnecting) && previous == DeviceState::kStreaming)
      ++stats_.device_losses;
  }
  wake_.notify_all();
  const std::string uri = source_uri_.empty() ? options_.source : source_uri_;
  switch (state) {
    case DeviceState::kStreaming:
      if (previous == DeviceState::kStarting)
        log_info("streaming from " + uri);
      else
        log_info("device back: streaming from " + uri + " again");
      break;
    case DeviceState::kLost: log_warning("device lost: " + uri + "; reconnecting"); break;
    case DeviceState::kReconnecting:
      if (previous == DeviceState::kStreaming)
        log_warning("device lost: " + uri + "; reconnecting");
      else
        log_debug("reconnecting to " + uri);
      break;
    case DeviceState::kEndOfStream: log_info("end of stream: " + uri); break;
    case DeviceState::kStarting: break;
  }
}

SourceOptions daemon_source_options(const DaemonOptions& options) {
  SourceOptions source_options;
  source_options.realtime = options.realtime;
  source_options.lcm_channel = wire::ChannelNames::with_prefix(options.channel_prefix).frame;
  source_options.width = options.camera_width;
  source_options.height = options.camera_height;
  source_options.fps = options.camera_fps;
  source_options.read_timeout_ms = options.read_timeout_ms;
  source_options.camera_info_path = options.camera_info;
  return source_options;
}

SourceOptions Daemon::source_options() const { return daemon_source_options(options_); }

namespace {

/// A file:// URL's path and mode ("r" when the URL gives none, as LCM's file provider).
bool parse_file_url(const std::string& url, std::string* path, std::string* mode) {
  const std::string scheme = "file://";
  if (url.compare(0, scheme.size(), scheme) != 0) return false;
  const std::string rest = url.substr(scheme.size());
  const auto query = rest.find('?');
  *path = rest.substr(0, query);
  *mode = "r";
  if (query == std::string::npos) return true;
  std::string options = rest.substr(query + 1);
  size_t start = 0;
  while (start <= options.size()) {
    const auto end = std::min(options.find('&', start), options.size());
    const std::string pair = options.substr(start, end - start);
    if (pair.rfind("mode=", 0) == 0) *mode = pair.substr(5);
    start = end + 1;
  }
  return true;
}

std::string check_lcm_url(const std::string& url) {
  std::string path, mode;
  if (parse_file_url(url, &path, &mode)) {
    const std::string what = "LCM URL '" + url + "': ";
    if (path.empty()) return what + "no file named";
    std::error_code ec;
    if (mode == "w") {
      if (std::filesystem::is_directory(path, ec)) return what + path + " is a directory";
      std::string dir = std::filesystem::path(path).parent_path().string();
      if (dir.empty()) dir = ".";
      if (::access(dir.c_str(), W_OK | X_OK) != 0)
        return what + "cannot create a file in " + dir + ": " + std::strerror(errno);
      return {};
    }
    if (mode == "r" || mode == "a") {
      if (::access(path.c_str(), mode == "r" ? R_OK : W_OK) != 0)
        return what + "cannot open " + path + ": " + std::strerror(errno);
      return {};
    }
    return what + "mode '" + mode + "' is not one of r, w or a";
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) return "LCM URL '" + url + "': cannot initialise LCM with it";
  return {};
}

}  // namespace

std::string lcm_url_for_reload(const std::string& url, bool* changed) {
  if (changed) *changed = false;
  std::string path, mode;
  if (!parse_file_url(url, &path, &mode) || mode != "w" || path.empty()) return url;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return url;
  // The mode=w pair is the last one parse_file_url took; every mode=w pair is rewritten.
  std::string out = url;
  for (size_t at = out.find("mode=w"); at != std::string::npos; at = out.find("mode=w", at + 6)) {
    const char before = at == 0 ? '?' : out[at - 1];
    const bool pair_end = at + 6 == out.size() || out[at + 6] == '&';
    if ((before == '?' || before == '&') && pair_end) out[at + 5] = 'a';
  }
  if (changed) *changed = out != url;
  return out;
}

StartupCheck check_startup(const DaemonOptions& options, const SourceOpener& opener) {
  StartupCheck check;
  try {
    opener(options.source, daemon_source_options(options));
  } catch (const SourceError& e) {
    if (e.kind() == SourceError::Kind::kFatal) {
      check.error = e.what();
      return check;
    }
    check.note = std::string("waiting for camera: ") + e.what();
  } catch (const std::exception& e) {
    check.error = std::string("source '") + options.source + "': " + e.what();
    return check;
  }
  check.error = check_lcm_url(resolve_lcm_url(options.lcm_url));
  return check;
}

Daemon::OpenResult Daemon::try_open_source(bool log_recoverable) {
  try {
    std::unique_ptr<FrameSource> source = opener_(options_.source, source_options());
    std::lock_guard lock(mutex_);
    source_uri_ = source->uri();
    source_live_ = source->is_live();
    source_ = std::move(source);
    return OpenResult::kOpened;
  } catch (const SourceError& e) {
    if (e.kind() == SourceError::Kind::kFatal) {
      log_error(e.what());
      return OpenResult::kFatal;
    }
    {
      std::lock_guard lock(mutex_);
      last_open_error_ = e.what();
    }
    if (log_recoverable) {
      log_warning(std::string(e.what()) + "; retrying every " + fixed(options_.reopen_interval_s, 1) + " s");
    } else {
      log_debug(e.what());
    }
    return OpenResult::kRetry;
  } catch (const std::exception& e) {
    if (is_out_of_memory(e)) exit_out_of_memory("opening the source");
    log_error(std::string("source '") + options_.source + "': " + e.what());
    return OpenResult::kFailed;
  }
}

bool Daemon::open_source_with_retry() {
  // run() made the first attempt (and logged why it failed).
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      if (source_) return true;
      const auto back_off = std::chrono::duration<double>(options_.reopen_interval_s);
      if (capture_wake_.wait_for(lock, back_off, [&] { return stop_requested_; })) return false;
    }
    const OpenResult result = try_open_source(false);
    if (result == OpenResult::kOpened) return true;
    if (result != OpenResult::kRetry) {
      std::lock_guard lock(mutex_);
      fatal_ = true;
      fatal_exit_ = result == OpenResult::kFatal ? kExitConfig : kExitFailure;
      wake_.notify_all();
      return false;
    }
  }
}

void Daemon::capture_loop() {
  pthread_setname_np(pthread_self(), "rt-capture");  // `top -H`, `ps -L`: which thread costs what
  if (open_source_with_retry()) {
    RateLimitedLog timeout_log(std::chrono::seconds(10));
    RateLimitedLog drop_log(std::chrono::seconds(10));
    RateLimitedLog event_log(std::chrono::seconds(10));
    int64_t events = 0;
    FrameSource* source;
    bool live;
    {
      std::lock_guard lock(mutex_);
      source = source_.get();
      live = source_live_;
    }
    for (;;) {
      {
        std::lock_guard lock(mutex_);
        if (stop_requested_) break;
      }
      RgbdFrame frame;
      const auto started = Clock::now();
      const SourceStatus status = source->read(frame);
      const auto received = Clock::now();
      // Source events (a skipped file, an image size change): the first ones each get a line, then
      // one line per 10 s with the count.
      for (const SourceEvent& e : source->take_events()) {
        const std::string line = source->uri() + ": " + e.text();
        if (++events <= kEventLines)
          log_warning(line);
        else
          event_log.log(LogLevel::kWarning, line);
        std::lock_guard lock(mutex_);
        ++stats_.source_events;
      }
      {
        std::lock_guard lock(mutex_);
        if (stop_requested_) break;  // interrupted (or a frame nobody will track)
      }
      if (status == SourceStatus::kFrame) {
        {
          std::lock_guard lock(mutex_);
          ++stats_.frames_received;
        }
        set_device_state(DeviceState::kStreaming);
        Captured item{std::move(frame), received};
        if (live) {
          if (!queue_.push_drop_oldest(std::move(item))) {
            drop_log.log(LogLevel::kWarning, "tracker behind: " + std::to_string(queue_.dropped()) +
                                                 " frames dropped by the capture queue so far");
          }
        } else if (!queue_.push_wait(std::move(item))) {
          break;  // closed: stopping
        }
        continue;
      }
      if (status == SourceStatus::kEndOfStream) {
        set_device_state(DeviceState::kEndOfStream);
        break;
      }
      if (status == SourceStatus::kTimeout) {
        {
          std::lock_guard lock(mutex_);
          ++stats_.source_timeouts;
        }
        timeout_log.log(LogLevel::kWarning, "no frame from " + source->uri() + " within " +
                                                std::to_string(options_.read_timeout_ms) + " ms");
      } else {
        set_device_state(status == SourceStatus::kDeviceLost ? DeviceState::kLost : DeviceState::kReconnecting);
      }
      if (received - started < kMinFaultPeriod) {
        std::unique_lock lock(mutex_);
        capture_wake_.wait_for(lock, kMinFaultPeriod, [&] { return stop_requested_; });
      }
    }
  }
  queue_.close();
  {
    std::lock_guard lock(mutex_);
    capture_finished_ = true;
  }
  wake_.notify_all();
}

void Daemon::record_timings(const tracker::TrackResult& result) {
  // Caller holds mutex_.
  for (const tracker::StageTime& stage : result.timings) {
    if (!stage.name) continue;
    auto it = std::find_if(stage_ms_.begin(), stage_ms_.end(), [&](const auto& s) { return s.first == stage.name; });
    if (it == stage_ms_.end()) it = stage_ms_.insert(stage_ms_.end(), {stage.name, {}});
    auto& window = it->second;
    if (window.size() >= kStageWindow) window.erase(window.begin());
    window.push_back(stage.ms);
  }
}

void Daemon::tracking_loop() {
  pthread_setname_np(pthread_self(), "rt-tracking");
  const auto watchdog = notifier_.watchdog_timeout();
  const auto ping_interval =
      watchdog ? std::chrono::duration_cast<Clock::duration>(*watchdog / 2) : Clock::duration::zero();
  const auto pop_timeout = watchdog ? std::min<Clock::duration>(ping_interval, std::chrono::milliseconds(200))
                                    : Clock::duration(std::chrono::milliseconds(200));
  auto next_ping = Clock::now() + ping_interval;
  bool progressed = false;
  bool ready_sent = false;
  RateLimitedLog stall_log(std::chrono::seconds(10));
  RateLimitedLog error_log(std::chrono::seconds(10));
  Captured item;
  bool live = false;
  for (;;) {
    const PopResult popped = queue_.pop_for(item, pop_timeout);
    if (popped == PopResult::kClosed) break;
    if (popped == PopResult::kItem) {
      {
        std::lock_guard lock(mutex_);
        live = source_live_;  // a frame came, so the source is open
      }
      tracker::TrackResult result;
      bool ok = true;
      try {
        // A source with its own gripper input (tum: with grippers.txt) keeps it.
        if (item.frame.grippers.empty() && gripper_input_) item.frame.grippers = gripper_input_->at(item.frame.utime);
        result = step_(item.frame);
      } catch (const std::exception& e) {
        // Out of memory ends the daemon with its documented status (systemd restarts it).
        if (is_out_of_memory(e)) exit_out_of_memory("the tracking thread");
        // Tracker::step reports statuses; a throw is a bug, but one frame must not end the service.
        error_log.log(LogLevel::kError, std::string("tracker step failed: ") + e.what());
        ok = false;
      }
      if (ok) {
        progressed = true;
        {
          std::lock_guard lock(mutex_);
          ++stats_.frames_tracked;
          tracking_ = result.status;
          last_tracked_time_ = Clock::now();
          colour_hint_ = result.colour_hint;
          tracker_counters_ = result.counters;
          end_slide_ = result.end_slide;
          if (result.table.valid) table_ = result.table;
          record_timings(result);
        }
        if (result.colour_hint && std::find(result.events.begin(), result.events.end(),
                                            tracker::TrackEvent::kNoRopeColour) != result.events.end())
          log_warning(colour_hint_text(*result.colour_hint, segmentation_));
        publisher_->enqueue(std::move(result), options_.publish_frames ? &item.frame : nullptr, item.received, !live);
        if (!ready_sent) {
          ready_sent = true;
          notifier_.notify("READY=1\nSTATUS=first frame tracked");
          log_info("first frame tracked: ready");
        }
      }
      item = Captured{};
    }
    if (watchdog) {
      const auto now = Clock::now();
      if (now >= next_ping) {
        DeviceState device;
        {
          std::lock_guard lock(mutex_);
          device = device_;
        }
        const bool riding_out_fault = device == DeviceState::kLost || device == DeviceState::kReconnecting;
        if (progressed || riding_out_fault) {
          notifier_.watchdog_ping();
          std::lock_guard lock(mutex_);
          ++stats_.watchdog_pings;
        } else {
          stall_log.log(LogLevel::kWarning, "pipeline stalled: no frame tracked for " +
                                                fixed(std::chrono::duration<double>(ping_interval).count(), 1) +
                                                " s; withholding the watchdog ping");
        }
        progressed = false;
        next_ping = now + ping_interval;
      }
    }
  }
  {
    std::lock_guard lock(mutex_);
    tracking_finished_ = true;
  }
  wake_.notify_all();
}

void Daemon::mark_stale(StatusSnapshot& s, bool tracked_any) const {
  // A status is a promise about the rope now: a planner must not read TRACKING from a camera that
  // was unplugged seconds ago, or from the last frame of one that stopped sending.
  const bool camera_gone = s.device == DeviceState::kLost || s.device == DeviceState::kReconnecting;
  s.stale = camera_gone || (tracked_any && s.since_last_frame_s * 1000.0 >= options_.stale_after_ms);
  if (s.stale) s.tracking = tracker::TrackingStatus::kLost;
}

StatusSnapshot Daemon::snapshot(Clock::time_point now, bool periodic) {
  StatusSnapshot s;
  s.utime = host_utime();
  if (publisher_) {
    std::vector<double> latencies = publisher_->take_latencies_ms();
    std::lock_guard lock(mutex_);
    auto& all = stats_.latencies_ms;
    const size_t room = kMaxLatencySamples > all.size() ? kMaxLatencySamples - all.size() : 0;
    all.insert(all.end(), latencies.begin(),
               latencies.begin() + static_cast<std::ptrdiff_t>(std::min(room, latencies.size())));
  }
  const auto counters = publisher_ ? publisher_->counters() : LcmPublisher::Counters{};
  std::lock_guard lock(mutex_);
  s.source_uri = source_uri_.empty() ? options_.source : source_uri_;
  s.device = device_;
  s.tracking = tracking_;
  if (stats_.frames_tracked > 0) s.since_last_frame_s = std::chrono::duration<double>(now - last_tracked_time_).count();
  mark_stale(s, stats_.frames_tracked > 0);
  s.tracker_counters = tracker_counters_;
  s.end_slide = end_slide_;
  if (!s.stale) s.colour_hint = colour_hint_;
  const double elapsed = std::chrono::duration<double>(now - last_status_time_).count();
  s.frame_rate_hz = elapsed > 0 ? static_cast<double>(stats_.frames_tracked - tracked_at_last_status_) / elapsed : 0.0;
  if (periodic) {
    tracked_at_last_status_ = stats_.frames_tracked;
    last_status_time_ = now;
  }
  s.frames_received = stats_.frames_received;
  s.frames_tracked = stats_.frames_tracked;
  s.frames_dropped = queue_.dropped();
  s.publish_failures = counters.publish_failures + counters.queue_drops;
  for (const auto& [name, window] : stage_ms_) {
    s.stages.push_back({name, percentile(window, 0.5), percentile(window, 0.99)});
  }
  s.table = table_;
  if (gripper_input_) {
    const GripperInput::Counters g = gripper_input_->counters();
    s.grippers_seen = g.grippers_seen;
    s.gripper_messages = g.messages;
    s.gripper_messages_dropped = g.dropped;
  }
  return s;
}

std::string Daemon::status_text(const StatusSnapshot& s) const {
  int64_t device_losses;
  std::string waiting;  // why there is no camera, if there is none
  {
    std::lock_guard lock(mutex_);
    device_losses = stats_.device_losses;
    if (!source_ && !last_open_error_.empty()) {
      waiting = last_open_error_;
    } else if (s.device == DeviceState::kLost || s.device == DeviceState::kReconnecting) {
      waiting = s.source_uri + " lost";
    }
  }
  // Without a camera the tracker's state says nothing: the reason comes first.
  std::string text;
  if (!waiting.empty()) {
    text = "waiting for camera: " + waiting;
  } else {
    text = tracking_name(s.tracking);
    if (s.stale) text += " (no frame tracked for " + fixed(s.since_last_frame_s, 1) + " s: the state is stale)";
    text += " at " + fixed(s.frame_rate_hz, 1) + " Hz";
  }
  text += std::string(", device ") + to_string(s.device) + ", " + std::to_string(s.frames_tracked) + " frames, " +
          std::to_string(s.frames_dropped) + " dropped";
  if (s.publish_failures > 0) text += ", " + std::to_string(s.publish_failures) + " not published";
  {
    std::lock_guard lock(mutex_);
    if (colour_hint_ && waiting.empty() && !s.stale) text += "; " + colour_hint_text(*colour_hint_, segmentation_);
  }
  if (device_losses > 0) text += ", " + std::to_string(device_losses) + " device losses";
  if (recorder_) {
    const auto r = recorder_->counters();
    text += ", recorded " + std::to_string(r.events_written) + " events";
    if (r.write_errors > 0) {
      text +=
          ", " + std::to_string(r.write_errors) + " record write errors" + (r.failing ? " (recording failing)" : "");
    }
  }
  return text;
}

void Daemon::shutdown_threads() {
  bool stopping;
  {
    std::lock_guard lock(mutex_);
    stopping = stop_requested_ || fatal_;
    stop_requested_ = true;
    if (source_) source_->interrupt();
  }
  capture_wake_.notify_all();
  queue_.close();
  if (stopping) queue_.clear();  // a stop does not wait for the backlog of a recording
  if (capture_thread_.joinable()) {
    std::unique_lock lock(mutex_);
    const bool done = wake_.wait_for(lock, kStopGrace, [&] { return capture_finished_; });
    lock.unlock();
    if (done) {
      capture_thread_.join();
    } else {
      capture_stuck_ = true;
      log_warning("the source did not return from read() within " + std::to_string(kStopGrace.count()) +
                  " ms of the stop request");
    }
  }
  if (tracking_thread_.joinable()) tracking_thread_.join();
}

int Daemon::start() {
  // The first attempt here, so a wrong URI or a missing file ends the daemon with one line.
  const OpenResult opened = try_open_source(true);
  if (opened == OpenResult::kFatal) return kExitConfig;
  if (opened == OpenResult::kFailed) return kExitFailure;
  if (opened == OpenResult::kRetry) set_device_state(DeviceState::kReconnecting);

  if (!options_.record_dir.empty()) {
    Recorder::Options record_options;
    record_options.dir = options_.record_dir;
    record_options.max_file_bytes = static_cast<int64_t>(options_.record_max_mb) << 20;
    record_options.queue_bytes = static_cast<size_t>(options_.record_queue_mb) << 20;
    try {
      recorder_ = std::make_unique<Recorder>(record_options);
    } catch (const RecordDirError& e) {
      log_error(e.what());
      return kExitConfig;
    }
  }

  const std::string url = resolve_lcm_url(options_.lcm_url);
  LcmPublisher::Options publisher_options;
  publisher_options.url = url;
  publisher_options.channels = wire::ChannelNames::with_prefix(options_.channel_prefix);
  publisher_options.frame_name = options_.frame_name;
  publisher_options.publish_cloud = options_.publish_cloud;
  publisher_options.publish_frames = options_.publish_frames;
  wire::parse_frame_compression(options_.frame_compression, publisher_options.frame_encoding.compression);  // checked
  publisher_options.frame_encoding.jpeg_quality = options_.frame_jpeg_quality;
  publisher_options.queue_depth = static_cast<size_t>(options_.publish_queue_depth);
  publisher_options.make_lcm = lcm_maker_;
  // The robot's grippers (docs/design.md, "Grippers"): heard on the same LCM, read at each frame.
  GripperInput::Options gripper_options;
  gripper_options.channel = publisher_options.channels.grippers;
  gripper_options.timeline.max_age_us = static_cast<int64_t>(options_.gripper_max_age_ms) * 1000;
  gripper_options.robot_frame = options_.robot_frame;
  if (!options_.camera_from_robot.empty()) {
    std::string why;
    if (!parse_rigid_transform(options_.camera_from_robot, gripper_options.camera_from_robot, &why)) {
      log_error("daemon.camera_from_robot: " + why);  // the config's check refuses it first
      return kExitConfig;
    }
  }
  if (options_.grippers) {
    gripper_input_ = std::make_unique<GripperInput>(gripper_options);
    GripperInput* grippers = gripper_input_.get();
    Recorder* recorder = recorder_.get();
    const std::string channel = gripper_options.channel;
    // The daemon's recording holds what it heard too, so that `lcmlog:` replays a session with
    // its grippers (docs/design.md, "Grippers").
    publisher_options.subscriptions.push_back({channel, [grippers, recorder, channel](const void* data, size_t size) {
                                                 const int64_t now = host_utime();
                                                 grippers->receive(data, size, now);
                                                 if (recorder) {
                                                   const auto* bytes = static_cast<const uint8_t*>(data);
                                                   recorder->enqueue(channel, now,
                                                                     std::vector<uint8_t>(bytes, bytes + size));
                                                 }
                                               }});
  }
  if (recorder_) {
    Recorder* recorder = recorder_.get();
    publisher_options.tap = [recorder](const std::string& channel, int64_t utime, std::vector<uint8_t> data) {
      recorder->enqueue(channel, utime, std::move(data));
    };
  }
  try {
    publisher_ = std::make_unique<LcmPublisher>(publisher_options);
  } catch (const std::exception& e) {
    if (is_out_of_memory(e)) exit_out_of_memory("starting the publisher");  // its thread, its queue
    // An LCM URL that LCM cannot open is a config error (EX_CONFIG): restarting the unit with
    // the same URL cannot help, and Restart=on-failure does not retry 78.
    log_error(e.what());
    if (recorder_) recorder_->stop(std::chrono::milliseconds(0));
    return kExitConfig;
  }
  log_info("source " + options_.source + ", LCM " + url + ", channels " + options_.channel_prefix + "_*" +
           (options_.publish_frames ? " (raw frames on " + publisher_options.channels.frame + ")" : ""));

  last_status_time_ = Clock::now();
  // A thread that cannot be started (EAGAIN under a memory limit) ends the process here: unwinding
  // would destroy the joinable capture thread and the signal thread (std::terminate).
  run_or_exit_on_oom("starting the daemon's threads", [this] {
    capture_thread_ = std::thread([this] { run_or_exit_on_oom("the capture thread", [this] { capture_loop(); }); });
    tracking_thread_ = std::thread([this] { run_or_exit_on_oom("the tracking thread", [this] { tracking_loop(); }); });
  });
  return kExitOk;
}

bool Daemon::supervise() {
  // Status on every device change and every status period, until a stop request, the end of the
  // stream or a fatal error. True when a stop was asked for.
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.status_period_s));
  auto next_status = Clock::now() + period;
  for (;;) {
    std::vector<DeviceState> changes;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_until(lock, next_status,
                       [&] { return stop_requested_ || tracking_finished_ || fatal_ || !device_changes_.empty(); });
      // A stop request first: it also ends the tracking thread, and a supervisor woken only after
      // that must still report the stop (STOPPING=1, the short flush), not an end of stream.
      if (fatal_) return false;
      if (stop_requested_) return true;
      if (tracking_finished_) return false;
      changes.swap(device_changes_);
    }
    const auto now = Clock::now();
    for (const DeviceState state : changes) {
      StatusSnapshot s = snapshot(now, false);
      s.device = state;  // the state of this change, even if it has changed again since
      mark_stale(s, s.frames_tracked > 0);
      publisher_->enqueue_status(s);
      notifier_.status(status_text(s));
    }
    if (now >= next_status) {
      next_status += period;
      if (next_status <= now) next_status = now + period;
      const StatusSnapshot s = snapshot(now, true);
      publisher_->enqueue_status(s);
      notifier_.status(status_text(s));
    }
  }
}

void Daemon::stop_and_report(bool stop_asked) {
  if (stop_asked) {
    notifier_.stopping();
    log_info("stopping");
  }
  shutdown_threads();
  const StatusSnapshot final_status = snapshot(Clock::now(), true);
  publisher_->enqueue_status(final_status);
  publisher_->stop(stop_asked ? std::chrono::milliseconds(250) : std::chrono::milliseconds(5000));
  snapshot(Clock::now(), true);  // collects the last latencies
  // The publisher has handed over its last message: write what is queued, close the file.
  if (recorder_) recorder_->stop(stop_asked ? std::chrono::milliseconds(300) : std::chrono::milliseconds(5000));

  const DaemonStats s = stats();
  std::string summary = "stopped: " + std::to_string(s.frames_received) + " frames received, " +
                        std::to_string(s.frames_tracked) + " tracked, " + std::to_string(s.frames_dropped) +
                        " dropped by the capture queue, " + std::to_string(s.publish_queue_drops) +
                        " by the publish queue, " + std::to_string(s.publish_failures) + " publish failures, " +
                        std::to_string(s.device_losses) + " device losses";
  if (s.source_events > 0) summary += ", " + std::to_string(s.source_events) + " source events (skipped files, ...)";
  if (!s.latencies_ms.empty()) {
    summary += "; capture-to-publish latency median " + fixed(percentile(s.latencies_ms, 0.5), 2) + " ms, p99 " +
               fixed(percentile(s.latencies_ms, 0.99), 2) + " ms";
  }
  log_info(summary);
  if (recorder_) {
    const auto r = recorder_->counters();
    log_info("recording: " + std::to_string(r.events_written) + " events written (" + std::to_string(r.bytes_written) +
             " bytes) in " + std::to_string(r.files) + " files under " + options_.record_dir + ", " +
             std::to_string(r.events_dropped) + " dropped, " + std::to_string(r.write_errors) + " write errors" +
             (r.current_file.empty() ? std::string() : ", last file " + r.current_file));
  }
}

int Daemon::run() {
  if (const int started = start(); started != kExitOk) return started;
  started_ = true;
  const bool stop_asked = supervise();
  int exit_status = kExitOk;
  {
    std::lock_guard lock(mutex_);
    if (fatal_) exit_status = fatal_exit_;
  }
  stop_and_report(stop_asked);
  return exit_status;
}

}  // namespace ropetrack::service
