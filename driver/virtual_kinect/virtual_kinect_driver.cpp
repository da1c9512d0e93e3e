// A virtual Kinect: a real OpenNI2 driver plugin (OniDriverAPI.h) that enumerates one Kinect-like
// device and streams depth (DEPTH_1_MM) and colour (RGB888) rendered by ropetrack::synthetic::Scene.
// Tests load it from a private OpenNI2 driver directory; nothing is installed system-wide.
//
// Environment (read when OpenNI initialises the driver):
//   ROPETRACK_VKINECT_SCENE    synthetic scene name (default "static")
//   ROPETRACK_VKINECT_SERIAL   serial number; the URI is "vkinect://SERIAL" (default "VK0001")
//   ROPETRACK_VKINECT_LOOP     "0": stop delivering after the scene's last frame (default: loop)
//   ROPETRACK_VKINECT_NOISE    "0": render without the depth-noise model (default: with noise)
//   ROPETRACK_VKINECT_REGISTRATION "0": no hardware depth-to-colour registration (the driver then
//                              only answers convertDepthToColorCoordinates, like an uncalibrated
//                              device; the source registers in software)
//   ROPETRACK_VKINECT_CONTROL  path of a control file polled every 10 ms. Each line is a command,
//                              applied in order to the default state (plugged, streaming):
//                              "unplug", "plug", "freeze" (connected, no frames), "thaw".
//                              A missing or empty file means plugged and streaming.
//   ROPETRACK_VKINECT_DROP     "AFTER_MS:FOR_MS": unplug AFTER_MS after initialisation and plug
//                              back FOR_MS later (once), without a control file.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <pthread.h>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#define XN_NEW(type, ...) new type(__VA_ARGS__)
#define XN_DELETE(p) delete (p)
#include <Driver/OniDriverAPI.h>
#include <opencv2/imgproc.hpp>

#include "ropetrack/synthetic/scene.hpp"

namespace {

using Clock = std::chrono::steady_clock;

std::string env_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? std::string(value) : fallback;
}

bool env_flag(const char* name, bool fallback) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return fallback;
  return std::string(value) != "0";
}

/// State the control file (or the drop schedule) asks for.
struct ControlState {
  bool plugged = true;
  bool frozen = false;
  bool operator==(const ControlState& o) const { return plugged == o.plugged && frozen == o.frozen; }
};

ControlState parse_control(const std::string& text) {
  ControlState state;
  std::istringstream lines(text);
  std::string word;
  while (lines >> word) {
    if (word == "unplug")
      state.plugged = false;
    else if (word == "plug")
      state.plugged = true;
    else if (word == "freeze")
      state.frozen = true;
    else if (word == "thaw")
      state.frozen = false;
  }
  return state;
}

// The modes a Kinect v1 driver offers for both sensors (depth in mm, colour RGB888).
constexpr int kModes[][3] = {{640, 480, 30}, {640, 480, 15}, {320, 240, 30}};
constexpr int kMaxDepthMm = 10000;

/// Scenes are built once per resolution and shared by every device the driver opens (rendering a
/// frame is const and independent of other frames).
class SceneCache {
 public:
  std::shared_ptr<const ropetrack::synthetic::Scene> get(int width, int height, int fps) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto key = std::make_tuple(width, height, fps);
    auto it = scenes_.find(key);
    if (it != scenes_.end()) return it->second;
    ropetrack::synthetic::SceneOptions options;
    options.width = width;
    options.height = height;
    options.fps = fps;
    options.depth_noise = env_flag("ROPETRACK_VKINECT_NOISE", true);
    const std::string name = env_or("ROPETRACK_VKINECT_SCENE", "static");
    std::shared_ptr<const ropetrack::synthetic::Scene> scene;
    try {
      scene = std::make_shared<const ropetrack::synthetic::Scene>(ropetrack::synthetic::Scene::make(name, options));
    } catch (const std::exception& e) {
      // Never let an exception cross the C driver interface; the stream refuses to start instead.
      std::fprintf(stderr, "virtual Kinect: cannot make scene '%s': %s\n", name.c_str(), e.what());
    }
    scenes_[key] = scene;
    return scene;
  }

 private:
  std::mutex mutex_;
  std::map<std::tuple<int, int, int>, std::shared_ptr<const ropetrack::synthetic::Scene>> scenes_;
};

class VirtualDevice;

