#include "ropetrack/driver/usb_watcher.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <mutex>
#include <pthread.h>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include <unistd.h>

#include <libusb.h>

namespace ropetrack::driver {

const std::vector<UsbCameraModel>& supported_usb_cameras() {
  constexpr const char* kFreenect = "libfreenect (Debian libfreenect0.5), read directly";
  constexpr const char* kFreenect2 =
      "libfreenect2's OpenNI2 driver (libfreenect2-openni2; not packaged in Debian bookworm: build libfreenect2 "
      "with its OpenNI2 driver and install libfreenect2-openni2.so as OpenNI2/Drivers/libfreenect2-openni2.so.0)";
  constexpr const char* kPs1080 = "OpenNI2's PS1080 driver (Debian libopenni2-0)";
  static const std::vector<UsbCameraModel> models = {
      {0x045e, 0x02ae, "Microsoft Kinect v1 (Xbox 360)", "libfreenect OpenNI2 driver (libFreenectDriver)", "freenect",
       kFreenect, ""},
      {0x045e, 0x02bf, "Microsoft Kinect v1 for Windows", "libfreenect OpenNI2 driver (libFreenectDriver)", "freenect",
       kFreenect, ""},
      {0x045e, 0x02c4, "Microsoft Kinect v2 for Windows", "libfreenect2 OpenNI2 driver (libfreenect2-openni2)",
       "openni", kFreenect2, "OpenNI2/Drivers/libfreenect2-openni2.so.0"},
      {0x045e, 0x02d8, "Microsoft Kinect v2 (Xbox One)", "libfreenect2 OpenNI2 driver (libfreenect2-openni2)", "openni",
       kFreenect2, "OpenNI2/Drivers/libfreenect2-openni2.so.0"},
      {0x1d27, 0x0600, "PrimeSense PS1080 / Asus Xtion", "OpenNI2 PS1080 driver (in libopenni2-0)", "openni", kPs1080,
       "OpenNI2/Drivers/libPS1080.so.0"},
      {0x1d27, 0x0601, "Asus Xtion Pro Live / PrimeSense Carmine 1.08", "OpenNI2 PS1080 driver (in libopenni2-0)",
       "openni", kPs1080, "OpenNI2/Drivers/libPS1080.so.0"},
      {0x1d27, 0x0609, "PrimeSense Carmine 1.09", "OpenNI2 PS1080 driver (in libopenni2-0)", "openni", kPs1080,
       "OpenNI2/Drivers/libPS1080.so.0"},
  };
  return models;
}

const UsbCameraModel* find_usb_camera_model(uint16_t vendor_id, uint16_t product_id) {
  for (const auto& model : supported_usb_cameras())
    if (model.vendor_id == vendor_id && model.product_id == product_id) return &model;
  return nullptr;
}

const std::vector<UsbCompanionDevice>& kinect_companion_devices() {
  static const std::vector<UsbCompanionDevice> devices = {
      {0x045e, 0x02b0, "Microsoft Kinect v1 (Xbox 360) motor"},
      {0x045e, 0x02ad, "Microsoft Kinect v1 (Xbox 360) audio"},
      {0x045e, 0x02c2, "Microsoft Kinect v1 for Windows motor"},
      {0x045e, 0x02be, "Microsoft Kinect v1 for Windows audio"},
  };
  return devices;
}

CameraPath camera_path(const UsbCameraModel& model, const std::string& library_dir) {
  CameraPath path;
  path.source = model.source;
  path.served_by = model.served_by;
  if (model.needs_file[0] == '\0') return path;
  // Debian's OpenNI2 loads only driver files named *.so.0.
  const std::string file = library_dir + "/" + model.needs_file;
  if (::access(file.c_str(), R_OK) != 0) path.missing = file + " is not installed";
  return path;
}

std::string udev_rules_text(const std::string& group) {
  std::ostringstream out;
  out << "# ropetrack: RGB-D cameras readable and writable by group '" << group
      << "' (never world-writable) and by the user at the seat.\n";
  auto rule = [&](uint16_t vendor_id, uint16_t product_id, const char* name) {
    char ids[64];
    std::snprintf(ids, sizeof(ids), "ATTR{idVendor}==\"%04x\", ATTR{idProduct}==\"%04x\"", vendor_id, product_id);
    out << "# " << name << "\n"
        << "SUBSYSTEM==\"usb\", " << ids << ", MODE:=\"0660\", GROUP:=\"" << group << "\", TAG+=\"uaccess\"\n";
  };
  for (const auto& model : supported_usb_cameras()) rule(model.vendor_id, model.product_id, model.name);
  for (const auto& device : kinect_companion_devices()) rule(device.vendor_id, device.product_id, device.name);
  return out.str();
}

namespace {
std::string usb_error(int code) { return libusb_strerror(static_cast<libusb_error>(code)); }

/// Bus/address identifies a device while it is attached.
using DeviceKey = std::tuple<int, int, uint16_t, uint16_t>;
}  // namespace

struct UsbWatcher::Impl {
  libusb_context* context = nullptr;
  std::thread thread;
  std::mutex mutex;
  std::condition_variable wake;
  bool quit = false;
  bool hotplug = false;
  libusb_hotplug_callback_handle hotplug_handle = 0;
  Callback callback;
  int poll_ms = 1000;

