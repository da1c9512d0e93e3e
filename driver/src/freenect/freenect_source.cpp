#include "ropetrack/driver/freenect_source.hpp"

#include <dlfcn.h>
#include <pthread.h>
#include <signal.h>
#include <sys/time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include <libfreenect.h>
#include <libusb.h>
#include <libfreenect_registration.h>
#include <opencv2/imgproc.hpp>

#include "ropetrack/driver/fakenect_dump.hpp"
#include "ropetrack/driver/kinect_depth_model.hpp"
#include "ropetrack/driver/device_clock.hpp"
#include "ropetrack/driver/camera_info.hpp"  // load_camera_info: the camera_info reader
#include "ropetrack/driver/reconnector.hpp"
#include "ropetrack/driver/usb_watcher.hpp"

namespace ropetrack::driver {
namespace {

using Clock = std::chrono::steady_clock;
constexpr size_t kPixels = static_cast<size_t>(kinect::kWidth) * kinect::kHeight;
constexpr double kFps = 30.0;
constexpr double kNominalPeriodTicks = static_cast<double>(kKinectTicksPerSecond) / kFps;
constexpr size_t kPeriodWindow = 31;  // depth timestamp steps kept for the period estimate

// The parts of libfreenect's API that fakenect does not have. Resolved at run time, so that a
// binary linked against libfreenect still loads with fakenect's libfreenect.so.0.5 in its place.
struct OptionalApi {
  freenect_registration (*copy_registration)(freenect_device*) = nullptr;
  int (*destroy_registration)(freenect_registration*) = nullptr;
  int (*list_attributes)(freenect_context*, freenect_device_attributes**) = nullptr;
  void (*free_attributes)(freenect_device_attributes*) = nullptr;

  static const OptionalApi& get() {
    static const OptionalApi api = [] {
      OptionalApi a;
      a.copy_registration =
          reinterpret_cast<decltype(a.copy_registration)>(dlsym(RTLD_DEFAULT, "freenect_copy_registration"));
      a.destroy_registration =
          reinterpret_cast<decltype(a.destroy_registration)>(dlsym(RTLD_DEFAULT, "freenect_destroy_registration"));
      a.list_attributes =
          reinterpret_cast<decltype(a.list_attributes)>(dlsym(RTLD_DEFAULT, "freenect_list_device_attributes"));
      a.free_attributes =
          reinterpret_cast<decltype(a.free_attributes)>(dlsym(RTLD_DEFAULT, "freenect_free_device_attributes"));
      return a;
    }();
    return api;
  }
  bool has_registration() const { return copy_registration != nullptr && destroy_registration != nullptr; }
};

std::atomic<bool> g_fakenect_used{false};  // fakenect replays its dump once per process

std::vector<std::string> device_serials(freenect_context* ctx) {
  std::vector<std::string> serials;
  const OptionalApi& api = OptionalApi::get();
  if (api.list_attributes == nullptr || api.free_attributes == nullptr) return serials;
  freenect_device_attributes* list = nullptr;
  if (api.list_attributes(ctx, &list) < 0) return serials;
  for (auto* a = list; a != nullptr; a = a->next) serials.emplace_back(a->camera_serial ? a->camera_serial : "");
  api.free_attributes(list);
  return serials;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// Unwraps the Kinect's 32-bit camera clock (both streams share it; small back-steps between the
/// streams are fine: the step is taken as a signed 32-bit difference).
class TickUnwrapper {
 public:
  int64_t unwrap(uint32_t ts) {
    if (!started_) {
      started_ = true;
      value_ = ts;
    } else {
      value_ += static_cast<int32_t>(ts - last_);
    }
    last_ = ts;
    return value_;
  }
  void reset() { started_ = false; }

 private:
  bool started_ = false;
  uint32_t last_ = 0;
  int64_t value_ = 0;
};

struct RawFrame {
  std::vector<uint8_t> data;
  int64_t ticks = 0;  // unwrapped camera clock
  uint64_t device_us = 0;  // camera clock in µs (pairs only)
  int64_t host_us = 0;  // arrival
  int64_t index = 0;  // depth frame counter
  bool valid = false;
};

}  // namespace

FreenectLibrary loaded_freenect_library() {
  FreenectLibrary lib;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&freenect_init), &info) != 0 && info.dli_fname != nullptr)
    lib.path = info.dli_fname;
  lib.fakenect = !OptionalApi::get().has_registration();
  return lib;
}