class VirtualStream : public oni::driver::StreamBase {
 public:
  VirtualStream(VirtualDevice& device, OniSensorType type) : device_(device), type_(type) {
    mode_.pixelFormat = type == ONI_SENSOR_DEPTH ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888;
    mode_.resolutionX = 640;
    mode_.resolutionY = 480;
    mode_.fps = 30;
  }

  OniStatus start() override;
  void stop() override;

  OniStatus setProperty(int id, const void* data, int size) override;
  OniStatus getProperty(int id, void* data, int* size) override;
  OniBool isPropertySupported(int id) override;
  OniStatus convertDepthToColorCoordinates(StreamBase* color, int x, int y, OniDepthPixel, int* cx, int* cy) override {
    // The synthetic frames share one pixel grid: the "calibration" maps a pixel onto itself.
    if (color == nullptr) return ONI_STATUS_BAD_PARAMETER;
    *cx = x;
    *cy = y;
    return ONI_STATUS_OK;
  }

  /// Called by the device thread with the rendered frame; fills and raises one OniFrame.
  void deliver(const ropetrack::synthetic::SceneFrame& scene_frame, int frame_index, uint64_t timestamp_us);

  OniSensorType type() const { return type_; }
  OniVideoMode mode() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return mode_;
  }
  bool started() const { return started_.load(); }

 private:
  VirtualDevice& device_;
  const OniSensorType type_;
  mutable std::mutex mutex_;
  OniVideoMode mode_{};
  bool mirroring_ = true;  // PrimeSense/Kinect drivers start mirrored; the source turns it off
  std::atomic<bool> started_{false};
};

class VirtualKinectDriver;

class VirtualDevice : public oni::driver::DeviceBase {
 public:
  VirtualDevice(VirtualKinectDriver& driver, const OniDeviceInfo& info);
  ~VirtualDevice() override;

  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override {
    *infos = sensors_;
    *count = 2;
    return ONI_STATUS_OK;
  }
  oni::driver::StreamBase* createStream(OniSensorType type) override {
    if (type != ONI_SENSOR_DEPTH && type != ONI_SENSOR_COLOR) return nullptr;
    std::lock_guard<std::mutex> lock(mutex_);
    auto* stream = new VirtualStream(*this, type);
    streams_.push_back(stream);
    return stream;
  }
  void destroyStream(oni::driver::StreamBase* stream) override {
    auto* virtual_stream = static_cast<VirtualStream*>(stream);
    virtual_stream->stop();
    {
      // Lock order: delivery, then the stream list. Once out of the list, the device thread
      // (which re-reads the list under the delivery lock) cannot touch the stream any more.
      std::lock_guard<std::mutex> delivering(delivery_mutex_);
      std::lock_guard<std::mutex> lock(mutex_);
      streams_.erase(std::remove(streams_.begin(), streams_.end(), virtual_stream), streams_.end());
    }
    delete virtual_stream;
  }

  OniStatus setProperty(int id, const void* data, int size) override;
  OniStatus getProperty(int id, void* data, int* size) override;
  OniBool isPropertySupported(int id) override;
  OniBool isImageRegistrationModeSupported(OniImageRegistrationMode mode) override {
    return mode == ONI_IMAGE_REGISTRATION_OFF || (mode == ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR && hw_registration_);
  }

  /// The USB cable was pulled: no more frames, streams cannot restart.
  void unplug() {
    unplugged_ = true;
    wake_.notify_all();
  }
  void set_frozen(bool frozen) { frozen_ = frozen; }
  bool unplugged() const { return unplugged_.load(); }
  void stream_state_changed() {
    std::lock_guard<std::mutex> lock(mutex_);
    wake_.notify_all();
  }
  /// Held while frames are raised, so that stop() returns only once no frame is in flight.
  std::mutex& delivery_mutex() { return delivery_mutex_; }
  std::shared_ptr<const ropetrack::synthetic::Scene> scene_for(const OniVideoMode& mode);
  const OniDeviceInfo& info() const { return info_; }

 private:
  void run();

