// The camera id table, the udev rules shipped in systemd/udev/, and libusb enumeration here.
#include <catch2/catch.hpp>

#include <fstream>
#include <regex>
#include <sstream>

#include "ropetrack/driver/usb_watcher.hpp"

using ropetrack::driver::camera_path;
using ropetrack::driver::CameraPath;
using ropetrack::driver::find_usb_camera_model;
using ropetrack::driver::kinect_companion_devices;
using ropetrack::driver::supported_usb_cameras;
using ropetrack::driver::udev_rules_text;
using ropetrack::driver::UsbCamera;
using ropetrack::driver::UsbCameraModel;
using ropetrack::driver::UsbWatcher;

using namespace ropetrack;

TEST_CASE("the USB id table knows the supported cameras and nothing else", "[driver]") {
  struct Expected {
    uint16_t vid, pid;
    const char* name_part;
  };
  const Expected expected[] = {{0x045e, 0x02ae, "Kinect v1"},  {0x045e, 0x02bf, "Kinect v1"},
                               {0x045e, 0x02c4, "Kinect v2"},  {0x045e, 0x02d8, "Kinect v2"},
                               {0x1d27, 0x0600, "PrimeSense"}, {0x1d27, 0x0601, "Xtion"},
                               {0x1d27, 0x0609, "PrimeSense"}};
  for (const auto& e : expected) {
    const UsbCameraModel* model = find_usb_camera_model(e.vid, e.pid);
    REQUIRE(model != nullptr);
    CHECK(std::string(model->name).find(e.name_part) != std::string::npos);
    CHECK(std::string(model->openni_driver).size() > 0);
  }
  CHECK(find_usb_camera_model(0x045e, 0x02b0) == nullptr);  // Kinect v1 motor, not a camera
  CHECK(find_usb_camera_model(0x045e, 0x02ad) == nullptr);  // Kinect v1 audio
  CHECK(find_usb_camera_model(0x1d6b, 0x0002) == nullptr);  // a root hub
  CHECK(supported_usb_cameras().size() == std::size(expected));
  // Kinect v2 needs libfreenect2's OpenNI2 driver, PrimeSense the stock PS1080 driver.
  CHECK(std::string(find_usb_camera_model(0x045e, 0x02d8)->openni_driver).find("libfreenect2") != std::string::npos);
  CHECK(std::string(find_usb_camera_model(0x1d27, 0x0601)->openni_driver).find("PS1080") != std::string::npos);
  // The path serving each: libfreenect for Kinect v1, OpenNI2 for the others.
  CHECK(std::string(find_usb_camera_model(0x045e, 0x02ae)->source) == "freenect");
  CHECK(std::string(find_usb_camera_model(0x045e, 0x02bf)->source) == "freenect");
  CHECK(std::string(find_usb_camera_model(0x045e, 0x02c4)->source) == "openni");
  CHECK(std::string(find_usb_camera_model(0x1d27, 0x0600)->source) == "openni");
}

TEST_CASE("camera_path says what serves a camera and what is missing for it", "[driver]") {
  const std::string none = "/nonexistent-lib-dir";
  // Kinect v1: libfreenect is linked in, nothing to look for.
  const CameraPath k1 = camera_path(*find_usb_camera_model(0x045e, 0x02ae), none);
  CHECK(k1.source == "freenect");
  CHECK(k1.served_by.find("libfreenect") != std::string::npos);
  CHECK(k1.missing.empty());
  // Kinect v2 needs libfreenect2's OpenNI2 driver; PrimeSense OpenNI2's PS1080 driver.
  const CameraPath k2 = camera_path(*find_usb_camera_model(0x045e, 0x02d8), none);
  CHECK(k2.source == "openni");
  CHECK(k2.missing == none + "/OpenNI2/Drivers/libfreenect2-openni2.so.0 is not installed");
  const CameraPath ps = camera_path(*find_usb_camera_model(0x1d27, 0x0601), none);
  CHECK(ps.missing.find("libPS1080.so.0") != std::string::npos);
  // Debian's libopenni2-0 ships the PS1080 driver (scripts/setup.sh installs it).
  CHECK(camera_path(*find_usb_camera_model(0x1d27, 0x0601), "/usr/lib/x86_64-linux-gnu").missing.empty());
}

TEST_CASE("the shipped udev rules cover every camera with group access, never world-writable", "[driver]") {
  const std::string path = std::string(ROPETRACK_SOURCE_DIR) + "/systemd/udev/50-ropetrack-cameras.rules";
  std::ifstream in(path);
  REQUIRE(in.good());
  std::stringstream text;
  text << in.rdbuf();
  // The file is what the code generates (and what `ropetrack devices` prints), with final assignments.
  // MODE and GROUP are final assignments (:=): Debian's 60-libopenni2-0.rules sets MODE:="0666"
  // for the same ids, and a plain `=` in our earlier-sorting file would be overridden by it.
  CHECK(text.str() == udev_rules_text("plugdev"));
  for (const auto& model : supported_usb_cameras()) {
    char ids[96];
    std::snprintf(ids, sizeof(ids), "ATTR{idVendor}==\"%04x\", ATTR{idProduct}==\"%04x\"", model.vendor_id,
                  model.product_id);
    CHECK(text.str().find(ids) != std::string::npos);
  }
  const std::regex mode_re("MODE:=\"0?([0-7])([0-7])([0-7])\"");
  int modes = 0;
  const std::string all = text.str();
  for (auto it = std::sregex_iterator(all.begin(), all.end(), mode_re); it != std::sregex_iterator(); ++it) {
    ++modes;
    const int other = std::stoi((*it)[3].str());
    CHECK((other & 2) == 0);  // no write bit for others
  }
  CHECK(modes == static_cast<int>(supported_usb_cameras().size() + kinect_companion_devices().size()));
  // The Kinect v1's motor and audio devices (045e:02b0 / 02ad; Kinect for Windows 02c2 / 02be).
  for (const char* ids : {"ATTR{idProduct}==\"02b0\"", "ATTR{idProduct}==\"02ad\"", "ATTR{idProduct}==\"02c2\"",
                          "ATTR{idProduct}==\"02be\""})
    CHECK(all.find(ids) != std::string::npos);
  CHECK(all.find("GROUP:=\"plugdev\"") != std::string::npos);
  // No plain (overridable) MODE or GROUP assignment anywhere.
  CHECK(!std::regex_search(all, std::regex("(^|[^:])\\b(MODE|GROUP)=\"")));
}

TEST_CASE("libusb enumeration runs here and finds no camera (or says why it cannot look)", "[driver]") {
  try {
    UsbWatcher watcher;
    const auto cameras = watcher.list();
    for (const auto& camera : cameras)
      CHECK(find_usb_camera_model(camera.model.vendor_id, camera.model.product_id) != nullptr);
    // Monitoring starts and stops cleanly whichever way libusb offers (hot-plug or polling).
    watcher.start([](const UsbCamera&, bool) {}, 50);
    watcher.stop();
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("libusb") != std::string::npos);
  }
}
