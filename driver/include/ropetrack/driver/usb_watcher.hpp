#pragma once
// Supported RGB-D cameras on USB (libusb-1.0): enumeration with permissions, hot-plug events.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ropetrack {

/// A camera model recognised by USB vendor/product id, and the OpenNI2 driver that serves it.
struct UsbCameraModel {
  uint16_t vendor_id;
  uint16_t product_id;
  const char* name;
  const char* openni_driver;
};

/// The id table (Kinect v1 045e:02ae/02bf, Kinect v2 045e:02c4/02d8, PrimeSense/Asus 1d27:...).
const std::vector<UsbCameraModel>& supported_usb_cameras();
/// nullptr when the ids are not a supported camera.
const UsbCameraModel* find_usb_camera_model(uint16_t vendor_id, uint16_t product_id);

/// udev rules giving `group` read/write access to every supported camera (mode 0660, never
/// world-writable; also TAG+="uaccess" for the logged-in seat user).
std::string udev_rules_text(const std::string& group = "plugdev");

struct UsbCamera {
  UsbCameraModel model{};
  int bus = 0;
  int address = 0;
  std::string port_path;     ///< e.g. "1.4.2"
  std::string device_node;   ///< /dev/bus/usb/BBB/DDD
  std::string serial;        ///< empty when unreadable (no permission, or no serial descriptor)
  bool can_open = false;     ///< this user may open the device
  std::string access_error;  ///< why not, when !can_open
};

class UsbWatcher {
 public:
  /// arrived = true when a camera appeared, false when it went away.
  using Callback = std::function<void(const UsbCamera& camera, bool arrived)>;

  /// Throws std::runtime_error with libusb's message when USB cannot be used here (e.g. no usbfs).
  UsbWatcher();
  ~UsbWatcher();
  UsbWatcher(const UsbWatcher&) = delete;
  UsbWatcher& operator=(const UsbWatcher&) = delete;

  /// Supported cameras attached now.
  std::vector<UsbCamera> list();
  /// Starts one thread delivering `callback`: libusb hot-plug events where libusb supports them,
  /// otherwise a poll of list() every `poll_ms` that reports the differences.
  void start(Callback callback, int poll_ms = 1000);
  void stop();
  /// True when start() uses libusb hot-plug (false: polling).
  bool hotplug_active() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ropetrack
