#include "ropetrack/estimator/simulation/rope_sim.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bullet_rope.hpp"
#include "feedback_linearization.hpp"

namespace ropetrack::simulation {
namespace {

constexpr double kPi = 3.14159265358979323846;

double capsule_mass(const RopeSimOptions& o) {
  const double r = o.radius;
  const double cylinder = std::max(0.0, o.link_length() - 2 * r);
  return o.density * (kPi * r * r * cylinder + 4.0 / 3.0 * kPi * r * r * r);
}

// q advanced by the generalised velocity u for time t (base rotation in the base frame).
ChainConfiguration advance(const ChainConfiguration& q, const Eigen::VectorXd& u, double t) {
  ChainConfiguration out = q;
  const Eigen::Vector3d rotation = u.head<3>() * t;
  if (rotation.norm() > 0)
    out.base_orientation =
        (q.base_orientation * Eigen::Quaterniond(Eigen::AngleAxisd(rotation.norm(), rotation.normalized())))
            .normalized();
  out.base_position += u.segment<3>(3) * t;
  out.joint_angles += u.tail(q.joint_angles.size()) * t;
  return out;
}

Eigen::MatrixX3d transform_rows(const Eigen::Isometry3d& T, const Eigen::MatrixX3d& points) {
  return ((points * T.linear().transpose()).rowwise() + T.translation().transpose());
}
Eigen::MatrixX3d rotate_rows(const Eigen::Matrix3d& R, const Eigen::MatrixX3d& vectors) {
  return vectors * R.transpose();
}

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

bool RopeSimOptions::check_fields(std::string* error) const {
  if (2 * radius > link_length()) {
    if (error) *error = "radius must be at most half the link length (rope_length / num_links)";
    return false;
  }
  return true;
}

std::string SimStatus::describe() const {
  std::ostringstream os;
  switch (target) {
    case Target::kAccepted: os << "target accepted"; break;
    case Target::kRejectedNonFinite: os << "target rejected (non-finite or wrong size)"; break;
    case Target::kRejectedBelowTable: os << "target rejected (below the table)"; break;
    case Target::kNoTarget: os << "no target"; break;
  }
  if (clamped_below_table) os << ", " << clamped_below_table << " nodes lifted to the table";
  if (clamped_joints) os << ", " << clamped_joints << " joint bends clamped";
  if (saturated_nodes) os << ", " << saturated_nodes << " node errors saturated";
  if (jump_reset) os << ", target jump: derivative filters reset";
  if (sim_recovered) os << ", simulation state restored after a non-finite step";
  if (table_contacts) os << ", " << table_contacts << " table contacts";
  os << ", " << substeps << " sub-steps";
  return os.str();
}

class RopeSim::Impl {
 public:
  Impl(const RopeSimOptions& options, const ControllerOptions& controller, const Eigen::Isometry3d& world_from_camera)
      : options_(options),
        controller_(controller),
        world_from_camera_(world_from_camera),
        camera_from_world_(world_from_camera.inverse()),
        link_length_(options.link_length()),
        h_(options.time_step()),
        rope_(make_params(options)),
        ik_(options.num_links, options.link_length(), options.max_joint_angle),
        control_(controller, options.time_step()) {
    const int num_nodes = options.num_links + 1;
    u_d_.setZero(rope_.num_dofs());
    du_d_.setZero(rope_.num_dofs());
    node_velocity_d_.setZero(num_nodes, 3);
    weights_.setOnes(num_nodes);
    // Until reset(): a straight rope along world x resting on the table, no target.
    ChainConfiguration q;
    q.base_position = Eigen::Vector3d(-0.5 * options.rope_length + 0.5 * link_length_, 0, options.radius);
    q.joint_angles.setZero(2 * (options.num_links - 1));
    rope_.set_state(q, Eigen::VectorXd::Zero(rope_.num_dofs()));
    target_q_ = q;
    target_nodes_ = chain_nodes(q, link_length_);
    previous_target_nodes_ = target_nodes_;
    save_good_state();
    publish();
  }

  static detail::BulletRopeParams make_params(const RopeSimOptions& o) {
    detail::BulletRopeParams p;
    p.num_links = o.num_links;
    p.link_length = o.link_length();
    p.radius = o.radius;
    p.link_mass = capsule_mass(o);
    p.gravity = o.gravity;
    p.friction = o.friction;
    p.table_enabled = o.table_enabled;
    p.table_clearance = o.table_clearance;
    p.solver_iterations = o.solver_iterations;
    return p;
  }

