#include "openni_device.hpp"

#include <dlfcn.h>
#include <link.h>

#include <cstring>
#include <mutex>
#include <sstream>
#include <vector>

namespace ropetrack::driver::openni_detail {

namespace {
std::mutex& runtime_mutex() {
  static std::mutex mutex;
  return mutex;
}

const char* format_name(openni::PixelFormat format) {
  switch (format) {
    case openni::PIXEL_FORMAT_DEPTH_1_MM: return "depth 1 mm";
    case openni::PIXEL_FORMAT_DEPTH_100_UM: return "depth 100 um";
    case openni::PIXEL_FORMAT_SHIFT_9_2: return "shift 9.2";
    case openni::PIXEL_FORMAT_SHIFT_9_3: return "shift 9.3";
    case openni::PIXEL_FORMAT_RGB888: return "RGB888";
    case openni::PIXEL_FORMAT_YUV422: return "YUV422";
    case openni::PIXEL_FORMAT_GRAY8: return "gray8";
    case openni::PIXEL_FORMAT_GRAY16: return "gray16";
    case openni::PIXEL_FORMAT_JPEG: return "JPEG";
    default: return "other";
  }
}
// OpenNI2 dlopen()s every driver in its driver folder at initialize() and dlclose()s them at
// shutdown(). OpenNI2's own file driver (libOniFile) allocates in its static initialisers and never
// frees that memory, so each initialise/shutdown cycle leaked it: 9.3 kB per attempt of a daemon
// retrying an absent camera (800 MB a day at the default 1 s retry), and LeakSanitizer's report
// at exit. Marking the loaded drivers RTLD_NODELETE keeps them mapped until the process exits:
// their static initialisers run once, and what they allocated stays reachable from their globals.
int collect_driver_module(dl_phdr_info* info, size_t, void* data) {
  if (info->dlpi_name != nullptr && std::strstr(info->dlpi_name, "/OpenNI2/Drivers/") != nullptr)
    static_cast<std::vector<std::string>*>(data)->emplace_back(info->dlpi_name);
  return 0;
}

void pin_loaded_drivers() {
  std::vector<std::string> modules;
  dl_iterate_phdr(collect_driver_module, &modules);
  for (const auto& path : modules) {
    // RTLD_NOLOAD: only promote a module that is already loaded; the flag stays after dlclose().
    if (void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE)) dlclose(handle);
  }
}
}  // namespace

std::string extended_error() {
  const char* text = openni::OpenNI::getExtendedError();
  std::string error = text != nullptr ? text : "";
  while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
  return error;
}

Runtime::Runtime() {
  std::lock_guard<std::mutex> lock(runtime_mutex());
  if (openni::OpenNI::initialize() != openni::STATUS_OK) {
    const std::string error = extended_error();
    openni::OpenNI::shutdown();  // OpenNI counted the failed call too
    throw SourceError(SourceError::Kind::kFatal, "OpenNI2 could not initialise (no driver loaded?): " + error);
  }
  pin_loaded_drivers();
}

Runtime::~Runtime() {
  std::lock_guard<std::mutex> lock(runtime_mutex());
  openni::OpenNI::shutdown();
}

std::string serial_of(openni::Device& device) {
  char serial[256] = {0};
  int size = sizeof(serial);
  if (device.getProperty(ONI_DEVICE_PROPERTY_SERIAL_NUMBER, serial, &size) != openni::STATUS_OK) return "";
  serial[sizeof(serial) - 1] = '\0';
  return serial;
}