struct FreenectSource::Impl {
  std::string source_uri;
  std::string spec;
  SourceOptions options;
  FreenectLibrary library;
  std::string fakenect_dir;

  freenect_context* ctx = nullptr;
  freenect_device* dev = nullptr;
  bool streaming = false;
  std::thread events;

  KinectDepthModel model = KinectDepthModel::default_model();
  std::unique_ptr<KinectRegistration> registration;
  CameraIntrinsics intrinsics;
  bool intrinsics_from_yaml = false;

  // Shared with the event thread (mutex).
  mutable std::mutex mutex;
  std::condition_variable wake;  // read() waits on it
  std::condition_variable slot_free;  // fakenect: the event thread waits on it
  bool quit_events = false;
  bool loop_ended = false;  // freenect_process_events failed (or fakenect's dump ended)
  bool events_exited = false;  // run_events has returned (for any reason)
  RawFrame pending_depth, pending_color;
  RawFrame ready_depth, ready_color;  // a pair for read()
  bool ready = false;
  TickUnwrapper unwrapper;
  std::vector<int64_t> depth_steps;
  int64_t last_depth_ticks = 0;
  bool have_last_depth = false;
  int64_t depth_index = -1;  // frame counter of the depth stream (camera time)
  int64_t sequence_base = 0;  // after a reconnect: frame.sequence goes on from the last one
  int64_t last_sequence = -1;  // read()'s thread
  FreenectStats stats;

  // Loss and reconnection.
  Reconnector reconnect{mutex, wake, [this](std::string* why) { return reopen(why); }};
  DeviceClockMapper clock;
  std::vector<SourceEvent> events_out;  // for take_events(): a long pause in a fakenect dump

  Impl(std::string uri, std::string device, const SourceOptions& opts)
      : source_uri(std::move(uri)), spec(std::move(device)), options(opts) {}
  ~Impl() {
    reconnect.stop_watching();
    close_device();
  }

  [[noreturn]] void fail(SourceError::Kind kind, const std::string& what) const {
    throw SourceError(kind, "source '" + source_uri + "': " + what);
  }

  double period_ticks() const {
    if (depth_steps.size() < 3) return kNominalPeriodTicks;
    std::vector<int64_t> v = depth_steps;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return static_cast<double>(v[v.size() / 2]);
  }

  // ---- event thread ----------------------------------------------------------------------------

  static void depth_callback(freenect_device* d, void* data, uint32_t ts) {
    static_cast<Impl*>(freenect_get_user(d))->on_frame(true, data, ts);
  }
  static void video_callback(freenect_device* d, void* data, uint32_t ts) {
    static_cast<Impl*>(freenect_get_user(d))->on_frame(false, data, ts);
  }

