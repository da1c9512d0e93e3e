#include "ropetrack/estimator/simulation/chain_ik.hpp"

#include <algorithm>
#include <cmath>

namespace ropetrack::simulation {
namespace {

// Joint rotation of the Cardan joint: yaw about the parent's z, then pitch about the new y.
Eigen::Matrix3d joint_rotation(double yaw, double pitch) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

// Rotation taking unit vector `from` onto unit vector `to` with the smallest angle.
Eigen::Matrix3d minimal_rotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

}  // namespace

std::vector<Eigen::Matrix3d> chain_link_orientations(const ChainConfiguration& q) {
  const int num_links = static_cast<int>(q.joint_angles.size() / 2) + 1;
  std::vector<Eigen::Matrix3d> orientations(static_cast<size_t>(num_links));
  orientations[0] = q.base_orientation.normalized().toRotationMatrix();
  for (int k = 1; k < num_links; ++k) {
    orientations[static_cast<size_t>(k)] = orientations[static_cast<size_t>(k - 1)] *
                                           joint_rotation(q.joint_angles(2 * (k - 1)), q.joint_angles(2 * (k - 1) + 1));
  }
  return orientations;
}

Eigen::MatrixX3d chain_nodes(const ChainConfiguration& q, double link_length) {
  const auto orientations = chain_link_orientations(q);
  const int num_links = static_cast<int>(orientations.size());
  Eigen::MatrixX3d nodes(num_links + 1, 3);
  Eigen::Vector3d node = q.base_position - 0.5 * link_length * orientations[0].col(0);
  nodes.row(0) = node.transpose();
  for (int k = 0; k < num_links; ++k) {
    node += link_length * orientations[static_cast<size_t>(k)].col(0);
    nodes.row(k + 1) = node.transpose();
  }
  return nodes;
}

Eigen::VectorXd chain_difference(const ChainConfiguration& q_a, const ChainConfiguration& q_b) {
  const Eigen::Index num_joint_coords = q_a.joint_angles.size();
  Eigen::VectorXd delta(6 + num_joint_coords);
  const Eigen::AngleAxisd rotation(q_a.base_orientation.conjugate() * q_b.base_orientation);
  delta.head<3>() = rotation.angle() * rotation.axis();
  delta.segment<3>(3) = q_b.base_position - q_a.base_position;
  delta.tail(num_joint_coords) = q_b.joint_angles - q_a.joint_angles;
  return delta;
}

ChainIK::ChainIK(int num_links, double link_length, double max_joint_angle)
    : num_links_(num_links), link_length_(link_length), max_joint_angle_(max_joint_angle) {}

ChainIkResult ChainIK::solve(const Eigen::MatrixX3d& target_nodes_world,
                             const Eigen::Quaterniond& reference_base_orientation) const {
  ChainIkResult result;
  const int n = num_links_;
  const Eigen::Matrix3d reference = reference_base_orientation.normalized().toRotationMatrix();

  // Link directions of the target polyline.
  std::vector<Eigen::Vector3d> directions(static_cast<size_t>(n));
  Eigen::Vector3d previous = reference.col(0);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d segment = (target_nodes_world.row(k + 1) - target_nodes_world.row(k)).transpose();
    const double length = segment.norm();
    directions[static_cast<size_t>(k)] = length > 1e-9 ? Eigen::Vector3d(segment / length) : previous;
    previous = directions[static_cast<size_t>(k)];
  }

  // Base orientation: x along d_0, z from the table normal (see the header for why).
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d& d0 = directions[0];
  Eigen::Matrix3d base;
  if (std::abs(d0.dot(up)) < 0.95) {
    const Eigen::Vector3d z = (up - up.dot(d0) * d0).normalized();
    base.col(0) = d0;
    base.col(1) = z.cross(d0);
    base.col(2) = z;
  } else {
    base = minimal_rotation(reference.col(0), d0) * reference;
    result.base_roll_from_reference = true;
  }

  // Joint angles reproducing each next direction in the parent frame: Rz(a) Ry(b) x =
  // (cos a cos b, sin a cos b, −sin b).
  ChainConfiguration& q = result.q;
  q.joint_angles.resize(2 * (n - 1));
  Eigen::Matrix3d orientation = base;
  std::vector<Eigen::Vector3d> chain_directions(static_cast<size_t>(n));
  chain_directions[0] = base.col(0);
  for (int k = 1; k < n; ++k) {
    const Eigen::Vector3d local = orientation.transpose() * directions[static_cast<size_t>(k)];
    double yaw = std::atan2(local.y(), local.x());
    double pitch = std::atan2(-local.z(), std::hypot(local.x(), local.y()));
    if (std::abs(yaw) > max_joint_angle_ || std::abs(pitch) > max_joint_angle_) {
      yaw = std::clamp(yaw, -max_joint_angle_, max_joint_angle_);
      pitch = std::clamp(pitch, -max_joint_angle_, max_joint_angle_);
      ++result.clamped_joints;
    }
    q.joint_angles(2 * (k - 1)) = yaw;
    q.joint_angles(2 * (k - 1) + 1) = pitch;
    orientation = orientation * joint_rotation(yaw, pitch);
    chain_directions[static_cast<size_t>(k)] = orientation.col(0);
  }

  // Least-squares base position for the fixed directions.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // Σ_{j<k} L d_j
  Eigen::Vector3d start_sum = Eigen::Vector3d::Zero();
  for (int k = 0; k <= n; ++k) {
    start_sum += target_nodes_world.row(k).transpose() - offset;
    if (k < n) offset += link_length_ * chain_directions[static_cast<size_t>(k)];
  }
  const Eigen::Vector3d start = start_sum / static_cast<double>(n + 1);
  q.base_orientation = Eigen::Quaterniond(base).normalized();
  q.base_position = start + 0.5 * link_length_ * chain_directions[0];
  result.nodes = chain_nodes(q, link_length_);
  result.rms_residual = std::sqrt((result.nodes - target_nodes_world).rowwise().squaredNorm().mean());
  return result;
}

}  // namespace ropetrack::simulation