  VirtualKinectDriver& driver_;
  OniDeviceInfo info_;
  OniVideoMode modes_[2][std::size(kModes)];
  OniSensorInfo sensors_[2];
  bool hw_registration_;
  int registration_mode_ = ONI_IMAGE_REGISTRATION_OFF;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<VirtualStream*> streams_;
  std::mutex delivery_mutex_;
  std::atomic<bool> unplugged_{false};
  std::atomic<bool> frozen_{false};
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

class VirtualKinectDriver : public oni::driver::DriverBase {
 public:
  explicit VirtualKinectDriver(OniDriverServices* services) : DriverBase(services) {
    const std::string serial = env_or("ROPETRACK_VKINECT_SERIAL", "VK0001");
    std::memset(&info_, 0, sizeof(info_));
    std::snprintf(info_.uri, sizeof(info_.uri), "vkinect://%s", serial.c_str());
    std::snprintf(info_.vendor, sizeof(info_.vendor), "%s", "Microsoft (virtual)");
    std::snprintf(info_.name, sizeof(info_.name), "%s", "Virtual Kinect");
    info_.usbVendorId = 0x045e;
    info_.usbProductId = 0x02ae;
    serial_ = serial;
  }

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback state_changed, void* cookie) override {
    DriverBase::initialize(connected, disconnected, state_changed, cookie);
    control_path_ = env_or("ROPETRACK_VKINECT_CONTROL", "");
    const std::string drop = env_or("ROPETRACK_VKINECT_DROP", "");
    if (!drop.empty()) {
      long after_ms = 0, for_ms = 0;
      if (std::sscanf(drop.c_str(), "%ld:%ld", &after_ms, &for_ms) == 2 && after_ms >= 0 && for_ms >= 0) {
        drop_at_ = Clock::now() + std::chrono::milliseconds(after_ms);
        replug_at_ = *drop_at_ + std::chrono::milliseconds(for_ms);
      }
    }
    state_ = desired_state();
    plugged_ = state_.plugged;
    if (state_.plugged) deviceConnected(&info_);
    monitor_ = std::thread([this] { monitor(); });
    return ONI_STATUS_OK;
  }

  OniStatus tryDevice(const char* uri) override {
    return std::strcmp(uri, info_.uri) == 0 && plugged_ ? ONI_STATUS_OK : ONI_STATUS_ERROR;
  }

  oni::driver::DeviceBase* deviceOpen(const char* uri, const char* /*mode*/) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (std::strcmp(uri, info_.uri) != 0 || !plugged_) return nullptr;
    auto* device = new VirtualDevice(*this, info_);
    device->set_frozen(state_.frozen);
    devices_.push_back(device);
    return device;
  }

  void deviceClose(oni::driver::DeviceBase* device) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      devices_.erase(std::remove(devices_.begin(), devices_.end(), device), devices_.end());
    }
    delete static_cast<VirtualDevice*>(device);
  }

  void shutdown() override {
    {
      std::lock_guard<std::mutex> lock(monitor_mutex_);
      quit_ = true;
    }
    monitor_wake_.notify_all();
    if (monitor_.joinable()) monitor_.join();
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto* device : devices_) delete static_cast<VirtualDevice*>(device);
    devices_.clear();
  }

  void* enableFrameSync(oni::driver::StreamBase** streams, int count) override {
    // All streams of a device are produced by one thread with one frame index per tick.
    if (streams == nullptr || count < 1) return nullptr;
    return new int(count);
  }
  void disableFrameSync(void* group) override { delete static_cast<int*>(group); }

  SceneCache& scenes() { return scenes_; }
  const std::string& serial() const { return serial_; }

 private:
  ControlState desired_state() const {
    ControlState state;
    if (!control_path_.empty()) {
      std::ifstream file(control_path_);
      if (file) {
        std::stringstream text;
        text << file.rdbuf();
        state = parse_control(text.str());
      }
    }
    const auto now = Clock::now();
    if (drop_at_ && now >= *drop_at_ && now < replug_at_) state.plugged = false;
    return state;
  }

  void monitor() {
    pthread_setname_np(pthread_self(), "vkinect-ctl");
    std::unique_lock<std::mutex> lock(monitor_mutex_);
    while (!quit_) {
      monitor_wake_.wait_for(lock, std::chrono::milliseconds(10));
      if (quit_) break;
      const ControlState next = desired_state();
      if (next == state_) continue;
      if (next.frozen != state_.frozen) {
        std::lock_guard<std::mutex> devices_lock(mutex_);
        for (auto* device : devices_) static_cast<VirtualDevice*>(device)->set_frozen(next.frozen);
      }
      const bool plug_changed = next.plugged != state_.plugged;
      {
        std::lock_guard<std::mutex> devices_lock(mutex_);
        if (plug_changed && !next.plugged)
          for (auto* device : devices_) static_cast<VirtualDevice*>(device)->unplug();
        plugged_ = next.plugged;
      }
      state_ = next;
      // OpenNI's callbacks run without our device lock held (they may call back into the driver).
      if (plug_changed) {
        if (next.plugged)
          deviceConnected(&info_);
        else
          deviceDisconnected(&info_);
      }
    }
  }

  OniDeviceInfo info_;
  std::string serial_;
  std::string control_path_;
  std::optional<Clock::time_point> drop_at_;
  Clock::time_point replug_at_;
  ControlState state_;  // monitor thread only (and initialize)
  std::atomic<bool> plugged_{false};
  std::mutex mutex_;  // devices_
  std::vector<oni::driver::DeviceBase*> devices_;
  std::mutex monitor_mutex_;
  std::condition_variable monitor_wake_;
  bool quit_ = false;
  std::thread monitor_;
  SceneCache scenes_;
};

