#pragma once
// RgbdFrame and camera intrinsics: the value every FrameSource delivers and the tracker consumes.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "ropetrack/estimator/grippers.hpp"

namespace ropetrack {

/// Pinhole intrinsics of the (registered) pixel grid. Distortion follows OpenCV's plumb_bob order
/// (k1, k2, p1, p2, k3); the estimator assumes the images are undistorted (sources undistort).
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};

  /// Finite, positive focal lengths, principal point inside the image, a sane size.
  bool is_valid(std::string* error = nullptr) const;

  /// Back-projects pixel (u, v) at depth z (metres) into the camera optical frame.
  Eigen::Vector3d back_project(double u, double v, double z) const { return {(u - cx) * z / fx, (v - cy) * z / fy, z}; }
  /// Projects a camera-frame point to pixel coordinates (no bounds check); z must be > 0.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy}; }
};

/// One registered colour + depth frame.
struct RgbdFrame {
  int64_t utime = 0;  ///< capture time, µs, host clock
  int64_t sequence = 0;  ///< frame counter of the source
  cv::Mat bgr;  ///< CV_8UC3, BGR
  cv::Mat depth_mm;  ///< CV_16UC1, millimetres, 0 = invalid; same grid as `bgr`
  CameraIntrinsics intrinsics;
  /// The robot's grippers at the capture time, camera optical frame (empty: none known). Sources
  /// with gripper input fill it (`tum:` from grippers.txt, docs/design.md "Grippers").
  std::vector<GripperState> grippers;

  /// Both images present, of the intrinsics' size and of the expected types.
  bool is_valid(std::string* error = nullptr) const;
};

}  // namespace ropetrack
