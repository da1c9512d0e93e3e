#pragma once
// Kinematics of the simulated rope (paper III.C): a chain of `num_links` rigid capsules of equal
// length, link 0 is the free-floating base, consecutive links are joined by a 2-DOF joint without
// twist (two revolute joints: yaw about the parent link's z axis, then pitch about the rotated y
// axis — a Cardan joint). Each link's axis is its local x axis.
//
// Frames: everything here is in the *world* frame of the table (z up, table surface at z = 0).
// Nodes are the N+1 link end points of N links (node 0 = start of link 0, node N = end of the last
// link), so a 50-link rope has 51 nodes.
//
// Generalised coordinates q = (base pose, joint angles) are `ChainConfiguration`; generalised
// velocities/accelerations are flat vectors of size 6 + 2(N-1) in the layout of Bullet's
// inverse-dynamics `MultiBodyTree` for a floating base: [base angular velocity in the base (link 0)
// frame (3), base centre linear velocity in world (3), joint rates (2 per joint, yaw then pitch)].
//
// No Bullet types here: this header is usable without the Bullet include paths.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace ropetrack::simulation {

/// Generalised coordinates of the capsule chain.
struct ChainConfiguration {
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  ///< centre of link 0, m
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();  ///< world_from_link0
  Eigen::VectorXd joint_angles;  ///< 2(N-1): per joint (yaw, pitch), rad
};

/// Number of generalised velocity coordinates of an N-link chain (6 + 2(N-1)).
inline int chain_num_dofs(int num_links) { return 6 + 2 * (num_links - 1); }

/// World orientation of every link (size N), from the base orientation and the joint angles.
std::vector<Eigen::Matrix3d> chain_link_orientations(const ChainConfiguration& q);

/// Forward kinematics: the N+1 nodes (world, m) of configuration `q` with links of `link_length`.
Eigen::MatrixX3d chain_nodes(const ChainConfiguration& q, double link_length);

/// Difference q_b ⊖ q_a as a generalised velocity-layout vector (base rotation as the rotation
/// vector of R_aᵀ R_b in the base frame, base translation in world, joint angle differences);
/// divided by dt it is the finite-difference generalised velocity.
Eigen::VectorXd chain_difference(const ChainConfiguration& q_a, const ChainConfiguration& q_b);

/// Result of fitting the chain to target nodes.
struct ChainIkResult {
  ChainConfiguration q;  ///< desired generalised coordinates q_d
  Eigen::MatrixX3d nodes;  ///< FK(q_d): nodes with exactly the chain's link length
  double rms_residual = 0;  ///< RMS distance between `nodes` and the targets
  int clamped_joints = 0;  ///< joints whose bend exceeded the limit and were clamped
  bool base_roll_from_reference = false;  ///< link 0 near vertical: roll taken from the reference
};

/// ChainIK: target nodes (world) → q_d consistent with the fixed link length.
///
/// Method (O(N), no iterations): link directions are the normalised target segment directions
/// d_k = (x_{k+1} − x_k)/|…| (a degenerate segment keeps the previous direction); the joint angles
/// reproduce those directions exactly (clamped to ±max_joint_angle); with the directions fixed, the
/// chain's nodes are p_k = p_0 + Σ_{j<k} L d_j and the base position is the least-squares optimum
/// p_0 = mean_k(x_k − Σ_{j<k} L d_j), which spreads any length mismatch of the targets (frozen or
/// stretched parts) over the whole rope instead of piling it up at the far end.
///
/// Base roll (rotation of link 0 about its own axis) is invisible in the nodes. It is fixed by the
/// table: link 0's z axis is the world up direction made orthogonal to the link axis, so a rope
/// lying flat has all link frames z-up, yaw = in-plane bend, pitch = out-of-plane bend. When link 0
/// is within ~18° of vertical the roll is taken from `reference_base_orientation` instead (minimal
/// rotation of its axis onto d_0).
class ChainIK {
 public:
  ChainIK(int num_links, double link_length, double max_joint_angle);
  /// `target_nodes_world`: N+1 finite rows.
  ChainIkResult solve(const Eigen::MatrixX3d& target_nodes_world,
                      const Eigen::Quaterniond& reference_base_orientation) const;
  int num_links() const { return num_links_; }
  double link_length() const { return link_length_; }

 private:
  int num_links_;
  double link_length_;
  double max_joint_angle_;
};

}  // namespace ropetrack::simulation