  void on_frame(bool depth, const void* data, uint32_t ts) {
    const int64_t arrival = host_clock_us();
    std::unique_lock<std::mutex> lock(mutex);
    const int64_t ticks = unwrapper.unwrap(ts);
    if (depth) count_depth_frame(ticks);
    RawFrame& mine = depth ? pending_depth : pending_color;
    RawFrame& other = depth ? pending_color : pending_depth;
    if (mine.valid) ++(depth ? stats.unpaired_depth : stats.unpaired_color);  // two in a row: the older had no partner
    const size_t bytes = depth ? kPixels * 2 : kPixels * 3;
    mine.data.assign(static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
    mine.ticks = ticks;
    mine.host_us = arrival;
    mine.index = depth ? depth_index : 0;
    mine.valid = true;
    if (!other.valid) return;
    const double period = period_ticks();
    const double dt = static_cast<double>(mine.ticks - other.ticks);
    if (std::abs(dt) > period / 2.0) {
      // Not a pair: the older of the two can no longer get a partner (the streams share one rate).
      RawFrame& older = dt > 0 ? other : mine;
      ++(&older == &pending_depth ? stats.unpaired_depth : stats.unpaired_color);
      older.valid = false;
      return;
    }
    // A pair. fakenect: wait until read() has taken the previous one (a recording drops nothing).
    if (library.fakenect) {
      slot_free.wait(lock, [&] { return !ready || quit_events; });
      if (quit_events) return;
    } else if (ready) {
      ++stats.dropped;
    }
    std::swap(ready_depth.data, pending_depth.data);
    std::swap(ready_color.data, pending_color.data);
    ready_depth.index = pending_depth.index;
    ready_depth.host_us = std::max(pending_depth.host_us, pending_color.host_us);
    // Camera time in µs, at the measured tick rate (nominally 60 MHz).
    ready_depth.device_us =
        static_cast<uint64_t>(std::llround(static_cast<double>(pending_depth.ticks) * (1e6 / kFps) / period));
    pending_depth.valid = pending_color.valid = false;
    ready = true;
    lock.unlock();
    wake.notify_all();
  }

  /// Depth frame counter by camera time; the period estimate from the recent steps.
  void count_depth_frame(int64_t ticks) {
    if (!have_last_depth) {
      depth_index = 0;
    } else if (ticks > last_depth_ticks) {
      const int64_t step = ticks - last_depth_ticks;
      const int64_t frames = std::max<int64_t>(1, std::llround(static_cast<double>(step) / period_ticks()));
      stats.sequence_gaps += frames - 1;
      depth_index += frames;
      depth_steps.push_back(step);
      if (depth_steps.size() > kPeriodWindow) depth_steps.erase(depth_steps.begin());
    } else {
      ++depth_index;  // a repeated or backwards timestamp: still a new frame
    }
    last_depth_ticks = ticks;
    have_last_depth = true;
  }

  void run_events() {
    pthread_setname_np(pthread_self(), "rt-freenect");
    if (library.fakenect) {
      // The caller's thread may block signals (the daemon's do); this one takes kWakeSignal.
      sigset_t wake_set;
      sigemptyset(&wake_set);
      sigaddset(&wake_set, wake_signal());
      pthread_sigmask(SIG_UNBLOCK, &wake_set, nullptr);
    }
    struct Exited {
      Impl& impl;
      ~Exited() {
        {
          std::lock_guard<std::mutex> lock(impl.mutex);
          impl.events_exited = true;
        }
        impl.wake.notify_all();
      }
    } exited{*this};
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (quit_events) return;
      }
      timeval timeout{0, 100000};
      const int rc = freenect_process_events_timeout(ctx, &timeout);
      // A signal interrupting libusb's poll is not a fault; anything else (an unplugged camera
      // is -1) ends the loop, and read() reports the loss.
      if (rc < 0 && rc != LIBUSB_ERROR_INTERRUPTED) break;
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      loop_ended = true;
    }
    wake.notify_all();
  }

  // ---- opening and closing ---------------------------------------------------------------------

  void load_intrinsics() {
    std::string path = options.camera_info_path;
    if (path.empty() && library.fakenect) {
      const std::string dump_yaml = fakenect_dir + "/camera_info.yaml";
      std::error_code ec;
      if (std::filesystem::is_regular_file(dump_yaml, ec)) path = dump_yaml;
    }
    if (path.empty()) return;
    try {
      intrinsics = load_camera_info(path, kinect::kWidth, kinect::kHeight, "the Kinect's colour grid");
    } catch (const SourceError& e) {
      fail(SourceError::Kind::kFatal, e.what());
    }
    intrinsics_from_yaml = true;
  }

  void check_mode() const {
    if (options.width != kinect::kWidth || options.height != kinect::kHeight || options.fps != 30)
      fail(SourceError::Kind::kFatal, "libfreenect streams 640x480 at 30 Hz only, not " +
                                          std::to_string(options.width) + "x" + std::to_string(options.height) +
                                          " at " + std::to_string(options.fps) + " Hz");
  }

  void check_fakenect() {
    const char* env = std::getenv("FAKENECT_PATH");
    if (env == nullptr || *env == '\0')
      fail(SourceError::Kind::kFatal,
           "the libfreenect loaded here is fakenect (" + library.path +
               "), which replays the dump folder named by FAKENECT_PATH, and FAKENECT_PATH is not set");
    fakenect_dir = env;
    FakenectDumpInfo info;
    try {
      info = check_fakenect_dump(fakenect_dir);
    } catch (const std::exception& e) {
      fail(SourceError::Kind::kFatal,
           std::string(e.what()) + " (FAKENECT_PATH; fakenect would exit the process on it)");
    }
    if (info.longest_gap > kFakenectGapWarning) {
      char gap[32];
      std::snprintf(gap, sizeof gap, "%.1f", info.longest_gap);
      events_out.push_back(
          {fakenect_dir + "/INDEX.txt:" + std::to_string(info.longest_gap_line),
           std::string("a pause of ") + gap +
               " s before this record: fakenect replays in real time and waits that long there (a stop "
               "request still ends it)"});
    }
  }

  /// fakenect sleeps the recorded pause between two records inside freenect_process_events
  /// (sleep(3), then usleep(3)), on the event thread. A stop must not wait for it: the thread is
  /// sent kWakeSignal, whose handler does nothing, so that the sleep returns early; repeated until
  /// the thread has left, since the signal may come just before the sleep begins.
  static int wake_signal() { return SIGRTMIN + 5; }
  static void install_wake_handler() {
    static std::once_flag once;
    std::call_once(once, [] {
      struct sigaction action {};
      action.sa_handler = [](int) {};
      sigemptyset(&action.sa_mask);
      action.sa_flags = 0;  // no SA_RESTART: the sleep returns
      sigaction(wake_signal(), &action, nullptr);
    });
  }
  void wake_and_join_events() {
    if (!events.joinable()) return;
    if (library.fakenect) {
      std::unique_lock<std::mutex> lock(mutex);
      while (!events_exited) {
        pthread_kill(events.native_handle(), wake_signal());
        wake.wait_for(lock, std::chrono::milliseconds(20), [&] { return events_exited; });
      }
    }
    events.join();
  }

  /// After every check: fakenect is used from here on.
  void claim_fakenect() {
    if (g_fakenect_used.exchange(true))
      fail(SourceError::Kind::kFatal,
           "fakenect already replayed its dump in this process (its position is process-wide; run a new process)");
  }

  /// Takes the device's registration data when the library has it and it looks like a real
  /// calibration; otherwise keeps the default model.
  void load_registration() {
    const OptionalApi& api = OptionalApi::get();
    model = KinectDepthModel::default_model();
    registration.reset();
    if (!api.has_registration()) return;
    freenect_registration reg = api.copy_registration(dev);
    const freenect_zero_plane_info& zp = reg.zero_plane_info;
    const bool usable = reg.raw_to_mm_shift != nullptr && reg.depth_to_rgb_shift != nullptr &&
                        reg.registration_table != nullptr && zp.reference_distance > 0 && zp.reference_pixel_size > 0 &&
                        std::isfinite(zp.reference_distance) && std::isfinite(zp.reference_pixel_size);
    if (usable) {
      model = KinectDepthModel::from_table(
          std::vector<uint16_t>(reg.raw_to_mm_shift, reg.raw_to_mm_shift + kinect::kRawValues));
      std::vector<std::array<int32_t, 2>> table(kPixels);
      for (size_t i = 0; i < kPixels; ++i) table[i] = {reg.registration_table[i][0], reg.registration_table[i][1]};
      registration = std::make_unique<KinectRegistration>(
          std::move(table), std::vector<int32_t>(reg.depth_to_rgb_shift, reg.depth_to_rgb_shift + kinect::kMaxMm),
          reg.reg_pad_info.start_lines);
      if (!intrinsics_from_yaml) {
        const double f = zp.reference_distance / (2.0 * zp.reference_pixel_size);
        intrinsics = CameraIntrinsics{};
        intrinsics.fx = intrinsics.fy = f;
        intrinsics.cx = kinect::kWidth / 2.0;
        intrinsics.cy = kinect::kHeight / 2.0;
      }
    }
    api.destroy_registration(&reg);
  }

  void open_device() {
    if (freenect_init(&ctx, nullptr) < 0) {
      ctx = nullptr;
      fail(SourceError::Kind::kRecoverable,
           "no freenect device: libfreenect cannot use USB here (freenect_init failed)");
    }
    freenect_set_log_level(ctx, FREENECT_LOG_WARNING);
    // The camera only: tilt motor and LED are left alone (and free for other programs).
    freenect_select_subdevices(ctx, FREENECT_DEVICE_CAMERA);
    const int count = freenect_num_devices(ctx);
    if (count <= 0) fail(SourceError::Kind::kRecoverable, "no freenect device (no Kinect v1 attached)");
    int rc = 0;
    if (spec.empty() || all_digits(spec)) {
      const int index = spec.empty() ? 0 : std::atoi(spec.c_str());
      if (index >= count)
        fail(SourceError::Kind::kRecoverable,
             "no freenect device #" + spec + " (" + std::to_string(count) + " attached)");
      rc = freenect_open_device(ctx, &dev, index);
    } else {
      const auto serials = device_serials(ctx);
      if (!serials.empty() && std::find(serials.begin(), serials.end(), spec) == serials.end()) {
        std::string seen;
        for (const auto& s : serials) seen += (seen.empty() ? "" : ", ") + s;
        fail(SourceError::Kind::kRecoverable, "no freenect device with serial '" + spec + "' (attached: " + seen + ")");
      }
      rc = freenect_open_device_by_camera_serial(ctx, &dev, spec.c_str());
    }
    if (rc < 0) {
      dev = nullptr;
      fail(SourceError::Kind::kRecoverable,
           "cannot open the Kinect" + (spec.empty() ? std::string() : " '" + spec + "'") +
               " (busy in another program, or no permission: see `ropetrack devices`)");
    }
    freenect_set_user(dev, this);
    freenect_set_depth_callback(dev, &Impl::depth_callback);
    freenect_set_video_callback(dev, &Impl::video_callback);
    if (freenect_set_video_mode(dev, freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB)) < 0 ||
        freenect_set_depth_mode(dev, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_11BIT)) < 0)
      fail(SourceError::Kind::kFatal, "the device refuses RGB / 11-bit depth at 640x480");
    load_registration();
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.depth_model = model.description();
      stats.device_registration = model.from_device();
      sequence_base = last_sequence + 1;
      quit_events = false;
      loop_ended = false;
      ready = false;
      pending_depth.valid = pending_color.valid = false;
      unwrapper.reset();
      depth_steps.clear();
      have_last_depth = false;
      depth_index = -1;
    }
    if (freenect_start_depth(dev) < 0 || freenect_start_video(dev) < 0)
      fail(SourceError::Kind::kRecoverable, "cannot start the depth and colour streams");
    clock.reset();
    if (library.fakenect) install_wake_handler();
    {
      std::lock_guard<std::mutex> lock(mutex);
      events_exited = false;
    }
    events = std::thread([this] { run_events(); });
    streaming = true;
  }

  void close_device() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      quit_events = true;
    }
    slot_free.notify_all();
    wake_and_join_events();
    if (dev != nullptr) {
      freenect_stop_depth(dev);
      freenect_stop_video(dev);
      freenect_close_device(dev);
      dev = nullptr;
    }
    if (ctx != nullptr) {
      freenect_shutdown(ctx);
      ctx = nullptr;
    }
    streaming = false;
  }

  bool reopen(std::string* why) {
    close_device();
    try {
      open_device();
      return true;
    } catch (const SourceError& e) {
      *why = e.what();
      close_device();
      return false;
    }
  }

  // ---- reading -----------------------------------------------------------------------------------

  void build(RgbdFrame& frame, const RawFrame& depth, const RawFrame& color) {
    const cv::Mat raw(kinect::kHeight, kinect::kWidth, CV_16UC1, const_cast<uint8_t*>(depth.data.data()));
    cv::Mat mm = model.to_mm(raw);
    if (registration) mm = registration->register_depth(mm);
    const cv::Mat rgb(kinect::kHeight, kinect::kWidth, CV_8UC3, const_cast<uint8_t*>(color.data.data()));
    cv::cvtColor(rgb, frame.bgr, cv::COLOR_RGB2BGR);
    frame.depth_mm = mm;
    frame.intrinsics = intrinsics;
    frame.sequence = sequence_base + depth.index;
    last_sequence = frame.sequence;
    frame.utime = clock.map(depth.device_us, depth.host_us);
  }

  SourceStatus read_streaming(RgbdFrame& frame, Clock::time_point deadline) {
    RawFrame depth, color;
    {
      std::unique_lock<std::mutex> lock(mutex);
      wake.wait_until(lock, deadline, [&] { return ready || loop_ended || reconnect.interrupt_pending(); });
      if (ready) {
        std::swap(depth.data, ready_depth.data);
        std::swap(color.data, ready_color.data);
        depth.device_us = ready_depth.device_us;
        depth.host_us = ready_depth.host_us;
        depth.index = ready_depth.index;
        ready = false;
        ++stats.frames;
      } else if (reconnect.take_interrupt()) {
        return SourceStatus::kTimeout;
      } else if (!loop_ended) {
        return SourceStatus::kTimeout;
      }
    }
    if (!depth.data.empty()) {
      slot_free.notify_all();
      build(frame, depth, color);
      return SourceStatus::kFrame;
    }
    // The event loop ended with nothing left to deliver.
    if (library.fakenect) {
      close_device();
      return SourceStatus::kEndOfStream;
    }
    return on_lost();
  }

  SourceStatus on_lost() {
    close_device();
    reconnect.lost();
    return SourceStatus::kDeviceLost;
  }

  SourceStatus read_reconnecting(RgbdFrame& frame, Clock::time_point deadline) {
    if (reconnect.wait_and_reopen(deadline) != Reconnector::Outcome::kReopened) return SourceStatus::kReconnecting;
    return read_streaming(frame, std::max(deadline, Clock::now() + std::chrono::milliseconds(options.read_timeout_ms)));
  }
};

