#pragma once
// Opens any source by URI (docs/design.md, "Sources"): openni[:URI-or-serial],
// freenect[:INDEX-or-SERIAL], oni:PATH, lcmlog:PATH, tum:DIR, synthetic:SCENE.
#include <memory>
#include <string>

#include "ropetrack/driver/frame_source.hpp"

namespace ropetrack::driver {

struct SourceOptions {
  bool realtime = false;  ///< offline sources: pace frames by their timestamps
  std::string lcm_channel = "ROPETRACK_FRAME";  ///< lcmlog: channel holding rgbd_frame_t
  int width = 640;  ///< openni: requested video mode
  int height = 480;
  int fps = 30;
  int read_timeout_ms = 2000;  ///< live sources: read() returns kTimeout after this
  /// openni, oni:, freenect: a ROS camera_info YAML (the tum: camera.yaml reader, camera_info.hpp)
  /// with the colour grid's intrinsics, of the stream's size. Empty: openni and oni: from the field
  /// of view (openni_source.hpp); freenect the device's registration data, a fakenect dump's
  /// camera_info.yaml, or the nominal Kinect v1 colour camera (freenect_source.hpp). Refused for the
  /// other sources, which carry their own intrinsics.
  std::string camera_info_path;
};

/// A source URI split once: `scheme` ("openni", "freenect", "oni", "lcmlog", "tum", "synthetic")
/// and the rest after the first ':' (a device, path or scene; empty for a bare "openni"). A bare
/// path without a known scheme is recognised by its extension: `.oni` is oni:PATH, `.lcmlog` (or
/// `.lcm`) lcmlog:PATH, and a folder holding rgb.txt tum:PATH; anything else keeps its unknown scheme.
struct SourceUri {
  std::string scheme;
  std::string rest;
  static SourceUri parse(const std::string& uri);
  bool is_live_camera() const { return scheme == "openni"; }
};

/// Throws SourceError (kFatal for a malformed URI, unknown scheme, missing file; kRecoverable
/// for a device that is absent or busy) with a message naming the URI.
std::unique_ptr<FrameSource> open_source(const std::string& uri, const SourceOptions& options = {});

}  // namespace ropetrack::driver