// ---------------------------------------------------------------------------------------------

VirtualDevice::VirtualDevice(VirtualKinectDriver& driver, const OniDeviceInfo& info)
    : driver_(driver), info_(info), hw_registration_(env_flag("ROPETRACK_VKINECT_REGISTRATION", true)) {
  const OniSensorType types[2] = {ONI_SENSOR_DEPTH, ONI_SENSOR_COLOR};
  for (int s = 0; s < 2; ++s) {
    for (size_t m = 0; m < std::size(kModes); ++m) {
      modes_[s][m].pixelFormat = s == 0 ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888;
      modes_[s][m].resolutionX = kModes[m][0];
      modes_[s][m].resolutionY = kModes[m][1];
      modes_[s][m].fps = kModes[m][2];
    }
    sensors_[s].sensorType = types[s];
    sensors_[s].numSupportedVideoModes = static_cast<int>(std::size(kModes));
    sensors_[s].pSupportedVideoModes = modes_[s];
  }
  thread_ = std::thread([this] { run(); });
}

VirtualDevice::~VirtualDevice() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  for (auto* stream : streams_) delete stream;
}

std::shared_ptr<const ropetrack::synthetic::Scene> VirtualDevice::scene_for(const OniVideoMode& mode) {
  return driver_.scenes().get(mode.resolutionX, mode.resolutionY, mode.fps);
}

OniStatus VirtualDevice::setProperty(int id, const void* data, int size) {
  if (id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION) {
    if (size != sizeof(int)) return ONI_STATUS_BAD_PARAMETER;
    const int mode = *static_cast<const int*>(data);
    if (!isImageRegistrationModeSupported(static_cast<OniImageRegistrationMode>(mode))) return ONI_STATUS_NOT_SUPPORTED;
    registration_mode_ = mode;  // the synthetic frames are registered already: nothing else changes
    return ONI_STATUS_OK;
  }
  return ONI_STATUS_NOT_SUPPORTED;
}