FreenectSource::FreenectSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FreenectSource::~FreenectSource() = default;

std::unique_ptr<FreenectSource> FreenectSource::open(const std::string& device, const SourceOptions& options) {
  auto impl = std::make_unique<Impl>(device.empty() ? "freenect" : "freenect:" + device, device, options);
  impl->library = loaded_freenect_library();
  impl->stats.fakenect = impl->library.fakenect;
  impl->stats.library = impl->library.path;
  impl->check_mode();
  if (impl->library.fakenect) impl->check_fakenect();
  impl->load_intrinsics();
  if (impl->library.fakenect) impl->claim_fakenect();
  try {
    impl->open_device();
  } catch (...) {
    impl->close_device();
    throw;
  }
  if (!impl->library.fakenect) {
    // USB hot-plug (where libusb has it) wakes a reconnect early; without USB access here the
    // backoff poll does the work.
    impl->reconnect.watch_usb([](const UsbCamera& camera) {  // a Kinect v1's camera
      return camera.model.vendor_id == 0x045e &&
             (camera.model.product_id == 0x02ae || camera.model.product_id == 0x02bf);
    });
  }
  return std::unique_ptr<FreenectSource>(new FreenectSource(std::move(impl)));
}

SourceStatus FreenectSource::read(RgbdFrame& frame) {
  Impl& s = *impl_;
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::max(1, s.options.read_timeout_ms));
  if (s.streaming) return s.read_streaming(frame, deadline);
  if (s.library.fakenect) return SourceStatus::kEndOfStream;
  return s.read_reconnecting(frame, deadline);
}

