#pragma once
// Shared helpers of the simulation tests: S-shaped rope targets and a camera above the table.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace ropetrack::simulation::test {

/// A planar rope on the table (world z = height) whose heading is θ(s) = amplitude·sin(2πs/length):
/// an S for amplitude ~0.8 rad, straight for 0. Segments are exactly `link_length`; centred on the
/// origin, then shifted by `offset`.
inline Eigen::MatrixX3d s_curve(int num_links, double link_length, double amplitude, double height,
                                const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  Eigen::MatrixX3d nodes(num_links + 1, 3);
  Eigen::Vector3d p(0, 0, height);
  nodes.row(0) = p.transpose();
  for (int k = 0; k < num_links; ++k) {
    const double s = (k + 0.5) / num_links;
    const double heading = amplitude * std::sin(2 * M_PI * s);
    p += link_length * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
    nodes.row(k + 1) = p.transpose();
  }
  Eigen::RowVector3d centre = nodes.colwise().mean();
  centre(2) = 0;
  return (nodes.rowwise() - centre).rowwise() + offset.transpose();
}

/// A camera 0.7 m above the table looking down at 30° from the vertical (optical frame: x right,
/// y down, z forward).
inline Eigen::Isometry3d world_from_camera() {
  Eigen::Matrix3d looking_down;
  looking_down << 1, 0, 0,  //
      0, -1, 0,  //
      0, 0, -1;  // camera z → world −z
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(-0.5236, Eigen::Vector3d::UnitX()).toRotationMatrix() * looking_down;
  T.translation() = Eigen::Vector3d(0.05, -0.4, 0.7);
  return T;
}

inline Eigen::MatrixX3d to_camera(const Eigen::Isometry3d& world_from_camera, const Eigen::MatrixX3d& world) {
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  return (world * camera_from_world.linear().transpose()).rowwise() + camera_from_world.translation().transpose();
}

inline double mean_node_error(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return (a - b).rowwise().norm().mean();
}

}  // namespace ropetrack::simulation::test
