// `ropetrack view --source URI --log FILE --out DIR|FILE.mp4`: the colour image with the recovered
// cloud (observed cyan, recovered yellow), the rope nodes and the status, from an output log.
// `ropetrack view --live`: the same overlay of a running daemon's LCM messages, served as MJPEG
// over HTTP (default) or shown in a window (--window).
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/point_cloud_t.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/wire/lcm_log.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"
#include "command.hpp"
#include "ropetrack/config/daemon_options.hpp"
#include "ropetrack/offline/output_files.hpp"
#include "ropetrack/formats/input_file.hpp"
#include "ropetrack/offline/live_view.hpp"
#include "ropetrack/offline/mask_view.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/offline/mjpeg_server.hpp"
#include "ropetrack/offline/overlay.hpp"
#include "ropetrack/offline/playback.hpp"
#include "ropetrack/offline/progress_line.hpp"

namespace ropetrack::commands {
using ropetrack::config::channel_prefix_problem;
using ropetrack::config::load_config;
using ropetrack::driver::FrameSource;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceEvent;
using ropetrack::driver::SourceStatus;
using ropetrack::formats::input_file_problem;
using ropetrack::formats::read_track_file;
using ropetrack::offline::AtomicOutput;
using ropetrack::offline::check_outputs;
using ropetrack::offline::draw_overlay;
using ropetrack::offline::encode_jpeg;
using ropetrack::offline::errno_suffix;
using ropetrack::offline::format_progress;
using ropetrack::offline::InputPath;
using ropetrack::offline::is_loopback_host;
using ropetrack::offline::LiveSubscriber;
using ropetrack::offline::MaskView;
using ropetrack::offline::MjpegServer;
using ropetrack::offline::OverlayInput;
using ropetrack::offline::ProgressLine;
using ropetrack::offline::set_overlay_cloud;
using ropetrack::offline::set_overlay_state;
using ropetrack::offline::source_inputs;

namespace {

/// Why `path` is not an LCM log, for the message: a text track (play --out-track) or anything else.
std::string not_a_log(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::file_size(path, ec) == 0 && !ec) {
    return path +
           ": is empty (0 bytes: an LCM log of no event); `ropetrack play --out-log` leaves it so when no frame "
           "was tracked (play's status counts say why)";
  }
  try {
    const auto track = read_track_file(path);
    return path + ": is a text track (" + std::to_string(track.size()) +
           " states), not an LCM log; --log needs the --out-log of `ropetrack play` or the daemon's recording";
  } catch (const std::exception&) {
    return path + ": not an LCM log (no event header at byte 0)";
  }
}

/// `view`'s progress line over the frames of a source, as `play` has (progress_line.hpp).
class FrameProgress {
 public:
  FrameProgress(std::string uri, const FrameSource& source)
      : uri_(std::move(uri)), line_(true), total_(line_.on() ? source.length() : -1) {}
  void frame(int64_t done, const std::string& what) { line_.update(text(done, what)); }
  void done(int64_t done, const std::string& what) {
    if (done > 0) line_.update(text(done, what), true);
    line_.finish();
  }

