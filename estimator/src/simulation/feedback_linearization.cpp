#include "feedback_linearization.hpp"

#include <chrono>

namespace ropetrack::simulation::detail {
namespace {

// Wall-clock split for the benchmark; runs only when the caller asked for timings (the results
// never depend on it).
class StageTimer {
 public:
  explicit StageTimer(double* accumulate_ms) : out_(accumulate_ms) {
    if (out_) start_ = std::chrono::steady_clock::now();
  }
  ~StageTimer() {
    if (out_) *out_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double* out_;
  std::chrono::steady_clock::time_point start_;
};

double* field(ControlTimings* timings, double ControlTimings::*member) {
  return timings ? &(timings->*member) : nullptr;
}

}  // namespace

FeedbackLinearization::FeedbackLinearization(const ControllerOptions& options, double time_step)
    : options_(options), h_(time_step) {}

const Eigen::VectorXd& FeedbackLinearization::bounded_feed_forward(const Eigen::VectorXd& du) {
  // The desired acceleration is a second difference of ChainIK's joint angles, which turns a few
  // millimetres of target jitter into tens of rad/s² per joint; the feed-forward makes the rope
  // accelerate by exactly that, and along a chain the joints' lever arms add it up (random
  // registration-like targets: node speeds of 10-70 m/s at one sub-step). What a hand does to a
  // rope is bounded in node space, so q̈_d is scaled down as a whole until no node is asked to
  // accelerate faster than max_desired_acceleration (same direction, a smaller magnitude).
  du_ = du;
  const double limit = options_.max_desired_acceleration;
  if (limit <= 0) {
    du_.setZero();
  } else if (prepared_) {  // the explicit-PD ablation has no Jacobian: its q̈_d is not bounded
    const double peak = (jacobian_ * du_).reshaped(3, jacobian_.rows() / 3).colwise().norm().maxCoeff();
    if (peak > limit) du_ *= limit / peak;
  }
  return du_;
}

void FeedbackLinearization::prepare_frame(BulletRope& rope, const Eigen::VectorXd& node_weights,
                                          ControlTimings* timings) {
  if (!options_.implicit_pd) return;
  {
    StageTimer timer(field(timings, &ControlTimings::inverse_dynamics_ms));
    rope.mass_matrix(&mass_);
    rope.node_jacobian(&jacobian_, &spin_jacobian_);
  }
  StageTimer timer(field(timings, &ControlTimings::implicit_solve_ms));
  const double damping = options_.kd + h_ * options_.kp;  // D
  weights_.resize(jacobian_.rows());
  for (Eigen::Index i = 0; i < node_weights.size(); ++i) weights_.segment<3>(3 * i).setConstant(node_weights(i));
  // M + h D Jᵀ W J (only the lower triangle is read by LLT).
  system_ = mass_;
  system_.selfadjointView<Eigen::Lower>().rankUpdate(
      (jacobian_.array().colwise() * weights_.array().sqrt()).matrix().transpose(), h_ * damping);
  if (options_.spin_damping > 0)
    system_.selfadjointView<Eigen::Lower>().rankUpdate(spin_jacobian_.transpose(), h_ * options_.spin_damping);
  // Base roll PD and joint damping, integrated like the node PD (apply()).
  system_(0, 0) += h_ * (options_.roll_kd + h_ * options_.roll_kp);
  system_.diagonal().tail(system_.rows() - 6).array() += h_ * options_.joint_damping;
  factor_.compute(system_);
  prepared_ = factor_.info() == Eigen::Success;
}

int FeedbackLinearization::apply(BulletRope& rope, const DesiredState& desired, ControlTimings* timings) {
  const double kp = options_.kp;
  const double kd = options_.kd;
  const int num_nodes = static_cast<int>(desired.nodes.rows());
  {
    StageTimer timer(field(timings, &ControlTimings::inverse_dynamics_ms));
    rope.node_kinematics(&nodes_, &node_velocities_, &spin_rates_);
  }
  {
    StageTimer timer(field(timings, &ControlTimings::inverse_dynamics_ms));
    if (options_.control_law() == ControlLaw::kFeedbackLinearization) {
      // M(q) q̈_d + c(q,q̇) q̇ + g(q): one RNEA pass of MultiBodyTree.
      rope.inverse_dynamics(bounded_feed_forward(desired.du), &tau_);
    } else {
      tau_.setZero(rope.num_dofs());
    }
  }

  // Base roll (rotation of link 0 about its axis) is the one direction no node sees (a Cardan
  // chain spinning about itself); a weak PD holds it at ChainIK's table-aligned choice so q and q_d
  // stay in the same gauge.
  const ChainConfiguration q = rope.configuration();
  const Eigen::AngleAxisd roll_error(q.base_orientation.conjugate() * desired.base_orientation);
  const Eigen::VectorXd u = rope.velocity();
  const double roll_angle = roll_error.angle() * roll_error.axis().x();
  // Explicitly only without the implicit system: the roll mode's inertia can be a single capsule's
  // spin (~2.5e-8 kg·m²), so roll_kp = 1e-3 N·m/rad alone is a 200 rad/s oscillator that an
  // explicit 33 ms step amplifies (the base spin grew 1.37x a frame on a still, folded target and
  // threw the rope off); with implicit_pd it is integrated backward Euler with the PD below.
  if (!(options_.implicit_pd && prepared_))
    tau_(0) += options_.roll_kp * roll_angle + options_.roll_kd * (desired.u(0) - u(0));

  // Node errors, the position error saturated so that a far target gives a bounded force.
  int saturated = 0;
  Eigen::MatrixX3d error = desired.nodes - nodes_;
  for (int i = 0; i < num_nodes; ++i) {
    const double norm = error.row(i).norm();
    if (norm > options_.max_node_error) {
      error.row(i) *= options_.max_node_error / norm;
      ++saturated;
    }
  }
  Eigen::MatrixX3d forces(num_nodes, 3);
  if (options_.implicit_pd && prepared_) {
    StageTimer timer(field(timings, &ControlTimings::implicit_solve_ms));
    const double damping = kd + h_ * kp;
    // Velocity at the end of the step without the PD force: under FL the rest of the dynamics
    // accelerates the rope by exactly q̈_d (that is what the feed-forward does); leaving h q̈_d out
    // would turn Kd into a drag on every desired acceleration. Under PD the rest is gravity against
    // the table and velocity-product terms, left to Bullet (v_free = v).
    Eigen::MatrixX3d v_free = node_velocities_;
    if (options_.control_law() == ControlLaw::kFeedbackLinearization) {
      const Eigen::VectorXd dv = h_ * (jacobian_ * du_);
      for (int i = 0; i < num_nodes; ++i) v_free.row(i) += dv.segment<3>(3 * i).transpose();
    }
    // b − D v_free per node, then Δu from (M + h D JᵀWJ) Δu = h JᵀW (b − D v_free),
    // v⁺ = v_free + J Δu.
    const Eigen::MatrixX3d b = kp * (error + h_ * desired.node_velocities) + kd * desired.node_velocities;
    Eigen::MatrixX3d residual = b - damping * v_free;
    Eigen::VectorXd weighted(3 * num_nodes);
    for (int i = 0; i < num_nodes; ++i)
      weighted.segment<3>(3 * i) = desired.node_weights(i) * residual.row(i).transpose();
    // Spin damping acts on the spin rate relative to the desired one, S q̇_d.
    Eigen::VectorXd spin_error = spin_rates_ - spin_jacobian_ * desired.u;
    if (options_.control_law() == ControlLaw::kFeedbackLinearization) spin_error += h_ * (spin_jacobian_ * du_);
    Eigen::VectorXd rhs = jacobian_.transpose() * weighted;
    if (options_.spin_damping > 0) rhs -= options_.spin_damping * (spin_jacobian_.transpose() * spin_error);
    // Base roll at the end of the step: τ⁺ = kp θ⁺ + kd (u_d − u⁺), θ⁺ = θ + h (u_d − u⁺); joint
    // damping τ⁺ = c_J (q̇_d − q̇⁺) on every joint axis.
    Eigen::VectorXd u_free = u;
    if (options_.control_law() == ControlLaw::kFeedbackLinearization) u_free += h_ * du_;
    const double roll_damping = options_.roll_kd + h_ * options_.roll_kp;
    auto roll_torque = [&](double rate) {
      return options_.roll_kp * roll_angle + roll_damping * (desired.u(0) - rate);
    };
    rhs(0) += roll_torque(u_free(0));
    const Eigen::Index joints = u.size() - 6;
    auto joint_torques = [&](const Eigen::VectorXd& rates) -> Eigen::VectorXd {
      return options_.joint_damping * (desired.u.tail(joints) - rates);
    };
    rhs.tail(joints) += joint_torques(u_free.tail(joints));
    const Eigen::VectorXd delta_u = factor_.solve(h_ * rhs);
    tau_(0) += roll_torque(u_free(0) + delta_u(0));
    tau_.tail(joints) += joint_torques(u_free.tail(joints) + delta_u.tail(joints));
    const Eigen::VectorXd delta_v = jacobian_ * delta_u;
    spin_torques_ = -options_.spin_damping * (spin_error + spin_jacobian_ * delta_u);
    for (int i = 0; i < num_nodes; ++i) {
      const Eigen::RowVector3d v_next = v_free.row(i) + delta_v.segment<3>(3 * i).transpose();
      forces.row(i) = desired.node_weights(i) * (b.row(i) - damping * v_next);
    }
  } else {
    spin_torques_ = options_.spin_damping > 0 ? Eigen::VectorXd(-options_.spin_damping * spin_rates_)
                                              : Eigen::VectorXd::Zero(spin_rates_.size());
    for (int i = 0; i < num_nodes; ++i) {
      forces.row(i) = desired.node_weights(i) *
                      (kp * error.row(i) + kd * (desired.node_velocities.row(i) - node_velocities_.row(i)));
    }
  }
  rope.add_generalized_force(tau_);
  rope.add_node_forces(forces);
  if (options_.spin_damping > 0) rope.add_link_spin_torques(spin_torques_);
  return saturated;
}

}  // namespace ropetrack::simulation::detail
