#include "ropetrack/driver/openni_source.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "openni_device.hpp"
#include "ropetrack/driver/camera_info.hpp"
#include "ropetrack/formats/input_file.hpp"
#include "ropetrack/driver/reconnector.hpp"
#include "ropetrack/driver/usb_watcher.hpp"

namespace ropetrack::driver {
using ropetrack::formats::input_file_problem;

using openni_detail::detail;
using openni_detail::extended_error;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kWaitSliceMs = 20;  // how often a blocked read looks at the lost/interrupt flags

}  // namespace

struct OpenNiSource::Impl : public openni::OpenNI::DeviceConnectedListener,
                            public openni::OpenNI::DeviceDisconnectedListener {
  // Configuration
  std::string source_uri;  // as given: "openni:..." or "oni:..."
  std::string spec;  // device spec (live) or path (file)
  bool file = false;
  SourceOptions options;

  openni_detail::Runtime runtime;  // first member with OpenNI state: initialised before, shut down after
  openni::Device device;
  openni::VideoStream depth;
  openni::VideoStream color;
  openni::PlaybackControl* playback = nullptr;
  std::string device_uri;
  bool streaming = false;
  bool software_registration = false;
  openni::PixelFormat depth_format = openni::PIXEL_FORMAT_DEPTH_1_MM;
  CameraIntrinsics intrinsics;
  std::optional<CameraIntrinsics> calibration;  // SourceOptions::camera_info_path, read once
  int64_t period_us = 33333;

  // Pairing depth and colour
  openni::VideoFrameRef pending_depth;
  openni::VideoFrameRef pending_color;
  int last_depth_index = -1;
  int64_t depth_read = 0;
  int64_t color_read = 0;
  int64_t depth_total = 0;
  int64_t color_total = 0;
  std::optional<uint64_t> first_file_ts;
  DeviceClockMapper clock;

  // Loss and reconnection; `mutex` also guards `stats` (read by stats() from other threads).
  std::mutex mutex;
  std::condition_variable wake;
  std::atomic<bool> lost{false};  // OpenNI's disconnect event, or a failed wait or read
  OpenNiStats stats;
  Reconnector reconnect{mutex, wake, [this](std::string* why) { return reopen(why); }};

  Impl(std::string uri, std::string spec_or_path, bool is_file, const SourceOptions& opts)
      : source_uri(std::move(uri)), spec(std::move(spec_or_path)), file(is_file), options(opts) {}

  ~Impl() override {
    if (!file) {
      openni::OpenNI::removeDeviceConnectedListener(this);
      openni::OpenNI::removeDeviceDisconnectedListener(this);
    }
    reconnect.stop_watching();
    close_device();
  }

  // OpenNI calls these from its driver's thread.
  void onDeviceDisconnected(const openni::DeviceInfo* info) override {
    if (info == nullptr || device_uri != info->getUri()) return;
    lost = true;
    notify();
  }
  void onDeviceConnected(const openni::DeviceInfo* info) override {
    if (info == nullptr) return;
    if (spec.empty() || spec == info->getUri() || device_uri == info->getUri()) reconnect.came_back();
  }
  void notify() {
    std::lock_guard<std::mutex> lock(mutex);
    wake.notify_all();
  }

  void close_device() {
    pending_depth.release();
    pending_color.release();
    if (playback != nullptr) quiesce_player();
    if (depth.isValid()) {
      depth.stop();
      depth.destroy();
    }
    if (color.isValid()) {
      color.stop();
      color.destroy();
    }
    if (device.isValid()) {
      device.setDepthColorSyncEnabled(false);
      device.close();
    }
    playback = nullptr;
    streaming = false;
  }

  /// OpenNI2's file device walks its stream list on its own thread without a lock while a stream
  /// is being destroyed. Before destroying the streams, take the player out of manual stepping,
  /// stop the streams, wake it if it waits for a trigger, and let it reach its idle loop.
  void quiesce_player() {
    playback->setSpeed(0.0f);
    if (depth.isValid()) depth.stop();
    if (color.isValid()) color.stop();
    openni::VideoStream* streams[2] = {&depth, &color};
    int index = -1;
    openni::OpenNI::waitForAnyStream(streams, 2, &index, 0);  // pokes the player's manual trigger
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  void open_live() {
    openni_detail::open_device(device, spec, source_uri);
    device_uri = device.getDeviceInfo().getUri();
    configure();
  }

  void open_file() {
    if (const std::string problem = input_file_problem(spec); !problem.empty())
      throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': '" + spec + "': " + problem);
    {
      // OpenNI's file device would accept a zero-length or foreign file only to fail later; check
      // the "NI10" magic of an ONI recording first for a clear message.
      std::ifstream in(spec, std::ios::binary);
      char magic[4] = {0, 0, 0, 0};
      in.read(magic, 4);
      if (!in || std::memcmp(magic, "NI10", 4) != 0)
        throw SourceError(SourceError::Kind::kFatal,
                          "source '" + source_uri + "': '" + spec + "' is not an OpenNI recording (.oni)");
    }
    if (device.open(spec.c_str()) != openni::STATUS_OK)
      throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': cannot open '" + spec +
                                                       "' as an OpenNI recording (truncated or damaged?)" +
                                                       detail(extended_error()));
    device_uri = spec;
    playback = device.getPlaybackControl();
    if (playback == nullptr)
      throw SourceError(SourceError::Kind::kFatal,
                        "source '" + source_uri + "': '" + spec + "' has no playback control");
    // Manual stepping (speed -1) never drops a frame; 1.0 replays at the recorded rate.
    playback->setSpeed(options.realtime ? 1.0f : -1.0f);
    playback->setRepeatEnabled(false);
    configure();
    depth_total = playback->getNumberOfFrames(depth);
    color_total = playback->getNumberOfFrames(color);
    if (depth_total <= 0 || color_total <= 0)
      throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': '" + spec +
                                                       "' holds no depth and colour frames (truncated recording?)");
  }

  void configure() {
    if (file) {
      // A recording plays what it holds: take its own modes.
      if (depth.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK)
        throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': '" + spec + "' has no depth stream");
      if (color.create(device, openni::SENSOR_COLOR) != openni::STATUS_OK)
        throw SourceError(SourceError::Kind::kFatal,
                          "source '" + source_uri + "': '" + spec + "' has no colour stream");
    } else {
      openni_detail::create_stream(device, depth, openni::SENSOR_DEPTH, options.width, options.height, options.fps,
                                   source_uri);
      openni_detail::create_stream(device, color, openni::SENSOR_COLOR, options.width, options.height, options.fps,
                                   source_uri);
      openni_detail::mirroring_off(depth);
      openni_detail::mirroring_off(color);
      const bool hardware = openni_detail::try_hardware_registration(device);
      software_registration = !hardware;
      std::lock_guard<std::mutex> lock(mutex);
      stats.hardware_registration = hardware;
    }
    const openni::VideoMode depth_mode = depth.getVideoMode();
    const openni::VideoMode color_mode = color.getVideoMode();
    depth_format = depth_mode.getPixelFormat();
    if (depth_format != openni::PIXEL_FORMAT_DEPTH_1_MM && depth_format != openni::PIXEL_FORMAT_DEPTH_100_UM)
      throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': depth is not in mm or 100 um units");
    if (color_mode.getPixelFormat() != openni::PIXEL_FORMAT_RGB888)
      throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': colour is not RGB888");
    if (depth_mode.getResolutionX() != color_mode.getResolutionX() ||
        depth_mode.getResolutionY() != color_mode.getResolutionY())
      throw SourceError(SourceError::Kind::kFatal,
                        "source '" + source_uri + "': depth " + std::to_string(depth_mode.getResolutionX()) + "x" +
                            std::to_string(depth_mode.getResolutionY()) + " and colour " +
                            std::to_string(color_mode.getResolutionX()) + "x" +
                            std::to_string(color_mode.getResolutionY()) + " differ; one pixel grid is needed");
    period_us = 1000000 / std::max(1, depth_mode.getFps());

    // Intrinsics of the colour grid (depth is registered to it) from the field of view.
    intrinsics.width = color_mode.getResolutionX();
    intrinsics.height = color_mode.getResolutionY();
    const double hfov = color.getHorizontalFieldOfView();
    const double vfov = color.getVerticalFieldOfView();
    if (!(hfov > 0.1 && hfov < 3.0 && vfov > 0.1 && vfov < 3.0))
      throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': the device reports no field of view");
    intrinsics.fx = intrinsics.width / (2.0 * std::tan(hfov / 2.0));
    intrinsics.fy = intrinsics.height / (2.0 * std::tan(vfov / 2.0));
    intrinsics.cx = (intrinsics.width - 1) / 2.0;
    intrinsics.cy = (intrinsics.height - 1) / 2.0;
    intrinsics.distortion = {0, 0, 0, 0, 0};
    // A calibration file replaces the nominal model; it must be of this stream's size (read once,
    // checked at every open: a reconnect may come back in another mode).
    if (!options.camera_info_path.empty()) {
      const std::string grid = "the colour stream of " + source_uri;
      if (!calibration) calibration = load_camera_info(options.camera_info_path);
      check_camera_info_size(*calibration, options.camera_info_path, intrinsics.width, intrinsics.height, grid);
      intrinsics = *calibration;
    }

    if (depth.start() != openni::STATUS_OK || color.start() != openni::STATUS_OK)
      throw SourceError(SourceError::Kind::kRecoverable,
                        "source '" + source_uri + "': cannot start the streams: " + extended_error());
    // OpenNI groups only started streams into a sync set.
    const bool sync = !file && device.setDepthColorSyncEnabled(true) == openni::STATUS_OK;
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.frame_sync = sync;
    }
    streaming = true;
    last_depth_index = -1;
    clock.reset();
  }

  bool reopen(std::string* why) {
    close_device();
    try {
      open_live();
      return true;
    } catch (const SourceError& e) {
      *why = e.what();
      close_device();
      return false;
    }
  }

  /// Pixel-by-pixel depth-to-colour registration with the driver's own conversion (its calibration),
  /// keeping the nearest depth where several land on one colour pixel.
  cv::Mat register_in_software(const cv::Mat& depth_mm) {
    cv::Mat out(depth_mm.size(), CV_16UC1, cv::Scalar(0));
    for (int y = 0; y < depth_mm.rows; ++y) {
      const uint16_t* row = depth_mm.ptr<uint16_t>(y);
      for (int x = 0; x < depth_mm.cols; ++x) {
        const uint16_t z = row[x];
        if (z == 0) continue;
        int u = 0, v = 0;
        if (openni::CoordinateConverter::convertDepthToColor(depth, color, x, y, z, &u, &v) != openni::STATUS_OK) {
          software_registration = false;  // the driver cannot convert: its grids are taken as one
          return depth_mm;
        }
        if (u < 0 || v < 0 || u >= out.cols || v >= out.rows) continue;
        uint16_t& cell = out.at<uint16_t>(v, u);
        if (cell == 0 || z < cell) cell = z;
      }
    }
    return out;
  }

  void build(RgbdFrame& frame) {
    const int w = pending_depth.getWidth(), h = pending_depth.getHeight();
    cv::Mat depth_view(h, w, CV_16UC1, const_cast<void*>(pending_depth.getData()),
                       static_cast<size_t>(pending_depth.getStrideInBytes()));
    cv::Mat depth_mm = depth_view.clone();
    if (depth_format == openni::PIXEL_FORMAT_DEPTH_100_UM) depth_mm.convertTo(depth_mm, CV_16UC1, 0.1);
    if (software_registration) depth_mm = register_in_software(depth_mm);
    cv::Mat rgb_view(pending_color.getHeight(), pending_color.getWidth(), CV_8UC3,
                     const_cast<void*>(pending_color.getData()), static_cast<size_t>(pending_color.getStrideInBytes()));
    cv::cvtColor(rgb_view, frame.bgr, cv::COLOR_RGB2BGR);
    frame.depth_mm = depth_mm;
    frame.intrinsics = intrinsics;
    frame.sequence = pending_depth.getFrameIndex();
    const uint64_t ts = pending_depth.getTimestamp();
    if (file) {
      if (!first_file_ts) first_file_ts = ts;
      frame.utime = static_cast<int64_t>(ts - *first_file_ts);
    } else {
      frame.utime = clock.map(ts, host_clock_us());
    }
    const int index = pending_depth.getFrameIndex();
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!file && last_depth_index >= 0 && index > last_depth_index + 1) stats.dropped += index - last_depth_index - 1;
      ++stats.frames;
    }
    last_depth_index = index;
    pending_depth.release();
    pending_color.release();
  }

  bool matched() const {
    if (!pending_depth.isValid() || !pending_color.isValid()) return false;
    const int64_t dt =
        static_cast<int64_t>(pending_depth.getTimestamp()) - static_cast<int64_t>(pending_color.getTimestamp());
    return std::llabs(dt) <= period_us / 2;
  }

  bool file_done() const { return depth_read >= depth_total && color_read >= color_total; }

  SourceStatus read_streaming(RgbdFrame& frame, Clock::time_point deadline) {
    openni::VideoStream* streams[2] = {&depth, &color};
    while (true) {
      if (reconnect.take_interrupt()) return SourceStatus::kTimeout;
      if (!file && lost) return on_lost();
      if (file && file_done()) return SourceStatus::kEndOfStream;
      int index = -1;
      const openni::Status status = openni::OpenNI::waitForAnyStream(streams, 2, &index, kWaitSliceMs);
      if (status == openni::STATUS_TIME_OUT) {
        if (Clock::now() >= deadline) return file ? SourceStatus::kEndOfStream : SourceStatus::kTimeout;
        continue;
      }
      if (status != openni::STATUS_OK || index < 0) {
        if (file) return SourceStatus::kEndOfStream;
        lost = true;
        continue;
      }
      openni::VideoFrameRef incoming;
      if (streams[index]->readFrame(&incoming) != openni::STATUS_OK) {
        if (file) return SourceStatus::kEndOfStream;
        lost = true;
        continue;
      }
      openni::VideoFrameRef& slot = index == 0 ? pending_depth : pending_color;
      if (index == 0)
        ++depth_read;
      else
        ++color_read;
      if (slot.isValid()) {  // an unmatched frame replaced by a newer one
        std::lock_guard<std::mutex> lock(mutex);
        ++stats.dropped;
      }
      slot = incoming;
      if (matched()) {
        build(frame);
        return SourceStatus::kFrame;
      }
      // A file stream that ended leaves its partner's frames unmatched: nothing more will come.
      if (file && file_done()) return SourceStatus::kEndOfStream;
    }
  }

  SourceStatus on_lost() {
    close_device();
    lost = false;
    reconnect.lost();
    return SourceStatus::kDeviceLost;
  }

  SourceStatus read_reconnecting(RgbdFrame& frame, Clock::time_point deadline) {
    if (reconnect.wait_and_reopen(deadline) != Reconnector::Outcome::kReopened) return SourceStatus::kReconnecting;
    return read_streaming(frame, std::max(deadline, Clock::now() + std::chrono::milliseconds(options.read_timeout_ms)));
  }
};

