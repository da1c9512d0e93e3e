// `ropetrack devices`: supported RGB-D cameras on USB (libusb), which path serves each (libfreenect
// for Kinect v1, OpenNI2 for PrimeSense / Xtion, libfreenect2's OpenNI2 driver for Kinect v2) and
// what is missing here for one it cannot open, whether this user may open them, the udev rule to
// install when not, and (with --openni) what OpenNI2's drivers enumerate.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "ropetrack/driver/backends.hpp"
#if ROPETRACK_WITH_FREENECT
#include "ropetrack/driver/freenect_source.hpp"
#endif
#if ROPETRACK_WITH_OPENNI2
#include "ropetrack/driver/openni_source.hpp"
#endif
#include "ropetrack/driver/usb_watcher.hpp"
#include "command.hpp"

namespace ropetrack::commands {
using ropetrack::driver::Backend;
using ropetrack::driver::camera_backends;
using ropetrack::driver::camera_path;
using ropetrack::driver::CameraPath;
using ropetrack::driver::missing_backend;
using ropetrack::driver::supported_usb_cameras;
using ropetrack::driver::udev_rules_text;
using ropetrack::driver::UsbCamera;
using ropetrack::driver::UsbCameraModel;
using ropetrack::driver::UsbWatcher;
#if ROPETRACK_WITH_FREENECT
using ropetrack::driver::list_freenect_devices;
#endif
#if ROPETRACK_WITH_OPENNI2
using ropetrack::driver::list_openni_devices;
using ropetrack::driver::openni2_library_dir;
#endif

namespace {

struct DevicesArgs {
  bool openni = false;
  bool rules = false;
  std::string group = "plugdev";
};

void print_udev_hint(const std::string& group) {
  std::cout << "\nTo let group '" << group << "' open these cameras, install this udev rule "
            << "(also shipped as systemd/udev/50-ropetrack-cameras.rules; its name must sort before "
            << "Debian's 60-libopenni2-0.rules and 60-libfreenect0.5.rules):\n\n"
            << udev_rules_text(group) << "\n"
            << "  sudo install -m 644 50-ropetrack-cameras.rules /etc/udev/rules.d/\n"
            << "  sudo udevadm control --reload-rules && sudo udevadm trigger\n"
            << "  sudo usermod -aG " << group << " $USER   # then log in again; re-plug the camera\n";
}

std::string ids_of(uint16_t vendor_id, uint16_t product_id) {
  char ids[16];
  std::snprintf(ids, sizeof(ids), "%04x:%04x", vendor_id, product_id);
  return ids;
}

/// "source X, served by Y" and, when something is missing, what.
void print_path(const UsbCameraModel& model, const std::string& library_dir, const std::string& indent) {
  CameraPath path = camera_path(model, library_dir);
  if (const std::string missing = missing_backend(path.source); !missing.empty()) path.missing = missing;
  std::cout << indent << "source: " << path.source << "  (served by " << path.served_by << ")\n";
  if (!path.missing.empty())
    std::cout << indent << "MISSING: " << path.missing << "; --source " << path.source << " cannot open it\n";
}

int run_devices(const DevicesArgs& args) {
  if (args.rules) {
    std::cout << udev_rules_text(args.group);
    return 0;
  }
  std::vector<UsbCamera> cameras;
  std::string usb_problem;
  try {
    UsbWatcher watcher;
    cameras = watcher.list();
  } catch (const std::exception& e) {
    usb_problem = e.what();
  }
#if ROPETRACK_WITH_OPENNI2
  const std::string library_dir = openni2_library_dir();
#else
  const std::string library_dir;
#endif
  // The back ends of this build, first: a camera served by one it lacks cannot be opened.
  for (const Backend& b : camera_backends()) {
    std::cout << b.name << " (" << b.sources
              << "): " << (b.built ? "in this build" : std::string("NOT in this build (") + b.option + "=OFF)") << "\n";
  }
  if (!usb_problem.empty()) std::cout << "USB: cannot enumerate here (" << usb_problem << ")\n";
  if (cameras.empty()) {
    std::cout << "No supported camera is attached. Supported, and the path that serves each here:\n";
    for (const auto& model : supported_usb_cameras()) {
      std::cout << "  " << ids_of(model.vendor_id, model.product_id) << "  " << model.name << "\n";
      print_path(model, library_dir, "      ");
    }
  } else {
    bool any_denied = false;
    std::cout << "Supported cameras on USB:\n";
    bool any_kinect1 = false;
    for (const auto& camera : cameras) {
      std::cout << "  " << ids_of(camera.model.vendor_id, camera.model.product_id) << "  " << camera.model.name << "\n"
                << "      bus " << camera.bus << " port " << (camera.port_path.empty() ? "?" : camera.port_path) << " ("
                << camera.device_node << ")"
                << "  serial " << (camera.serial.empty() ? "(unreadable)" : camera.serial) << "\n"
                << "      access: " << (camera.can_open ? "ok" : "NO - " + camera.access_error) << "\n";
      print_path(camera.model, library_dir, "      ");
      any_denied |= !camera.can_open;
      any_kinect1 |= std::string(camera.model.source) == "freenect";
    }
    if (any_kinect1 && ROPETRACK_WITH_FREENECT) {
#if ROPETRACK_WITH_FREENECT
      try {
        for (const auto& d : list_freenect_devices())
          std::cout << "libfreenect: Kinect #" << d.index << " serial "
                    << (d.serial.empty() ? "(unreadable)" : d.serial)
                    << "  -> --source freenect:" << (d.serial.empty() ? std::to_string(d.index) : d.serial) << "\n";
      } catch (const std::exception& e) {
        std::cout << "libfreenect: " << e.what() << "\n";
      }
#endif
    }
    if (any_denied) print_udev_hint(args.group);
  }
  if (args.openni && !ROPETRACK_WITH_OPENNI2) std::cout << "OpenNI2: " << missing_backend("openni") << "\n";
#if ROPETRACK_WITH_OPENNI2
  if (args.openni) {
    try {
      const auto devices = list_openni_devices();
      if (devices.empty()) std::cout << "OpenNI2: no device enumerated by the installed drivers.\n";
      for (const auto& d : devices) {
        char ids[16];
        std::snprintf(ids, sizeof(ids), "%04x:%04x", d.usb_vendor_id, d.usb_product_id);
        std::cout << "OpenNI2: " << d.uri << "  " << d.vendor << " " << d.name << " (" << ids << ")"
                  << "  -> --source openni:" << d.uri << "\n";
      }
    } catch (const std::exception& e) {
      std::cout << "OpenNI2: " << e.what() << "\n";
    }
  }
#endif
  return 0;
}

const CommandRegistration registration{
    "devices", "supported RGB-D cameras on USB, permissions and udev hints", [](CLI::App& sub) {
      auto args = std::make_shared<DevicesArgs>();
      sub.add_flag("--openni", args->openni, "also list the devices OpenNI2's drivers enumerate");
      sub.add_flag("--udev-rules", args->rules, "print the udev rules for every supported camera and exit");
      sub.add_option("--group", args->group, "group the udev rule grants access to");
      return [args] { return run_devices(*args); };
    }};

}  // namespace
}  // namespace ropetrack::commands