 private:
  std::string text(int64_t done, const std::string& what) const {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    return format_progress(uri_, done, total_, elapsed, what);
  }
  std::string uri_;
  ProgressLine line_;
  int64_t total_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

/// A source that gave no frame, and what it said about it (an lcmlog: of states names its channels).
std::string no_frame_message(const std::string& uri, FrameSource& source) {
  std::string out = uri + ": the source gave no frame";
  for (const SourceEvent& e : source.take_events()) out += "; " + e.text();
  return out;
}

/// The frame rate of the frames' timestamps (µs): 1 / the median interval; 30 when unknown.
double rate_of(std::vector<int64_t> utimes, bool* known) {
  std::vector<double> dt;
  for (size_t i = 1; i < utimes.size(); ++i) {
    if (utimes[i] > utimes[i - 1]) dt.push_back(static_cast<double>(utimes[i] - utimes[i - 1]) * 1e-6);
  }
  *known = !dt.empty();
  if (dt.empty()) return 30.0;
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return std::clamp(1.0 / dt[dt.size() / 2], 0.1, 1000.0);
}

/// MP4 output: H.264 (avc1) where this OpenCV build writes it, else MPEG-4 Part 2 (mp4v), said in
/// one line. The first frames are buffered until the rate is known from their timestamps.
class VideoOut {
 public:
  explicit VideoOut(std::string path) : path_(std::move(path)) {}
  void add(const cv::Mat& img, int64_t utime) {
    if (!writer_.isOpened()) {
      pending_.push_back(img);
      utimes_.push_back(utime);
      if (pending_.size() >= kRateFrames) open();  // writes the buffered frames, this one with them
      return;
    }
    writer_.write(img);
  }
  /// Flushes what is buffered; returns what was written, e.g. "H.264, 29.97 fps from the frames' timestamps".
  std::string finish() {
    if (!writer_.isOpened() && !pending_.empty()) open();
    writer_.release();
    return description_;
  }

