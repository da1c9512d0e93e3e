#pragma once
// Supported RGB-D cameras on USB (libusb-1.0): enumeration with permissions, hot-plug events.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ropetrack::driver {

/// A camera model recognised by USB vendor/product id, the ropetrack source that reads it and what
/// serves that source.
struct UsbCameraModel {
  uint16_t vendor_id;
  uint16_t product_id;
  const char* name;
  const char* openni_driver;  ///< the OpenNI2 driver that serves it through `openni`
  const char* source;  ///< the source to use: "freenect" (libfreenect) or "openni"
  const char* served_by;  ///< the library (and Debian package) behind `source`
  const char* needs_file;  ///< file `source` needs, relative to the library folder; "" for none
};

/// The id table (Kinect v1 045e:02ae/02bf, Kinect v2 045e:02c4/02d8, PrimeSense/Asus 1d27:...).
const std::vector<UsbCameraModel>& supported_usb_cameras();
/// nullptr when the ids are not a supported camera.
const UsbCameraModel* find_usb_camera_model(uint16_t vendor_id, uint16_t product_id);

/// The other USB devices of a Kinect v1 (it shows up as three: camera, motor, audio). ropetrack
/// reads only the camera and leaves tilt and LED alone, but other programs (and libfreenect's
/// motor / audio sub-devices) need them: the udev rules cover them too.
struct UsbCompanionDevice {
  uint16_t vendor_id;
  uint16_t product_id;
  const char* name;
};
const std::vector<UsbCompanionDevice>& kinect_companion_devices();

/// Which path serves a camera here: the source URI to use, what serves it, and what is missing
/// (empty when nothing is). `library_dir`: where OpenNI2's driver folder lives (openni2_library_dir()).
struct CameraPath {
  std::string source;
  std::string served_by;
  std::string missing;
};
CameraPath camera_path(const UsbCameraModel& model, const std::string& library_dir);

/// udev rules giving `group` read/write access to every supported camera and the Kinect v1's motor
/// and audio devices (mode 0660, never world-writable; also TAG+="uaccess" for the logged-in seat user).
std::string udev_rules_text(const std::string& group = "plugdev");

struct UsbCamera {
  UsbCameraModel model{};
  int bus = 0;
  int address = 0;
  std::string port_path;  ///< e.g. "1.4.2"
  std::string device_node;  ///< /dev/bus/usb/BBB/DDD
  std::string serial;  ///< empty when unreadable (no permission, or no serial descriptor)
  bool can_open = false;  ///< this user may open the device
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

}  // namespace ropetrack::driver