namespace {
OniStatus copy_string(const std::string& text, void* data, int* size) {
  if (*size < static_cast<int>(text.size()) + 1) return ONI_STATUS_BAD_PARAMETER;
  std::memcpy(data, text.c_str(), text.size() + 1);
  *size = static_cast<int>(text.size()) + 1;
  return ONI_STATUS_OK;
}
template <class T>
OniStatus copy_value(const T& value, void* data, int* size) {
  if (*size < static_cast<int>(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
  std::memcpy(data, &value, sizeof(T));
  *size = sizeof(T);
  return ONI_STATUS_OK;
}
}  // namespace

OniStatus VirtualDevice::getProperty(int id, void* data, int* size) {
  switch (id) {
    case ONI_DEVICE_PROPERTY_SERIAL_NUMBER: return copy_string(driver_.serial(), data, size);
    case ONI_DEVICE_PROPERTY_FIRMWARE_VERSION: return copy_string("virtual-1.0", data, size);
    case ONI_DEVICE_PROPERTY_HARDWARE_VERSION: return copy_value<int>(1, data, size);
    case ONI_DEVICE_PROPERTY_DRIVER_VERSION: return copy_value(OniVersion{1, 0, 0, 0}, data, size);
    case ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION: return copy_value<int>(registration_mode_, data, size);
    default: return ONI_STATUS_NOT_SUPPORTED;
  }
}

OniBool VirtualDevice::isPropertySupported(int id) {
  return id == ONI_DEVICE_PROPERTY_SERIAL_NUMBER || id == ONI_DEVICE_PROPERTY_FIRMWARE_VERSION ||
         id == ONI_DEVICE_PROPERTY_HARDWARE_VERSION || id == ONI_DEVICE_PROPERTY_DRIVER_VERSION ||
         id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION;
}

void VirtualDevice::run() {
  pthread_setname_np(pthread_self(), "vkinect-render");  // the synthetic scene, not the product's work
  // One thread per device renders one scene frame per tick and hands it to every started stream
  // with the same frame index and timestamp (what OpenNI's frame sync matches on).
  int frame_index = 0;
  Clock::time_point next_tick = Clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!quit_) {
    std::vector<VirtualStream*> active;
    for (auto* stream : streams_)
      if (stream->started()) active.push_back(stream);
    if (active.empty() || unplugged_) {
      wake_.wait(lock);
      next_tick = Clock::now();
      continue;
    }
    const OniVideoMode mode = active.front()->mode();
    const auto period = std::chrono::microseconds(1000000 / std::max(1, mode.fps));
    if (Clock::now() < next_tick) {
      wake_.wait_until(lock, next_tick);
      continue;  // re-check quit/streams after every wake-up
    }
    next_tick += period;
    // Fell behind (a loaded machine): skip whole ticks, like a camera dropping frames; its clock
    // stays on the frame grid.
    const auto behind = Clock::now() - next_tick;
    if (behind > 4 * period) next_tick += period * (behind / period);
    if (frozen_) continue;
    auto scene = scene_for(mode);
    if (!scene) continue;
    const int count = scene->frame_count();
    if (count <= 0) continue;
    if (frame_index >= count && !env_flag("ROPETRACK_VKINECT_LOOP", true)) continue;
    ++frame_index;  // OpenNI frame indices start at 1
    const int scene_index = (frame_index - 1) % count;
    // Device clock: µs since the steady clock's epoch (not host wall time), like a camera's counter.
    const uint64_t timestamp_us = static_cast<uint64_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(next_tick.time_since_epoch()).count());
    active.clear();
    lock.unlock();
    const ropetrack::synthetic::SceneFrame rendered = scene->render(scene_index);
    {
      std::lock_guard<std::mutex> delivering(delivery_mutex_);
      {
        // Streams may have been destroyed while rendering: take the list afresh.
        std::lock_guard<std::mutex> relock(mutex_);
        active.clear();
        for (auto* stream : streams_)
          if (stream->started()) active.push_back(stream);
      }
      if (!unplugged_ && !frozen_)
        for (auto* stream : active) stream->deliver(rendered, frame_index, timestamp_us);
    }
    lock.lock();
  }
}

// ---------------------------------------------------------------------------------------------

OniStatus VirtualStream::start() {
  if (device_.unplugged()) return ONI_STATUS_ERROR;
  if (!device_.scene_for(mode())) return ONI_STATUS_ERROR;
  started_ = true;
  device_.stream_state_changed();
  return ONI_STATUS_OK;
}

void VirtualStream::stop() {
  {
    std::lock_guard<std::mutex> delivering(device_.delivery_mutex());
    started_ = false;
  }
  device_.stream_state_changed();
}

OniStatus VirtualStream::setProperty(int id, const void* data, int size) {
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE: {
      if (size != sizeof(OniVideoMode)) return ONI_STATUS_BAD_PARAMETER;
      const OniVideoMode& wanted = *static_cast<const OniVideoMode*>(data);
      const OniPixelFormat format = type_ == ONI_SENSOR_DEPTH ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888;
      bool supported = wanted.pixelFormat == format;
      bool mode_found = false;
      for (const auto& m : kModes)
        mode_found |= wanted.resolutionX == m[0] && wanted.resolutionY == m[1] && wanted.fps == m[2];
      if (!supported || !mode_found) return ONI_STATUS_NOT_SUPPORTED;
      if (started_) return ONI_STATUS_OUT_OF_FLOW;
      std::lock_guard<std::mutex> lock(mutex_);
      mode_ = wanted;
      return ONI_STATUS_OK;
    }
    case ONI_STREAM_PROPERTY_MIRRORING: {
      if (size != sizeof(OniBool)) return ONI_STATUS_BAD_PARAMETER;
      std::lock_guard<std::mutex> lock(mutex_);
      mirroring_ = *static_cast<const OniBool*>(data) != 0;
      return ONI_STATUS_OK;
    }
    default: return ONI_STATUS_NOT_SUPPORTED;
  }
}

