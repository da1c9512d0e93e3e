#pragma once
// `tum:DIR`: a folder in the TUM RGB-D layout (rgb.txt, depth.txt, rgb/*.png, depth/*.png) plus
// camera.yaml in ROS camera_info YAML with an extra `depth_scale` (depth units per metre,
// default 5000 as in TUM). Colour and depth are paired by nearest timestamp (≤ 20 ms apart, as
// TUM's associate.py). An optional grippers.txt (formats/gripper_file.hpp) gives each frame the
// robot's grippers at its time (RgbdFrame::grippers, from a GripperTimeline).
#include <string>
#include <vector>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/estimator/grippers.hpp"
#include "ropetrack/formats/tum.hpp"
#include "ropetrack/driver/pacer.hpp"
#include "ropetrack/driver/source_factory.hpp"

namespace ropetrack::driver {

class TumSource : public FrameSource {
 public:
  /// Reads and checks the index files and camera.yaml; throws SourceError(kFatal) naming the path.
  TumSource(const std::string& dir, const SourceOptions& options);
  SourceStatus read(RgbdFrame& frame) override;
  bool is_live() const override { return false; }
  std::string uri() const override { return "tum:" + dir_; }
  size_t frame_count() const { return pairs_.size(); }
  int64_t length() const override { return static_cast<int64_t>(pairs_.size()); }
  const formats::TumCamera& camera() const { return camera_; }
  /// Pairs skipped because an image was unreadable or of the wrong size/type. Each skip is also a
  /// source event naming the file and why (take_events()); the image headers are checked against
  /// camera.yaml before anything is decoded.
  size_t skipped() const { return skipped_; }
  std::vector<SourceEvent> take_events() override;

 private:
  struct Pair {
    double timestamp;
    std::string rgb, depth;
  };
  std::string dir_;
  formats::TumCamera camera_;
  std::vector<Pair> pairs_;
  size_t next_ = 0;
  size_t skipped_ = 0;
  int last_size_[2][2] = {};  // width, height of the last colour [0] and depth [1] header read
  std::vector<SourceEvent> events_;
  GripperTimeline grippers_;  // from grippers.txt; empty without one
  /// Why the pair `p` cannot be used, from the headers alone ("" = decode it); sets `subject`.
  std::string check_headers(const Pair& p, std::string& subject);
  Pacer pacer_;
};

}  // namespace ropetrack::driver
