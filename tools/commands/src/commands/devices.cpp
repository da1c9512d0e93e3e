// `ropetrack devices`: supported RGB-D cameras on USB (libusb), whether this user may open them,
// the udev rule to install when not, and (with --openni) what OpenNI2's drivers enumerate.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "ropetrack/driver/openni_source.hpp"
#include "ropetrack/driver/usb_watcher.hpp"
#include "command.hpp"

namespace ropetrack::tools {
namespace {

struct DevicesArgs {
  bool openni = false;
  bool rules = false;
  std::string group = "plugdev";
};

void print_udev_hint(const std::string& group) {
  std::cout << "\nTo let group '" << group << "' open these cameras, install this udev rule "
            << "(also shipped as systemd/udev/60-ropetrack-cameras.rules):\n\n"
            << udev_rules_text(group) << "\n"
            << "  sudo install -m 644 60-ropetrack-cameras.rules /etc/udev/rules.d/\n"
            << "  sudo udevadm control --reload-rules && sudo udevadm trigger\n"
            << "  sudo usermod -aG " << group << " $USER   # then log in again; re-plug the camera\n";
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
  if (!usb_problem.empty()) std::cout << "USB: cannot enumerate here (" << usb_problem << ")\n";
  if (cameras.empty()) {
    std::cout << "No supported camera is attached (looked for:";
    for (const auto& model : supported_usb_cameras()) {
      char ids[16];
      std::snprintf(ids, sizeof(ids), "%04x:%04x", model.vendor_id, model.product_id);
      std::cout << " " << ids;
    }
    std::cout << ").\n";
  } else {
    bool any_denied = false;
    std::cout << "Supported cameras on USB:\n";
    for (const auto& camera : cameras) {
      char ids[16];
      std::snprintf(ids, sizeof(ids), "%04x:%04x", camera.model.vendor_id, camera.model.product_id);
      std::cout << "  " << ids << "  " << camera.model.name << "\n"
                << "      bus " << camera.bus << " port " << (camera.port_path.empty() ? "?" : camera.port_path)
                << " (" << camera.device_node << ")"
                << "  serial " << (camera.serial.empty() ? "(unreadable)" : camera.serial) << "\n"
                << "      access: " << (camera.can_open ? "ok" : "NO - " + camera.access_error) << "\n"
                << "      OpenNI2 driver: " << camera.model.openni_driver << "\n";
      any_denied |= !camera.can_open;
    }
    if (any_denied) print_udev_hint(args.group);
  }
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
}  // namespace ropetrack::tools
