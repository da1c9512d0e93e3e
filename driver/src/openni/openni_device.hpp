#pragma once
// Internal: OpenNI2 plumbing shared by OpenNiSource and record_oni (opening by URI or serial,
// choosing video modes, turning on registration / sync, mirroring off).
#include <string>

#include <OpenNI.h>

#include "ropetrack/driver/frame_source.hpp"

namespace ropetrack::driver::openni_detail {

/// openni::OpenNI::initialize() / shutdown() pair (OpenNI counts them). Throws SourceError(kFatal)
/// with OpenNI's extended error when no driver could be loaded. The driver modules OpenNI loaded
/// stay loaded after shutdown (RTLD_NODELETE; why in the .cpp), so a new Runtime reuses them.
class Runtime {
 public:
  Runtime();
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;
};

std::string extended_error();
/// ": TEXT" or "" for an empty TEXT (OpenNI often leaves its extended error empty).
inline std::string detail(const std::string& text) { return text.empty() ? "" : ": " + text; }

/// Opens the first device ("") or the one whose URI or serial number is `spec`. Throws
/// SourceError(kRecoverable) naming `spec` and listing the devices seen.
void open_device(openni::Device& device, const std::string& spec, const std::string& source_uri);

/// The device's serial number, or "" when it does not answer.
std::string serial_of(openni::Device& device);

/// Creates `stream` for `sensor` with the mode width x height @ fps (depth: 1 mm or 100 µm units;
/// colour: RGB888). Throws SourceError(kFatal) naming the mode and listing the supported ones.
void create_stream(openni::Device& device, openni::VideoStream& stream, openni::SensorType sensor, int width,
                   int height, int fps, const std::string& source_uri);

/// Mirroring off where the stream has the property (files do not).
void mirroring_off(openni::VideoStream& stream);

/// Depth-to-colour registration on if the device supports it; returns whether it is on.
bool try_hardware_registration(openni::Device& device);

}  // namespace ropetrack::driver::openni_detail
