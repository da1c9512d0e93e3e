#pragma once
// Back-projection of the recovered pixels and voxel-grid downsampling to a bounded cloud size.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/params.hpp"

namespace ropetrack::perception {

struct DownsampleOptions {
  double voxel_size = 0.005;  ///< m
  int max_points = 1500;  ///< the voxel grows (steps of at least ×1.25) until the cloud fits

  template <class V>
  void visit(V& v) {
    v("voxel_size", voxel_size, "voxel edge of the downsampling grid, m", 1e-4, 0.1);
    v("max_points", max_points, "upper bound on the downsampled cloud size", 10, 100000);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// A cloud in the camera optical frame (metres), with the origin of each point.
struct LabeledCloud {
  Eigen::MatrixX3d points;  ///< n × 3
  std::vector<uint8_t> recovered;  ///< 1: every pixel in the voxel came from history
  int size() const { return static_cast<int>(points.rows()); }
  int recovered_count() const;
};

/// Back-projects every labelled pixel (PixelSource != none) of `labels`/`depth_mm` and averages
/// them per voxel. Deterministic: voxels come out in the order of their grid keys.
class VoxelDownsampler {
 public:
  /// Pixels kept per output point at most before voxelising (docs/performance.md, worst case).
  static constexpr size_t kMaxEntriesPerPoint = 32;

  explicit VoxelDownsampler(const DownsampleOptions& options) : options_(options) {}
  void run(const cv::Mat& labels, const cv::Mat& depth_mm, const CameraIntrinsics& intrinsics, LabeledCloud& out);
  /// The voxel size used by the last run (grown if the cloud had to be bounded).
  double last_voxel_size() const { return last_voxel_; }

 private:
  struct Entry {
    int64_t key;
    float x, y, z;
    uint8_t recovered;
  };
  DownsampleOptions options_;
  std::vector<Entry> entries_;  // reused between frames
  double last_voxel_ = 0;
};

}  // namespace ropetrack::perception