  void reset(const Eigen::MatrixX3d& nodes_camera) {
    if (nodes_camera.rows() != options_.num_links + 1 || !nodes_camera.allFinite())
      throw std::invalid_argument("RopeSim::reset: expected " + std::to_string(options_.num_links + 1) +
                                  " finite nodes, got " + std::to_string(nodes_camera.rows()) + " rows");
    Eigen::MatrixX3d world = transform_rows(world_from_camera_, nodes_camera);
    for (Eigen::Index i = 0; i < world.rows(); ++i) world(i, 2) = std::max(world(i, 2), options_.radius);
    const ChainIkResult fit = ik_.solve(world, rope_.configuration().base_orientation);
    rope_.set_state(fit.q, Eigen::VectorXd::Zero(rope_.num_dofs()));
    target_q_ = fit.q;
    target_nodes_ = fit.nodes;
    previous_target_nodes_ = fit.nodes;
    u_d_.setZero();
    du_d_.setZero();
    node_velocity_d_.setZero();
    weights_.setOnes();
    have_target_ = true;
    have_utime_ = false;
    pending_s_ = 0;
    save_good_state();
    publish();
  }

  SimStatus step(const Eigen::MatrixX3d& target_camera, const std::vector<bool>& valid, int64_t utime) {
    const auto start = std::chrono::steady_clock::now();
    timings_ = SimTimings{};
    SimStatus status;
    double dt = options_.nominal_frame_period;
    if (have_utime_) dt = utime > last_utime_ ? 1e-6 * static_cast<double>(utime - last_utime_) : 0.0;
    dt = std::min(dt, options_.max_frame_gap);
    if (!have_utime_ || utime > last_utime_) last_utime_ = utime;
    have_utime_ = true;

    accept_target(target_camera, valid, dt, &status);

    pending_s_ += dt;
    // Nearest whole number of fixed sub-steps; the remainder (±h/2) carries over, so the sim keeps
    // real time on average without µs timestamp rounding making 33333 µs frames alternate 3/4 steps.
    const int substeps = std::max(0, static_cast<int>(std::floor(pending_s_ / h_ + 0.5)));
    pending_s_ -= substeps * h_;
    const Eigen::MatrixX3d from = previous_target_nodes_;
    const Eigen::MatrixX3d to = target_nodes_;
    run_substeps(substeps, &status, [&](int j, detail::DesiredState* desired) {
      const double fraction = static_cast<double>(j) / substeps;
      desired->nodes = from + fraction * (to - from);
      desired->node_velocities = node_velocity_d_;
      desired->u = u_d_;
      desired->du = du_d_;
      desired->base_orientation = target_q_.base_orientation;
    });
    previous_target_nodes_ = target_nodes_;
    if (measure_) timings_.total_ms = elapsed_ms(start);
    return status;
  }

  SimStatus step_generalized(const ChainConfiguration& q_d, const Eigen::VectorXd& u_d, const Eigen::VectorXd& du_d,
                             double duration_s) {
    const auto start = std::chrono::steady_clock::now();
    timings_ = SimTimings{};
    SimStatus status;
    const int dofs = rope_.num_dofs();
    if (u_d.size() != dofs || du_d.size() != dofs || q_d.joint_angles.size() != dofs - 6 || !u_d.allFinite() ||
        !du_d.allFinite() || !q_d.joint_angles.allFinite() || !q_d.base_position.allFinite() ||
        !q_d.base_orientation.coeffs().allFinite()) {
      status.target = SimStatus::Target::kRejectedNonFinite;
      return status;
    }
    have_target_ = true;
    target_q_ = q_d;
    target_nodes_ = chain_nodes(q_d, link_length_);
    previous_target_nodes_ = target_nodes_;
    u_d_ = u_d;
    du_d_ = du_d;
    weights_.setOnes();
    const int substeps = std::max(0, static_cast<int>(std::lround(duration_s / h_)));
    constexpr double kEpsilon = 1e-6;
    run_substeps(substeps, &status, [&](int j, detail::DesiredState* desired) {
      const ChainConfiguration q_j = advance(q_d, u_d, j * h_);
      desired->nodes = chain_nodes(q_j, link_length_);
      desired->node_velocities = (chain_nodes(advance(q_j, u_d, kEpsilon), link_length_) - desired->nodes) / kEpsilon;
      desired->u = u_d;
      desired->du = du_d;
      desired->base_orientation = q_j.base_orientation;
    });
    if (measure_) timings_.total_ms = elapsed_ms(start);
    return status;
  }

