#pragma once
// Recording a live OpenNI2 device to `.oni` through openni::Recorder (lossless by default: depth
// with OpenNI's 16z table codec, colour uncompressed), and inspecting `.oni` files.
#include <cstdint>
#include <functional>
#include <string>

namespace ropetrack::driver {

struct OniRecordOptions {
  int width = 640;
  int height = 480;
  int fps = 30;
  int64_t max_frames = 0;  ///< stop after this many depth frames (0: no limit)
  double max_duration = 0;  ///< stop after this long, s (0: no limit)
  bool lossy_color = false;  ///< JPEG colour (smaller files, not bit-exact)
};

/// Frame counts of a `.oni` file, per stream.
struct OniFileInfo {
  int64_t depth_frames = 0;
  int64_t color_frames = 0;
  int width = 0;
  int height = 0;
};

/// Opens `device` ("" = first, URI or serial; as OpenNiSource) with the same configuration as the
/// live source (modes, registration, mirroring off), records until max_frames / max_duration /
/// `stop_requested()` returns true, then finalises the file and returns what it holds. Throws
/// SourceError (device, mode) or std::runtime_error (the output file) naming the thing.
OniFileInfo record_oni(const std::string& device, const std::string& path, const OniRecordOptions& options,
                       const std::function<bool()>& stop_requested = {});

/// Throws SourceError(kFatal) naming the path when it is not a playable `.oni` file.
OniFileInfo inspect_oni(const std::string& path);

}  // namespace ropetrack::driver