OniStatus VirtualStream::getProperty(int id, void* data, int* size) {
  const OniVideoMode current = mode();
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE: return copy_value(current, data, size);
    case ONI_STREAM_PROPERTY_MIRRORING: {
      std::lock_guard<std::mutex> lock(mutex_);
      return copy_value<OniBool>(mirroring_ ? TRUE : FALSE, data, size);
    }
    case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
    case ONI_STREAM_PROPERTY_VERTICAL_FOV: {
      // FOV that reproduces the scene's focal lengths: fx = w / (2 tan(hfov / 2)).
      const auto scene = device_.scene_for(current);
      if (!scene) return ONI_STATUS_ERROR;
      const auto& k = scene->intrinsics();
      const double fov = id == ONI_STREAM_PROPERTY_HORIZONTAL_FOV ? 2.0 * std::atan(k.width / (2.0 * k.fx))
                                                                  : 2.0 * std::atan(k.height / (2.0 * k.fy));
      return copy_value<float>(static_cast<float>(fov), data, size);
    }
    case ONI_STREAM_PROPERTY_MAX_VALUE:
      if (type_ != ONI_SENSOR_DEPTH) return ONI_STATUS_NOT_SUPPORTED;
      return copy_value<int>(kMaxDepthMm, data, size);
    case ONI_STREAM_PROPERTY_MIN_VALUE:
      if (type_ != ONI_SENSOR_DEPTH) return ONI_STATUS_NOT_SUPPORTED;
      return copy_value<int>(0, data, size);
    case ONI_STREAM_PROPERTY_STRIDE:
      return copy_value<int>(current.resolutionX * (type_ == ONI_SENSOR_DEPTH ? 2 : 3), data, size);
    case ONI_STREAM_PROPERTY_CROPPING:
      return copy_value(OniCropping{0, 0, 0, current.resolutionX, current.resolutionY}, data, size);
    default: return ONI_STATUS_NOT_SUPPORTED;
  }
}

OniBool VirtualStream::isPropertySupported(int id) {
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE:
    case ONI_STREAM_PROPERTY_MIRRORING:
    case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
    case ONI_STREAM_PROPERTY_VERTICAL_FOV:
    case ONI_STREAM_PROPERTY_STRIDE:
    case ONI_STREAM_PROPERTY_CROPPING: return TRUE;
    case ONI_STREAM_PROPERTY_MAX_VALUE:
    case ONI_STREAM_PROPERTY_MIN_VALUE: return type_ == ONI_SENSOR_DEPTH;
    default: return FALSE;
  }
}

void VirtualStream::deliver(const ropetrack::synthetic::SceneFrame& scene_frame, int frame_index,
                            uint64_t timestamp_us) {
  const OniVideoMode current = mode();
  bool mirror;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    mirror = mirroring_;
  }
  const cv::Mat& source = type_ == ONI_SENSOR_DEPTH ? scene_frame.frame.depth_mm : scene_frame.frame.bgr;
  if (source.cols != current.resolutionX || source.rows != current.resolutionY) return;
  OniFrame* frame = getServices().acquireFrame();
  if (frame == nullptr) return;
  const int bytes_per_pixel = type_ == ONI_SENSOR_DEPTH ? 2 : 3;
  const int stride = current.resolutionX * bytes_per_pixel;
  frame->sensorType = type_;
  frame->timestamp = timestamp_us;
  frame->frameIndex = frame_index;
  frame->width = current.resolutionX;
  frame->height = current.resolutionY;
  frame->videoMode = current;
  frame->croppingEnabled = FALSE;
  frame->cropOriginX = 0;
  frame->cropOriginY = 0;
  frame->stride = stride;
  frame->dataSize = stride * current.resolutionY;
  // Whole-image copies (OpenCV's vectorised ones) into the frame buffer: depth as is, colour
  // BGR (OpenCV) -> RGB888 (OpenNI), mirrored first when asked.
  cv::Mat out(current.resolutionY, current.resolutionX, source.type(), frame->data, static_cast<size_t>(stride));
  cv::Mat flipped;
  if (mirror) cv::flip(source, flipped, 1);
  const cv::Mat& in = mirror ? flipped : source;
  if (type_ == ONI_SENSOR_DEPTH) {
    in.copyTo(out);
  } else {
    cv::cvtColor(in, out, cv::COLOR_BGR2RGB);
  }
  raiseNewFrame(frame);
  getServices().releaseFrame(frame);
}

}  // namespace

ONI_EXPORT_DRIVER(VirtualKinectDriver)
