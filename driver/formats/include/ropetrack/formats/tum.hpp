#pragma once
// The TUM RGB-D folder's text files: the index files (rgb.txt, depth.txt) and camera.yaml in the
// ROS camera_info YAML format with an extra `depth_scale` (depth units per metre, default 5000 as
// in TUM). Read by the `tum:` source; the same camera_info YAML serves any camera's calibration.
#include <string>
#include <vector>

#include "ropetrack/estimator/frame.hpp"

namespace ropetrack::formats {

struct TumIndexEntry {
  double timestamp = 0;  ///< s
  std::string file;  ///< relative to the folder
};

/// The largest timestamp accepted, s (int64 µs hold 9.2e12 s; this leaves headroom for sums).
inline constexpr double kMaxTumTimestamp = 1e12;
/// Index files and camera.yaml larger than this are refused before they are read (a file that
/// never ends, e.g. a FIFO or /dev/zero, is read only this far), bytes.
inline constexpr long long kMaxTumTextBytes = 64LL << 20;

/// Parses rgb.txt / depth.txt text: "timestamp path" per line, '#' comments. Throws
/// std::runtime_error naming `name`, the line and the fault.
std::vector<TumIndexEntry> parse_tum_index(const std::string& text, const std::string& name);

/// depth_scale's range, units per metre: from 1 (a unit is a metre) to 1e5 (10 µm); beyond it a
/// 16-bit depth image holds nothing a camera sees (a typo such as 1e30 left every frame empty).
inline constexpr double kMinDepthScale = 1.0, kMaxDepthScale = 1e5;

struct TumCamera {
  CameraIntrinsics intrinsics;
  double depth_scale = 5000.0;  ///< depth PNG units per metre
  /// Values read but not used, said once: non-zero distortion coefficients or skew (ropetrack
  /// takes the images as rectified, the pinhole model without skew).
  std::vector<std::string> warnings;
};
/// Parses camera.yaml (ROS camera_info YAML + depth_scale). Throws std::runtime_error naming
/// `name` and the key.
TumCamera parse_tum_camera_yaml(const std::string& text, const std::string& name);

}  // namespace ropetrack::formats