OpenNiSource::OpenNiSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OpenNiSource::~OpenNiSource() = default;

std::unique_ptr<OpenNiSource> OpenNiSource::open_live(const std::string& device, const SourceOptions& options) {
  auto impl = std::make_unique<Impl>(device.empty() ? "openni" : "openni:" + device, device, false, options);
  // Listen before opening, so a loss during configuration is not missed.
  openni::OpenNI::addDeviceConnectedListener(impl.get());
  openni::OpenNI::addDeviceDisconnectedListener(impl.get());
  impl->open_live();
  // USB hot-plug (where libusb has it) wakes a reconnect early; without USB access here the
  // backoff poll and OpenNI's own connect event do the work.
  impl->reconnect.watch_usb([](const UsbCamera&) { return true; });
  return std::unique_ptr<OpenNiSource>(new OpenNiSource(std::move(impl)));
}

std::unique_ptr<OpenNiSource> OpenNiSource::open_file(const std::string& path, const SourceOptions& options) {
  auto impl = std::make_unique<Impl>("oni:" + path, path, true, options);
  impl->open_file();
  return std::unique_ptr<OpenNiSource>(new OpenNiSource(std::move(impl)));
}

SourceStatus OpenNiSource::read(RgbdFrame& frame) {
  Impl& s = *impl_;
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::max(1, s.options.read_timeout_ms));
  if (s.file) {
    // Manual playback produces frames on demand; a stall means the file ended (or is damaged).
    return s.read_streaming(frame, s.options.realtime ? deadline : Clock::now() + std::chrono::milliseconds(1000));
  }
  if (s.streaming) return s.read_streaming(frame, deadline);
  return s.read_reconnecting(frame, deadline);
}