  static UsbCamera describe(libusb_device* device, const libusb_device_descriptor& desc, bool probe) {
    UsbCamera camera;
    camera.model = *find_usb_camera_model(desc.idVendor, desc.idProduct);
    camera.bus = libusb_get_bus_number(device);
    camera.address = libusb_get_device_address(device);
    uint8_t ports[8];
    const int depth = libusb_get_port_numbers(device, ports, sizeof(ports));
    std::ostringstream path;
    for (int i = 0; i < depth; ++i) path << (i ? "." : "") << static_cast<int>(ports[i]);
    camera.port_path = path.str();
    char node[64];
    std::snprintf(node, sizeof(node), "/dev/bus/usb/%03d/%03d", camera.bus, camera.address);
    camera.device_node = node;
    if (!probe) return camera;
    libusb_device_handle* handle = nullptr;
    const int rc = libusb_open(device, &handle);
    if (rc == 0) {
      camera.can_open = true;
      if (desc.iSerialNumber != 0) {
        unsigned char serial[256];
        const int n = libusb_get_string_descriptor_ascii(handle, desc.iSerialNumber, serial, sizeof(serial));
        if (n > 0) camera.serial.assign(reinterpret_cast<char*>(serial), static_cast<size_t>(n));
      }
      libusb_close(handle);
    } else {
      camera.can_open = false;
      camera.access_error = rc == LIBUSB_ERROR_ACCESS ? "permission denied on " + camera.device_node +
                                                            " (install the udev rule: `ropetrack devices` prints it)"
                                                      : usb_error(rc);
    }
    return camera;
  }

  std::vector<UsbCamera> list(bool probe) {
    std::vector<UsbCamera> cameras;
    libusb_device** devices = nullptr;
    const ssize_t count = libusb_get_device_list(context, &devices);
    if (count < 0) throw std::runtime_error("libusb: cannot list USB devices: " + usb_error(static_cast<int>(count)));
    for (ssize_t i = 0; i < count; ++i) {
      libusb_device_descriptor desc{};
      if (libusb_get_device_descriptor(devices[i], &desc) != 0) continue;
      if (find_usb_camera_model(desc.idVendor, desc.idProduct) == nullptr) continue;
      cameras.push_back(describe(devices[i], desc, probe));
    }
    libusb_free_device_list(devices, 1);
    return cameras;
  }

  static int LIBUSB_CALL on_hotplug(libusb_context*, libusb_device* device, libusb_hotplug_event event, void* user) {
    auto* self = static_cast<Impl*>(user);
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(device, &desc) != 0) return 0;
    if (find_usb_camera_model(desc.idVendor, desc.idProduct) == nullptr) return 0;
    // No device I/O inside a libusb hot-plug callback: describe without opening.
    const UsbCamera camera = describe(device, desc, false);
    if (self->callback) self->callback(camera, event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED);
    return 0;
  }

  void run_hotplug() {
    pthread_setname_np(pthread_self(), "rt-usb-watch");
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (quit) return;
      }
      timeval tv{0, 100000};
      libusb_handle_events_timeout_completed(context, &tv, nullptr);
    }
  }

  void run_poll() {
    pthread_setname_np(pthread_self(), "rt-usb-watch");
    std::map<DeviceKey, UsbCamera> known;
    auto snapshot = [&] {
      std::map<DeviceKey, UsbCamera> now;
      try {
        for (auto& camera : list(false))
          now[{camera.bus, camera.address, camera.model.vendor_id, camera.model.product_id}] = camera;
      } catch (const std::exception&) {
      }
      return now;
    };
    known = snapshot();
    std::unique_lock<std::mutex> lock(mutex);
    while (!quit) {
      wake.wait_for(lock, std::chrono::milliseconds(poll_ms));
      if (quit) break;
      lock.unlock();
      auto now = snapshot();
      for (auto& [key, camera] : now)
        if (!known.count(key) && callback) callback(camera, true);
      for (auto& [key, camera] : known)
        if (!now.count(key) && callback) callback(camera, false);
      known = std::move(now);
      lock.lock();
    }
  }
};

UsbWatcher::UsbWatcher() : impl_(std::make_unique<Impl>()) {
  const int rc = libusb_init(&impl_->context);
  if (rc != 0) {
    impl_->context = nullptr;
    throw std::runtime_error("libusb: cannot initialise USB access: " + usb_error(rc) +
                             " (is /dev/bus/usb present and readable?)");
  }
}

UsbWatcher::~UsbWatcher() {
  stop();
  if (impl_->context != nullptr) libusb_exit(impl_->context);
}

std::vector<UsbCamera> UsbWatcher::list() { return impl_->list(true); }

void UsbWatcher::start(Callback callback, int poll_ms) {
  stop();
  impl_->callback = std::move(callback);
  impl_->poll_ms = poll_ms;
  impl_->quit = false;
  impl_->hotplug = false;
  if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
    const int rc = libusb_hotplug_register_callback(
        impl_->context,
        static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        LIBUSB_HOTPLUG_NO_FLAGS, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
        &Impl::on_hotplug, impl_.get(), &impl_->hotplug_handle);
    impl_->hotplug = rc == LIBUSB_SUCCESS;
  }
  Impl* impl = impl_.get();
  if (impl_->hotplug)
    impl_->thread = std::thread([impl] { impl->run_hotplug(); });
  else
    impl_->thread = std::thread([impl] { impl->run_poll(); });
}

void UsbWatcher::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->quit = true;
  }
  impl_->wake.notify_all();
  if (impl_->hotplug) {
    // Deregistering wakes a thread blocked in libusb_handle_events.
    libusb_hotplug_deregister_callback(impl_->context, impl_->hotplug_handle);
  }
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->hotplug = false;
}

bool UsbWatcher::hotplug_active() const { return impl_->hotplug; }

}  // namespace ropetrack::driver