  template <class DesiredAt>
  void run_substeps(int substeps, SimStatus* status, DesiredAt desired_at) {
    status->substeps = substeps;
    status->advanced = substeps * h_;
    if (substeps == 0) return;
    detail::ControlTimings control_timings;
    detail::ControlTimings* ct = measure_ ? &control_timings : nullptr;
    detail::DesiredState desired;
    desired.node_weights = weights_;
    for (int j = 0; j < substeps; ++j) {
      if (have_target_) {
        control_.prepare_frame(rope_, weights_, ct);
        desired_at(j, &desired);
        status->saturated_nodes = control_.apply(rope_, desired, ct);
      }
      const auto bullet_start = std::chrono::steady_clock::now();
      rope_.step(h_);
      if (measure_) timings_.bullet_step_ms += elapsed_ms(bullet_start);
      status->table_contacts = rope_.num_solved_contacts();
      sim_time_s_ += h_;
      if (!rope_.state_is_finite()) {
        // Never publish or integrate a non-finite state: back to the last good one, at rest.
        rope_.set_state(good_q_, Eigen::VectorXd::Zero(rope_.num_dofs()));
        status->sim_recovered = true;
      }
    }
    save_good_state();
    publish();
    timings_.inverse_dynamics_ms = control_timings.inverse_dynamics_ms;
    timings_.implicit_solve_ms = control_timings.implicit_solve_ms;
  }

  void accept_target(const Eigen::MatrixX3d& target_camera, const std::vector<bool>& valid, double dt,
                     SimStatus* status) {
    const int num_nodes = options_.num_links + 1;
    auto hold = [&](SimStatus::Target why) {
      status->target = why;
      // Keep the last accepted target, standing still.
      u_d_.setZero();
      du_d_.setZero();
      node_velocity_d_.setZero();
      previous_target_nodes_ = target_nodes_;
    };
    if (!have_target_ && target_camera.rows() != num_nodes) {
      status->target = SimStatus::Target::kNoTarget;
      return;
    }
    if (target_camera.rows() != num_nodes || !target_camera.allFinite() ||
        (!valid.empty() && static_cast<int>(valid.size()) != num_nodes)) {
      hold(SimStatus::Target::kRejectedNonFinite);
      return;
    }
    Eigen::MatrixX3d world = transform_rows(world_from_camera_, target_camera);
    if (world.col(2).minCoeff() < -controller_.max_below_table) {
      hold(SimStatus::Target::kRejectedBelowTable);
      return;
    }
    if (options_.table_enabled) {
      for (int i = 0; i < num_nodes; ++i) {
        if (world(i, 2) < options_.radius) {
          world(i, 2) = options_.radius;
          ++status->clamped_below_table;
        }
      }
    }
    const Eigen::Quaterniond reference =
        have_target_ ? target_q_.base_orientation : rope_.configuration().base_orientation;
    const ChainIkResult fit = ik_.solve(world, reference);
    status->clamped_joints = fit.clamped_joints;
    status->ik_rms_residual = fit.rms_residual;
    for (int i = 0; i < num_nodes; ++i)
      weights_(i) = valid.empty() || valid[static_cast<size_t>(i)] ? 1.0 : controller_.occluded_gain;

    const double jump = have_target_ ? (fit.nodes - target_nodes_).rowwise().norm().maxCoeff() : 0.0;
    if (!have_target_ || jump > controller_.max_target_jump || dt <= 0) {
      status->jump_reset = have_target_ && jump > controller_.max_target_jump;
      u_d_.setZero();
      du_d_.setZero();
      node_velocity_d_.setZero();
      previous_target_nodes_ = fit.nodes;  // no interpolation across a jump
    } else {
      // Filtered differences (first-order low-pass, time constant derivative_filter).
      const double alpha = dt / (controller_.derivative_filter + dt);
      const Eigen::VectorXd raw_u = chain_difference(target_q_, fit.q) / dt;
      const Eigen::VectorXd new_u = u_d_ + alpha * (raw_u - u_d_);
      const Eigen::VectorXd raw_du = (new_u - u_d_) / dt;
      du_d_ += alpha * (raw_du - du_d_);  // bounded in node space by the controller
      u_d_ = new_u;
      const Eigen::MatrixX3d raw_v = (fit.nodes - target_nodes_) / dt;
      node_velocity_d_ += alpha * (raw_v - node_velocity_d_);
      previous_target_nodes_ = target_nodes_;
    }
    target_q_ = fit.q;
    target_nodes_ = fit.nodes;
    have_target_ = true;
    status->target = SimStatus::Target::kAccepted;
  }

  void save_good_state() { good_q_ = rope_.configuration(); }