void open_device(openni::Device& device, const std::string& spec, const std::string& source_uri) {
  openni::Array<openni::DeviceInfo> infos;
  openni::OpenNI::enumerateDevices(&infos);
  std::vector<std::string> uris;
  for (int i = 0; i < infos.getSize(); ++i) uris.push_back(infos[i].getUri());
  std::ostringstream seen;
  for (size_t i = 0; i < uris.size(); ++i) seen << (i ? ", " : "") << uris[i];
  const std::string seen_text = uris.empty() ? "none" : seen.str();

  if (spec.empty()) {
    if (uris.empty())
      throw SourceError(SourceError::Kind::kRecoverable,
                        "source '" + source_uri +
                            "': no OpenNI2 device attached (is the camera plugged in and its OpenNI2 driver "
                            "installed? `ropetrack devices` lists USB cameras)");
    if (device.open(openni::ANY_DEVICE) != openni::STATUS_OK)
      throw SourceError(SourceError::Kind::kRecoverable,
                        "source '" + source_uri + "': cannot open device " + uris.front() + ": " + extended_error());
    return;
  }
  for (const auto& uri : uris) {
    if (uri != spec) continue;
    if (device.open(uri.c_str()) != openni::STATUS_OK)
      throw SourceError(SourceError::Kind::kRecoverable,
                        "source '" + source_uri + "': cannot open device " + uri + ": " + extended_error());
    return;
  }
  // Not a URI: look for the serial number (each device is opened briefly to ask it).
  for (const auto& uri : uris) {
    if (device.open(uri.c_str()) != openni::STATUS_OK) continue;
    if (serial_of(device) == spec) return;
    device.close();
  }
  throw SourceError(SourceError::Kind::kRecoverable, "source '" + source_uri +
                                                         "': no OpenNI2 device with URI or serial '" + spec +
                                                         "' (devices attached: " + seen_text + ")");
}

void create_stream(openni::Device& device, openni::VideoStream& stream, openni::SensorType sensor, int width,
                   int height, int fps, const std::string& source_uri) {
  const char* sensor_name = sensor == openni::SENSOR_DEPTH ? "depth" : "colour";
  const openni::SensorInfo* info = device.getSensorInfo(sensor);
  if (info == nullptr)
    throw SourceError(SourceError::Kind::kFatal,
                      "source '" + source_uri + "': the device has no " + sensor_name + " sensor");
  const auto& modes = info->getSupportedVideoModes();
  const std::vector<openni::PixelFormat> wanted =
      sensor == openni::SENSOR_DEPTH
          ? std::vector<openni::PixelFormat>{openni::PIXEL_FORMAT_DEPTH_1_MM, openni::PIXEL_FORMAT_DEPTH_100_UM}
          : std::vector<openni::PixelFormat>{openni::PIXEL_FORMAT_RGB888};
  const openni::VideoMode* chosen = nullptr;
  for (auto format : wanted) {
    for (int i = 0; i < modes.getSize() && chosen == nullptr; ++i)
      if (modes[i].getResolutionX() == width && modes[i].getResolutionY() == height && modes[i].getFps() == fps &&
          modes[i].getPixelFormat() == format)
        chosen = &modes[i];
    if (chosen != nullptr) break;
  }
  const std::string mode_text = std::to_string(width) + "x" + std::to_string(height) + "@" + std::to_string(fps);
  if (chosen == nullptr) {
    std::ostringstream supported;
    for (int i = 0; i < modes.getSize(); ++i)
      supported << (i ? ", " : "") << modes[i].getResolutionX() << "x" << modes[i].getResolutionY() << "@"
                << modes[i].getFps() << " " << format_name(modes[i].getPixelFormat());
    throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': unsupported " + sensor_name +
                                                     " video mode " + mode_text +
                                                     " (the device offers: " + supported.str() + ")");
  }
  if (stream.create(device, sensor) != openni::STATUS_OK)
    throw SourceError(SourceError::Kind::kRecoverable,
                      "source '" + source_uri + "': cannot create the " + sensor_name + " stream: " + extended_error());
  if (stream.setVideoMode(*chosen) != openni::STATUS_OK) {
    stream.destroy();
    throw SourceError(SourceError::Kind::kFatal, "source '" + source_uri + "': the device refused " + sensor_name +
                                                     " video mode " + mode_text + ": " + extended_error());
  }
}

void mirroring_off(openni::VideoStream& stream) {
  if (stream.isPropertySupported(openni::STREAM_PROPERTY_MIRRORING)) stream.setMirroringEnabled(false);
}

bool try_hardware_registration(openni::Device& device) {
  if (!device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) return false;
  return device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) == openni::STATUS_OK;
}

}  // namespace ropetrack::driver::openni_detail
