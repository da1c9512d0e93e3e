#pragma once
// Calibration files of the sources: a ROS camera_info YAML (the reader of the `tum:` camera.yaml,
// ropetrack/formats/tum.hpp) loaded for a camera whose own intrinsics are only nominal (`openni`,
// `oni:`, `freenect`: SourceOptions::camera_info_path, `daemon.camera_info`, `--camera-info`), and
// the bounded reader of the sources' small text files.
#include <string>

#include "ropetrack/estimator/frame.hpp"

namespace ropetrack::driver {

/// The whole of a small text file (an index, camera.yaml, a camera_info YAML): a regular file of at
/// most kMaxTumTextBytes. Anything else (missing, a directory, a FIFO, a device, too large) throws
/// SourceError(kFatal) naming the path and the fault.
std::string read_source_text_file(const std::string& path);

/// Loads the camera_info YAML at `path`. Throws SourceError(kFatal) with the reader's message
/// naming the path and the key.
CameraIntrinsics load_camera_info(const std::string& path);

/// Checks a calibration against the stream it calibrates: its image size must be `width` x
/// `height`. `grid` names that stream, e.g. "the colour stream of oni:/data/a.oni". Throws
/// SourceError(kFatal) "PATH: image WxH, but GRID is WxH".
void check_camera_info_size(const CameraIntrinsics& k, const std::string& path, int width, int height,
                            const std::string& grid);

/// Both: loads `path` and checks it against the stream.
CameraIntrinsics load_camera_info(const std::string& path, int width, int height, const std::string& grid);

}  // namespace ropetrack::driver