  void publish() {
    rope_.node_kinematics(&nodes_world_, &velocities_world_);
    nodes_camera_ = transform_rows(camera_from_world_, nodes_world_);
    velocities_camera_ = rotate_rows(camera_from_world_.linear(), velocities_world_);
  }

  double kinetic_energy() {
    Eigen::MatrixXd mass;
    rope_.mass_matrix(&mass);
    const Eigen::VectorXd u = rope_.velocity();
    return 0.5 * u.dot(mass * u);
  }

  RopeSimOptions options_;
  ControllerOptions controller_;
  Eigen::Isometry3d world_from_camera_;
  Eigen::Isometry3d camera_from_world_;
  double link_length_;
  double h_;
  detail::BulletRope rope_;
  ChainIK ik_;
  detail::FeedbackLinearization control_;

  bool have_target_ = false;
  ChainConfiguration target_q_;
  Eigen::MatrixX3d target_nodes_, previous_target_nodes_, node_velocity_d_;
  Eigen::VectorXd u_d_, du_d_, weights_;
  bool have_utime_ = false;
  int64_t last_utime_ = 0;
  double pending_s_ = 0;
  double sim_time_s_ = 0;
  ChainConfiguration good_q_;
  Eigen::MatrixX3d nodes_world_, velocities_world_, nodes_camera_, velocities_camera_;
  bool measure_ = false;
  SimTimings timings_;
};

namespace {
const RopeSimOptions& checked(const RopeSimOptions& options) {
  std::string error;
  if (!options.is_valid(&error)) throw std::invalid_argument("RopeSimOptions: " + error);
  return options;
}
const ControllerOptions& checked(const ControllerOptions& options) {
  std::string error;
  if (!options.is_valid(&error)) throw std::invalid_argument("ControllerOptions: " + error);
  return options;
}
const Eigen::Isometry3d& checked(const Eigen::Isometry3d& world_from_camera) {
  const Eigen::Matrix3d R = world_from_camera.linear();
  if (!world_from_camera.matrix().allFinite() || !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      R.determinant() < 0)
    throw std::invalid_argument("RopeSim: world_from_camera is not a rigid transform");
  return world_from_camera;
}
}  // namespace

RopeSim::RopeSim(const RopeSimOptions& options, const ControllerOptions& controller,
                 const Eigen::Isometry3d& world_from_camera)
    : impl_(std::make_unique<Impl>(checked(options), checked(controller), checked(world_from_camera))) {}
RopeSim::~RopeSim() = default;
RopeSim::RopeSim(RopeSim&&) noexcept = default;
RopeSim& RopeSim::operator=(RopeSim&&) noexcept = default;

void RopeSim::reset(const Eigen::MatrixX3d& nodes_camera) { impl_->reset(nodes_camera); }
SimStatus RopeSim::step(const Eigen::MatrixX3d& target_nodes_camera, const std::vector<bool>& target_valid,
                        int64_t utime) {
  return impl_->step(target_nodes_camera, target_valid, utime);
}
SimStatus RopeSim::step_generalized(const ChainConfiguration& q_d, const Eigen::VectorXd& u_d,
                                    const Eigen::VectorXd& du_d, double duration_s) {
  return impl_->step_generalized(q_d, u_d, du_d, duration_s);
}
int RopeSim::num_nodes() const { return impl_->options_.num_links + 1; }
const Eigen::MatrixX3d& RopeSim::nodes() const { return impl_->nodes_camera_; }
const Eigen::MatrixX3d& RopeSim::node_velocities() const { return impl_->velocities_camera_; }
Eigen::MatrixX3d RopeSim::nodes_world() const { return impl_->nodes_world_; }
Eigen::MatrixX3d RopeSim::node_velocities_world() const { return impl_->velocities_world_; }
ChainConfiguration RopeSim::configuration() const { return impl_->rope_.configuration(); }
Eigen::VectorXd RopeSim::generalized_velocity() const { return impl_->rope_.velocity(); }
const Eigen::MatrixX3d& RopeSim::target_nodes_world() const { return impl_->target_nodes_; }
double RopeSim::kinetic_energy() const { return impl_->kinetic_energy(); }
double RopeSim::link_mass_kg() const { return capsule_mass(impl_->options_); }
double RopeSim::sim_time() const { return impl_->sim_time_s_; }
const Eigen::Isometry3d& RopeSim::world_from_camera() const { return impl_->world_from_camera_; }
void RopeSim::set_measure_timings(bool on) { impl_->measure_ = on; }
const SimTimings& RopeSim::last_timings() const { return impl_->timings_; }

}  // namespace ropetrack::simulation