bool OpenNiSource::is_live() const { return !impl_->file; }
int64_t OpenNiSource::length() const { return impl_->file ? std::min(impl_->depth_total, impl_->color_total) : -1; }
std::string OpenNiSource::uri() const { return impl_->source_uri; }
void OpenNiSource::interrupt() { impl_->reconnect.interrupt(); }
OpenNiStats OpenNiSource::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->reconnect.counted(impl_->stats);
}
std::string OpenNiSource::device_uri() const { return impl_->device_uri; }

std::string openni2_library_dir() {
  Dl_info info{};
  // oniInitialize: a C function of libOpenNI2 itself (openni::OpenNI's methods are inline, in this
  // binary). The folder made canonical (/lib -> /usr/lib on a merged-/usr system), not the file.
  if (dladdr(reinterpret_cast<void*>(&oniInitialize), &info) != 0 && info.dli_fname != nullptr) {
    const std::filesystem::path dir = std::filesystem::path(info.dli_fname).parent_path();
    std::error_code ec;
    const auto canonical = std::filesystem::canonical(dir, ec);
    return (ec ? dir : canonical).string();
  }
  return "/usr/lib/x86_64-linux-gnu";  // Debian's
}

std::vector<OpenNiDeviceInfo> list_openni_devices() {
  openni_detail::Runtime runtime;
  openni::Array<openni::DeviceInfo> infos;
  openni::OpenNI::enumerateDevices(&infos);
  std::vector<OpenNiDeviceInfo> out;
  for (int i = 0; i < infos.getSize(); ++i)
    out.push_back({infos[i].getUri(), infos[i].getVendor(), infos[i].getName(), infos[i].getUsbVendorId(),
                   infos[i].getUsbProductId()});
  return out;
}

}  // namespace ropetrack::driver
