#pragma once
// Private to ropetrack_simulation: the Bullet side of RopeSim. One RAII owner for every Bullet
// object (world, solver, shapes, colliders, the btMultiBody) and for the inverse-dynamics tree
// (MultiBodyTree built from the very btMultiBody with btMultiBodyTreeCreator). No Bullet type
// appears in this header, so the rest of the library compiles without Bullet's headers.
#include <Eigen/Core>

#include <memory>

#include "ropetrack/estimator/simulation/chain_ik.hpp"

namespace ropetrack::simulation::detail {

struct BulletRopeParams {
  int num_links = 50;
  double link_length = 0.02;
  double radius = 0.005;
  double link_mass = 0.002;
  double gravity = 9.81;
  double friction = 0.5;
  bool table_enabled = true;
  double table_clearance = 0.0;  ///< m, see RopeSimOptions::table_clearance
  int solver_iterations = 10;
};

/// The simulated chain. Generalised velocities/forces use the layout of chain_ik.hpp:
/// [base angular (base frame) (3), base linear (world) (3), joint (2 per joint)].
class BulletRope {
 public:
  explicit BulletRope(const BulletRopeParams& params);
  ~BulletRope();
  BulletRope(const BulletRope&) = delete;
  BulletRope& operator=(const BulletRope&) = delete;

  int num_links() const;
  int num_dofs() const;
  double total_mass() const;

  /// Sets the Bullet state (and clears forces).
  void set_state(const ChainConfiguration& q, const Eigen::VectorXd& u);
  ChainConfiguration configuration() const;
  Eigen::VectorXd velocity() const;
  bool state_is_finite() const;

  /// Kinematics/dynamics from the inverse-dynamics tree at the *current* Bullet state (q, u):
  /// nodes and node velocities (world).
  void node_kinematics(Eigen::MatrixX3d* nodes, Eigen::MatrixX3d* velocities,
                       Eigen::VectorXd* link_spin_rates = nullptr);
  /// τ = M(q) du + c(q,u) u + g(q)  (one recursive Newton–Euler pass).
  void inverse_dynamics(const Eigen::VectorXd& du, Eigen::VectorXd* tau);
  /// M(q), joint-space mass matrix.
  void mass_matrix(Eigen::MatrixXd* mass);
  /// ∂(node positions)/∂u: (3(N+1)) × num_dofs, rows 3i..3i+2 are node i (world).
  /// `spin_jacobian` (optional): N × num_dofs, row k = ∂(spin rate of capsule k about its own
  /// axis)/∂u.
  void node_jacobian(Eigen::MatrixXd* jacobian, Eigen::MatrixXd* spin_jacobian = nullptr);

  /// Applies generalised forces τ (layout above) for the next step.
  void add_generalized_force(const Eigen::VectorXd& tau);
  /// Applies world-frame forces at the nodes for the next step (Bullet maps them by Jᵀ).
  void add_node_forces(const Eigen::MatrixX3d& forces);
  /// Applies torques about each capsule's own axis (size N).
  void add_link_spin_torques(const Eigen::VectorXd& torques);
  /// One Bullet step of `dt` (collisions, contact solve, integration); clears applied forces.
  void step(double dt);
  /// Contact points in the last step (all manifolds).
  /// Contact points the solver turns into constraint rows this step (within the processing threshold).
  int num_solved_contacts() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace ropetrack::simulation::detail
