#pragma once
// Private to ropetrack_simulation: the control laws that drive the simulated rope.
//
// ── Formulation (paper eq. 2 with per-metre gains) ─────────────────────────────────────────────
// Rope dynamics in generalised coordinates (eq. 1):   M(q) u̇ + h(q,u) = τ + τ_contact,
// with h = c(q,u)u + g(q). Eq. (2) is  τ = M q̈_d + c q̇_d + g + Kp(q_d − q) + Kd(q̇_d − q̇)  with
// joint-space gains. The paper's gains are per metre (Kp = 10 N/m, Kd = 0.5 N·s/m): a PD on node
// positions x_i(q) (the link end points). With e_x = FK(q_d) − FK(q) ≈ J (q_d − q), the node-space PD
// maps to generalised forces through the node Jacobians J = ∂x/∂q:
//     τ_PD = Jᵀ W (Kp e_x + Kd ė_x) ≈ (Jᵀ W Kp J)(q_d − q) + (Jᵀ W Kd J)(q̇_d − q̇),
// i.e. eq. (2)'s Kp, Kd become the configuration-dependent joint-space matrices Jᵀ W Kp J and
// Jᵀ W Kd J (W = per-node weight, 0 for occluded nodes if so configured). Joint-space gains of 10
// N·m/rad on 2 g links would instead give natural frequencies sqrt(10/I) ~ 10⁴ rad/s.
// The FL law is then
//     τ = M(q) q̈_d + c(q,q̇) q̇ + g(q) + Jᵀ W (Kp e_x + Kd ė_x)                         (FL)
// — the first three terms in one recursive Newton–Euler pass of Bullet's MultiBodyTree,
// calculateInverseDynamics(q, q̇, q̈_d). We cancel the *actual* Coriolis/centrifugal term c(q,q̇)q̇
// (standard computed torque) rather than eq. (2)'s c(q,q̇)q̇_d: the two differ by c(q,q̇)(q̇ − q̇_d),
// quadratic in the (small) velocities, and RNEA gives the former exactly. Substituting (FL) in (1):
//     M (q̈ − q̈_d) = Jᵀ W (Kp e_x + Kd ė_x) + τ_contact
// ⇒  M ë + (Jᵀ W Kd J) ė + (Jᵀ W Kp J) e = −τ_contact   (e = q_d − q, to first order in e):
// a linear mass–spring–damper in the error whatever the trajectory — gravity, the desired
// acceleration and the velocity-product terms are cancelled. Equivalently (FL) is the computed-torque
// law τ = M(q̈_d + a_fb) + h with the outer-loop acceleration a_fb = M⁻¹Jᵀ W (Kp e_x + Kd ė_x).
// The plain PD law of the prior works is τ = Jᵀ W (Kp e_x + Kd ė_x): its error obeys
//     M ë + (Jᵀ W Kd J) ė + (Jᵀ W Kp J) e = M q̈_d + h(q, q̇) − τ_contact,
// driven by gravity (borne by the table while the rope lies on it, but then table friction opposes
// every correction), by inertia (lag ≈ Kd v / Kp for a target moving at v) and by h.
//
// ── Stability at a practical step (implicit PD) ────────────────────────────────────────────────
// The node mobility of a free chain end is ~4/m (rod pushed at its end), so the explicit damping
// rate is λ ≈ 4 Kd / m ≈ 1000 s⁻¹ for 2 g links: explicit (symplectic Euler) integration of the PD
// needs h < 2/λ ≈ 2 ms. We integrate the PD force linear-implicitly instead, evaluating it at the
// end of the step: with v = J u and the PD as the only implicit force (operator splitting — the
// feed-forward, gravity and contacts stay with Bullet),
//     F⁺ = Kp (x_d + h ẋ_d − x − h v⁺) + Kd (ẋ_d − v⁺) = b − D v⁺,   D = Kd + h Kp,
//     M (u⁺ − u) = h Jᵀ W F⁺ (+ h M q̈_d under FL, whose feed-forward makes the rest of the
//     dynamics accelerate the rope by exactly q̈_d)
//     ⇒   (M + h D Jᵀ W J) Δu = h Jᵀ W (b − D v_free),   v⁺ = v_free + J Δu,
//     with v_free = v + h J q̈_d (FL) or v (PD),
// plus, in the same solve, a damping torque −c_s (s⁺ − s_d) on each capsule's spin rate s = S u about
// its own axis relative to the desired one s_d = S q̇_d (A += h c_s SᵀS): a Cardan chain can spin about its own curve
// without moving a node, a mode of ~1e-6 kg·m² that no node gain sees and that table friction (at r from the axis)
// would spin up — the discrete stand-in for the rope's rolling resistance/twist stiffness, integrated implicitly; and
// apply F⁺ as node forces in Bullet's step, which then reproduces u⁺ (backward Euler for the PD: unconditionally
// stable). M and J come from MultiBodyTree (calculateMassMatrix, calculateJacobians) and the Cholesky factor of M + h D
// Jᵀ W J are made at every sub-step's state. (A factor reused by a frame's later sub-steps made the applied forces
// disagree with the motion they were solved for; the rope then ran away at 2 sub-steps on a fold or on
// registration-like jitter: 19 and 299 m/s in tests/estimator/simulation/sim_property_test.cpp.)
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "bullet_rope.hpp"
#include "ropetrack/estimator/simulation/rope_sim.hpp"

namespace ropetrack::simulation::detail {

/// Per-substep desired state.
struct DesiredState {
  Eigen::MatrixX3d nodes;  ///< x_d at the start of the sub-step (world)
  Eigen::MatrixX3d node_velocities;  ///< ẋ_d (world)
  Eigen::VectorXd du;  ///< q̈_d (generalised-velocity layout)
  Eigen::VectorXd u;  ///< q̇_d (for the base roll damping)
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();  ///< of q_d (base roll)
  Eigen::VectorXd node_weights;  ///< W per node (1 = tracked)
};

struct ControlTimings {
  double inverse_dynamics_ms = 0;
  double implicit_solve_ms = 0;
};

class FeedbackLinearization {
 public:
  FeedbackLinearization(const ControllerOptions& options, double time_step);
  /// Before every sub-step (implicit PD): M, J at the current state and the factorisation.
  void prepare_frame(BulletRope& rope, const Eigen::VectorXd& node_weights, ControlTimings* timings);
  /// Adds this sub-step's generalised forces and node forces to `rope`; returns the number of
  /// nodes whose error was saturated.
  int apply(BulletRope& rope, const DesiredState& desired, ControlTimings* timings);

 private:
  /// q̈_d scaled so that no node's feed-forward acceleration J q̈_d exceeds max_desired_acceleration.
  const Eigen::VectorXd& bounded_feed_forward(const Eigen::VectorXd& du);
  ControllerOptions options_;
  double h_;
  bool prepared_ = false;
  Eigen::MatrixXd mass_, jacobian_, spin_jacobian_, system_;
  Eigen::VectorXd spin_rates_, spin_torques_;
  Eigen::LLT<Eigen::MatrixXd> factor_;
  Eigen::VectorXd weights_;
  Eigen::MatrixX3d nodes_, node_velocities_;
  Eigen::VectorXd tau_, du_;
};

}  // namespace ropetrack::simulation::detail
