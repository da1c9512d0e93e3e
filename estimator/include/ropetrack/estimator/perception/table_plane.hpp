#pragma once
// The table plane from the background depth (RANSAC, then a least-squares refit on the inliers),
// and the world frame it defines: z up (towards the camera), table at z = 0.
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/params.hpp"

namespace ropetrack::perception {

struct TablePlaneOptions {
  int pixel_step = 8;  ///< use every n-th pixel in x and y
  int iterations = 200;  ///< RANSAC hypotheses
  double inlier_distance = 0.01;  ///< m
  double min_inlier_fraction = 0.3;  ///< of the sampled valid pixels
  int seed = 7;  ///< RANSAC's random seed (deterministic)

  template <class V>
  void visit(V& v) {
    v("pixel_step", pixel_step, "sample every n-th background pixel in x and y", 1, 64);
    v("iterations", iterations, "RANSAC hypotheses", 1, 100000);
    v("inlier_distance", inlier_distance, "RANSAC inlier distance to the plane, m", 1e-4, 0.5);
    v("min_inlier_fraction", min_inlier_fraction, "fraction of sampled pixels that must lie on the table", 0.01, 1.0);
    v("seed", seed, "random seed of RANSAC", 0, 2147483647);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

struct TablePlane {
  bool valid = false;
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();  ///< n·p + d = 0, ‖n‖ = 1, n towards the camera (d > 0)
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
  double inlier_fraction = 0.0;
  double rms_distance = 0.0;  ///< m, of the inliers
  std::string message;  ///< why it is invalid
};

TablePlane estimate_table_plane(const cv::Mat& depth_mm, const CameraIntrinsics& intrinsics,
                                const TablePlaneOptions& options);

/// World frame of a plane: z along the normal (towards the camera), origin where the optical axis
/// meets the plane (or the foot of the perpendicular if it does not), x along the camera's x axis
/// projected onto the plane.
Eigen::Isometry3d world_frame_from_plane(const Eigen::Vector4d& plane);

}  // namespace ropetrack::perception
