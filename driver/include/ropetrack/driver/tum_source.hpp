#pragma once
// `tum:DIR`: a folder in the TUM RGB-D layout (rgb.txt, depth.txt, rgb/*.png, depth/*.png) plus
// camera.yaml in ROS camera_info YAML with an extra `depth_scale` (depth units per metre,
// default 5000 as in TUM). Colour and depth are paired by nearest timestamp (≤ 20 ms apart, as
// TUM's associate.py).
#include <string>
#include <vector>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/pacer.hpp"
#include "ropetrack/driver/source_factory.hpp"

namespace ropetrack {

struct TumIndexEntry {
  double timestamp = 0;   ///< s
  std::string file;       ///< relative to the folder
};

/// Parses rgb.txt / depth.txt text: "timestamp path" per line, '#' comments. Throws
/// std::runtime_error naming `name`, the line and the fault.
std::vector<TumIndexEntry> parse_tum_index(const std::string& text, const std::string& name);

struct TumCamera {
  CameraIntrinsics intrinsics;
  double depth_scale = 5000.0;   ///< depth PNG units per metre
};
/// Parses camera.yaml (ROS camera_info YAML + depth_scale). Throws std::runtime_error naming
/// `name` and the key.
TumCamera parse_tum_camera_yaml(const std::string& text, const std::string& name);

class TumSource : public FrameSource {
 public:
  /// Reads and checks the index files and camera.yaml; throws SourceError(kFatal) naming the path.
  TumSource(const std::string& dir, const SourceOptions& options);
  SourceStatus read(RgbdFrame& frame) override;
  bool is_live() const override { return false; }
  std::string uri() const override { return "tum:" + dir_; }
  size_t frame_count() const { return pairs_.size(); }
  const TumCamera& camera() const { return camera_; }
  /// Pairs skipped because an image was unreadable or of the wrong size/type.
  size_t skipped() const { return skipped_; }

 private:
  struct Pair {
    double timestamp;
    std::string rgb, depth;
  };
  std::string dir_;
  TumCamera camera_;
  std::vector<Pair> pairs_;
  size_t next_ = 0;
  size_t skipped_ = 0;
  Pacer pacer_;
};

}  // namespace ropetrack