bool FreenectSource::is_live() const { return !impl_->library.fakenect; }
std::vector<SourceEvent> FreenectSource::take_events() { return std::exchange(impl_->events_out, {}); }
std::string FreenectSource::uri() const { return impl_->source_uri; }
void FreenectSource::interrupt() { impl_->reconnect.interrupt(); }
FreenectStats FreenectSource::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->reconnect.counted(impl_->stats);
}
const CameraIntrinsics& FreenectSource::intrinsics() const { return impl_->intrinsics; }

std::vector<FreenectDeviceInfo> list_freenect_devices() {
  std::vector<FreenectDeviceInfo> out;
  if (loaded_freenect_library().fakenect) return out;
  freenect_context* ctx = nullptr;
  if (freenect_init(&ctx, nullptr) < 0)
    throw std::runtime_error("libfreenect cannot use USB here (freenect_init failed)");
  freenect_set_log_level(ctx, FREENECT_LOG_ERROR);
  freenect_select_subdevices(ctx, FREENECT_DEVICE_CAMERA);
  const int count = freenect_num_devices(ctx);
  const auto serials = device_serials(ctx);
  for (int i = 0; i < count; ++i)
    out.push_back({i, static_cast<size_t>(i) < serials.size() ? serials[static_cast<size_t>(i)] : std::string()});
  freenect_shutdown(ctx);
  return out;
}

}  // namespace ropetrack::driver