 private:
  static constexpr size_t kRateFrames = 16;
  void open() {
    bool known = false;
    const double fps = rate_of(utimes_, &known);
    const cv::Size size = pending_.front().size();
    std::string codec = "H.264";
    if (!writer_.open(path_, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, size)) {
      codec = "MPEG-4 Part 2";
      std::cerr << "ropetrack view: this OpenCV build cannot write H.264 (avc1); writing MPEG-4 Part 2 (mp4v) to "
                << path_ << " instead\n";
      if (!writer_.open(path_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, size)) {
        throw std::runtime_error(path_ +
                                 ": cannot open a video writer, neither H.264 nor mp4v (try a folder for PNG frames)");
      }
    }
    char text[96];
    std::snprintf(text, sizeof text, "%s, %.3g fps %s", codec.c_str(), fps,
                  known ? "from the frames' timestamps" : "(one frame: 30 fps assumed)");
    description_ = text;
    for (const cv::Mat& img : pending_) writer_.write(img);
    pending_.clear();
  }
  std::string path_;
  cv::VideoWriter writer_;
  std::vector<cv::Mat> pending_;
  std::vector<int64_t> utimes_;
  std::string description_;
};

// `--out`: FILE.mp4 gives a video writer; anything else is a folder for PNG frames (made here),
// and no writer.
std::unique_ptr<VideoOut> open_output(const std::string& out) {
  if (out.size() > 4 && out.substr(out.size() - 4) == ".mp4") return std::make_unique<VideoOut>(out);
  std::filesystem::create_directories(out);
  return nullptr;
}

// One drawn frame: to the video, or as DIR/NNNNNN.png (the frame's sequence number).
void write_image(VideoOut* writer, const std::string& out, const RgbdFrame& frame, const cv::Mat& img) {
  if (writer) {
    writer->add(img, frame.utime);
    return;
  }
  const std::string path = out + "/" + std::to_string(1000000 + frame.sequence).substr(1) + ".png";
  errno = 0;
  if (!cv::imwrite(path, img))
    throw std::runtime_error("cannot write to " + path + errno_suffix("OpenCV could not write the PNG"));
}

int run_view(const std::string& uri, const std::string& log_path, const std::string& out, const std::string& prefix) {
  std::vector<InputPath> inputs = source_inputs(uri);
  inputs.push_back({log_path, false, "--log"});
  check_outputs(inputs, {{out, "--out"}});
  if (const std::string problem = input_file_problem(log_path); !problem.empty())
    throw std::runtime_error(log_path + ": " + problem);
  std::ifstream file(log_path, std::ios::binary);
  if (!file) throw std::runtime_error(log_path + ": cannot open as an LCM log");
  // The bounded reader and decoder: a log is outside input (ropetrack/wire/codec.hpp says why).
  wire::LcmLogReader log(file, log_path);
  if (!log.starts_with_event()) throw std::runtime_error(not_a_log(log_path));
  std::map<int64_t, OverlayInput> by_utime;
  wire::LcmLogEvent event;
  const wire::LcmLogEvent* e = &event;
  while (log.next(event)) {
    if (e->channel == prefix + "_ROPE_STATE") {
      ropetrack::rope_state_t msg;
      wire::RopeStateValues s;
      if (!wire::safe_decode(e->data.data(), e->data.size(), msg, nullptr) || !wire::from_lcm(msg, s, nullptr))
        continue;
      set_overlay_state(s, by_utime[s.utime]);
    } else if (e->channel == prefix + "_CLOUD") {
      ropetrack::point_cloud_t c;
      if (!wire::safe_decode(e->data.data(), e->data.size(), c, nullptr)) continue;
      set_overlay_cloud(c, by_utime[c.utime]);
    }
  }
  if (by_utime.empty()) {
    throw std::runtime_error(log_path + ": no " + prefix + "_ROPE_STATE or " + prefix +
                             "_CLOUD message (another --channel-prefix?)");
  }
  auto source = open_source(uri);
  const std::unique_ptr<VideoOut> writer = open_output(out);
  RgbdFrame frame;
  int written = 0, matched = 0;
  std::optional<int64_t> first_utime;
  FrameProgress progress(uri, *source);
  while (true) {
    const auto s = source->read(frame);
    if (s == SourceStatus::kEndOfStream) break;
    if (s != SourceStatus::kFrame) continue;
    progress.frame(written + 1, std::to_string(matched) + " with a state");
    OverlayInput in;
    if (auto it = by_utime.find(frame.utime); it != by_utime.end()) {
      in = it->second;
      ++matched;
    }
    if (in.status.empty()) in.status = "no state";
    if (!first_utime) first_utime = frame.utime;
    in.frame = frame.sequence;
    in.time = static_cast<double>(frame.utime - *first_utime) * 1e-6;
    const cv::Mat img = draw_overlay(frame, in);
    write_image(writer.get(), out, frame, img);
    ++written;
  }
  progress.done(written, std::to_string(matched) + " with a state");
  const std::string codec = writer ? writer->finish() : std::string();
  if (written == 0) throw std::runtime_error(no_frame_message(uri, *source));
  if (matched == 0) {
    if (writer) std::filesystem::remove(out);  // a video of nothing but "no state" frames
    throw std::runtime_error("no frame of " + uri + " has a state in " + log_path + " (" + std::to_string(written) +
                             " frames, " + std::to_string(by_utime.size()) +
                             " logged times): the log was made from another source");
  }
  std::cerr << "wrote " << written << " frames to " << out << (codec.empty() ? "" : " (" + codec + ")") << ", "
            << matched << " with a logged state (" << by_utime.size() << " logged times)\n";
  return 0;
}

// `view --mask`: the image, the HSV mask and the foreground mask of every frame of `uri`, side by
// side (no log needed: the front end runs here).
int run_mask_view(const std::string& uri, const std::string& out, const perception::PerceptionOptions& perception) {
  check_outputs(source_inputs(uri), {{out, "--out"}});
  auto source = open_source(uri);
  const std::unique_ptr<VideoOut> writer = open_output(out);
  MaskView view(perception);
  RgbdFrame frame;
  int written = 0;
  FrameProgress progress(uri, *source);
  while (true) {
    const auto s = source->read(frame);
    if (s == SourceStatus::kEndOfStream) break;
    if (s != SourceStatus::kFrame) continue;
    progress.frame(written + 1, "masks");
    const cv::Mat img = view.draw(frame);
    write_image(writer.get(), out, frame, img);
    ++written;
  }
  progress.done(written, "masks");
  const std::string codec = writer ? writer->finish() : std::string();
  if (written == 0) throw std::runtime_error(no_frame_message(uri, *source));
  std::cerr << "wrote " << written << " frames (image, HSV mask, foreground mask) to " << out
            << (codec.empty() ? "" : " (" + codec + ")") << "\n";
  return 0;
}

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop = true; }

// A file:// LCM URL is replayed by the project's bounded log reader into a memq:// bus instead of
// liblcm's file provider, which takes a length field as it is: one corrupt event claiming 2 GB
// crashed the viewer (issue 23). The reader skips corrupt regions and counts them. The URL's
// `speed` (LCM's default 1: as recorded; 0: as fast as drawn) paces the replay.
class LogReplay {
 public:
  explicit LogReplay(const std::string& url) {
    std::string rest = url.substr(std::strlen("file://"));
    const size_t query = rest.find('?');
    std::string options = query == std::string::npos ? std::string() : rest.substr(query + 1);
    path_ = rest.substr(0, query);
    for (std::string option; !options.empty();) {
      const size_t amp = options.find('&');
      option = options.substr(0, amp);
      options = amp == std::string::npos ? std::string() : options.substr(amp + 1);
      if (option.rfind("speed=", 0) == 0) speed_ = std::atof(option.c_str() + 6);
      if (option.rfind("mode=", 0) == 0 && option != "mode=r")
        throw std::runtime_error("--lcm-url " + url + ": the live view reads a log (mode=r), not " + option);
    }
    if (!(speed_ >= 0)) throw std::runtime_error("--lcm-url " + url + ": speed must be 0 or more");
    if (const std::string problem = input_file_problem(path_); !problem.empty())
      throw std::runtime_error("--lcm-url " + url + ": " + path_ + ": " + problem);
    in_.open(path_, std::ios::binary);
    if (!in_) throw std::runtime_error("--lcm-url " + url + ": cannot open " + path_);
    reader_ = std::make_unique<wire::LcmLogReader>(in_, path_);
  }
  /// Publishes the next event on `lcm` once its time has come; false at the end of the log or on
  /// a stop request.
  bool feed(lcm::LCM& lcm, const std::atomic<bool>& stop) {
    if (!reader_->next(event_)) return false;
    if (speed_ > 0) {
      const auto now = std::chrono::steady_clock::now();
      if (!started_) {
        started_ = true;
        first_event_us_ = event_.timestamp;
        first_wall_ = now;
      }
      const auto due = first_wall_ + std::chrono::microseconds(static_cast<int64_t>(
                                         static_cast<double>(event_.timestamp - first_event_us_) / speed_));
      while (!stop && std::chrono::steady_clock::now() < due)
        std::this_thread::sleep_until(std::min(due, std::chrono::steady_clock::now() + std::chrono::milliseconds(100)));
    }
    lcm.publish(event_.channel, event_.data.data(), static_cast<unsigned>(event_.data.size()));
    return !stop;
  }
  int64_t corrupt_regions() const { return reader_->corrupt_regions(); }
  const std::string& path() const { return path_; }
  const std::string& last_error() const { return reader_->last_error(); }

 private:
  std::string path_;
  double speed_ = 1.0;
  std::ifstream in_;
  std::unique_ptr<wire::LcmLogReader> reader_;
  wire::LcmLogEvent event_;
  bool started_ = false;
  int64_t first_event_us_ = 0;
  std::chrono::steady_clock::time_point first_wall_;
};

struct LiveOptions {
  std::string lcm_url, prefix, http = "127.0.0.1:8090", port_file;
  bool window = false;
  int64_t max_frames = 0;
  std::optional<perception::PerceptionOptions> masks;  // --mask: the mask panels beside the overlay
};

int run_live(const LiveOptions& o) {
  if (const std::string problem = channel_prefix_problem(o.prefix); !problem.empty())
    throw std::runtime_error("--channel-prefix" + problem);
  if (o.max_frames < 0)
    throw std::runtime_error("--max-frames: must be 0 or more, got " + std::to_string(o.max_frames));
  const char* display = std::getenv("DISPLAY");
  if (o.window && (display == nullptr || *display == '\0')) {
    throw std::runtime_error(
        "--window needs a display, and DISPLAY is not set; without --window the view is served "
        "as MJPEG over HTTP (--http, default 127.0.0.1:8090)");
  }
  std::unique_ptr<LogReplay> replay;
  if (o.lcm_url.rfind("file://", 0) == 0) replay = std::make_unique<LogReplay>(o.lcm_url);
  lcm::LCM lcm(replay ? std::string("memq://") : o.lcm_url);
  if (!lcm.good())
    throw std::runtime_error("--lcm-url " + (o.lcm_url.empty() ? std::string("(LCM's default)") : o.lcm_url) +
                             ": LCM cannot open it");
  LiveSubscriber live(lcm, o.prefix, o.masks ? &*o.masks : nullptr);
  std::unique_ptr<MjpegServer> server;
  const std::string window = "ropetrack " + o.prefix;
  auto show = [&](const cv::Mat& img) {
    if (server)
      server->publish(encode_jpeg(img));
    else {
      cv::imshow(window, img);
      cv::waitKey(1);
    }
  };
  if (!o.window) {
    // The port file is an output like any other: not a FIFO or device, written to a temporary
    // beside it and renamed into place (so /proc/sys or a read-only folder fails, naming it).
    if (!o.port_file.empty())
      check_outputs(replay ? source_inputs("lcmlog:" + replay->path()) : std::vector<InputPath>{},
                    {{o.port_file, "--port-file"}});
    server = std::make_unique<MjpegServer>(o.http);
    if (!o.port_file.empty()) {
      AtomicOutput port_file(o.port_file);
      port_file.open_text() << server->port() << "\n";
      port_file.commit();
    }
    std::cerr << "ropetrack view: serving http://" << server->host() << ":" << server->port()
              << "/ (MJPEG; /frame.jpg for one image), channels " << o.prefix << "_*\n";
    if (!is_loopback_host(server->host())) {
      std::cerr << "ropetrack view: warning: --http " << server->host()
                << " serves the live view, without a password, to every computer that can reach this one; "
                   "--http 127.0.0.1:PORT keeps it to this computer\n";
    }
  }
  show(live.renderer().render());  // "waiting for a rope state" until the first one
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  int64_t drawn = 0;
  std::string lcm_error;
  bool log_ended = false;
  while (!g_stop && (o.max_frames == 0 || drawn < o.max_frames)) {
    if (replay && !log_ended) log_ended = !replay->feed(lcm, g_stop);
    std::optional<cv::Mat> img;
    try {
      img = live.poll(replay ? 0 : 100);
    } catch (const std::exception& e) {
      lcm_error = e.what();
      break;
    }
    if (img) {
      show(*img);
      ++drawn;
    } else if (log_ended) {
      break;  // the log is over and everything it held is drawn
    } else if (o.window) {
      cv::waitKey(1);
    }
  }
  if (replay && replay->corrupt_regions() > 0) {
    std::cerr << "ropetrack view: warning: " << replay->corrupt_regions()
              << " corrupt regions of the log skipped; last: " << replay->last_error() << "\n";
  }
  if (server) server->stop();
  const auto& c = live.renderer().counters();
  std::cerr << "ropetrack view: drew " << drawn << " frames (" << c.states << " states, " << c.clouds << " clouds, "
            << c.frames << " camera frames, " << c.statuses << " statuses, " << c.malformed
            << " malformed messages skipped" << (c.malformed ? ": last " + live.renderer().last_error() : std::string())
            << ")\n";
  // A signal during LCM's wait shows as a failed handle(): a stop, not a failure.
  if (!lcm_error.empty() && !g_stop) throw std::runtime_error(lcm_error);
  return 0;
}

const CommandRegistration registration{
    "view", "draw the rope and the recovered cloud over the colour images (PNG frames or MP4), or live",
    [](CLI::App& sub) {
      auto uri = std::make_shared<std::string>();
      auto log = std::make_shared<std::string>();
      auto out = std::make_shared<std::string>();
      auto live = std::make_shared<bool>(false);
      auto mask = std::make_shared<bool>(false);
      auto config = std::make_shared<std::string>();
      auto sets = std::make_shared<std::vector<std::string>>();
      auto lo = std::make_shared<LiveOptions>();
      lo->prefix = "ROPETRACK";
      CLI::App* app = &sub;
      sub.add_option("--source", *uri, "the source the log was made from (not with --live)");
      sub.add_option("--log", *log, "LCM log from `ropetrack play --out-log` or the daemon (not with --live)");
      sub.add_option("--out", *out, "output folder (PNG frames) or FILE.mp4 (not with --live)");
      sub.add_option("--channel-prefix", lo->prefix, "channel prefix of the log or of the daemon (default ROPETRACK)");
      sub.add_flag("--live", *live, "subscribe to a running daemon's channels and show the overlay as it comes");
      sub.add_flag("--mask", *mask,
                   "with --source and --out, no --log: the image, the HSV mask of perception.segmentation and the "
                   "foreground mask side by side, to tune the rope's colour (see also `ropetrack tune-colour`); with "
                   "--live, the two masks beside the overlay, from the daemon's PREFIX_FRAME (daemon.publish_frames) "
                   "and a background the viewer captures from the first frames it receives");
      sub.add_option("--config", *config, "with --mask: YAML config file (its perception section)");
      sub.add_option("--set", *sets,
                     "with --mask: key=value config overrides (e.g. perception.segmentation.hue_min=100)");
      sub.add_option("--lcm-url", lo->lcm_url, "with --live: the LCM URL (default: LCM's default, $LCM_DEFAULT_URL)");
      sub.add_flag("--window", lo->window, "with --live: show it in a window (needs DISPLAY) instead of serving HTTP");
      sub.add_option("--http", lo->http,
                     "with --live: serve MJPEG at http://HOST:PORT/ (and /frame.jpg); default 127.0.0.1:8090, this "
                     "computer only; 0.0.0.0 exposes it to every network the computer is on");
      sub.add_option("--max-frames", lo->max_frames,
                     "with --live: stop after N drawn frames (0: until SIGINT/SIGTERM)");
      sub.add_option("--port-file", lo->port_file,
                     "with --live: write the bound HTTP port to this file (for --http HOST:0)");
      return [=]() {
        if (*live) {
          for (const auto& [value, name] : {std::pair{*uri, "--source"}, {*log, "--log"}, {*out, "--out"}}) {
            if (!value.empty()) throw std::runtime_error(std::string(name) + " is for a recorded log, not with --live");
          }
          if (*mask)
            lo->masks = load_config(*config, *sets).tracker.perception;
          else if (!config->empty() || !sets->empty())
            throw std::runtime_error("--config and --set go with --mask");
          return run_live(*lo);
        }
        if (*mask) {
          if (!log->empty()) throw std::runtime_error("--mask draws the masks of --source itself: no --log");
          for (const auto& [name, given] : {std::pair{"--source", !uri->empty()}, {"--out", !out->empty()}}) {
            if (!given) throw std::runtime_error(std::string(name) + " is required with --mask");
          }
          return run_mask_view(*uri, *out, load_config(*config, *sets).tracker.perception);
        }
        if (!config->empty() || !sets->empty()) throw std::runtime_error("--config and --set go with --mask");
        for (const auto& [name, given] :
             {std::pair{"--source", !uri->empty()}, {"--log", !log->empty()}, {"--out", !out->empty()}}) {
          if (!given) throw std::runtime_error(std::string(name) + " is required (or --live for a running daemon)");
        }
        for (const char* name : {"--lcm-url", "--http", "--max-frames", "--port-file", "--window"}) {
          if (app->count(name) > 0) throw std::runtime_error(std::string(name) + " goes with --live only");
        }
        return run_view(*uri, *log, *out, lo->prefix);
      };
    }};

}  // namespace
}  // namespace ropetrack::commands
