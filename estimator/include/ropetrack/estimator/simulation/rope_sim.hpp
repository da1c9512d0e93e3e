#pragma once
// RopeSim: the dynamical-simulation stage (paper III.C). A Bullet btMultiBody chain of capsules on
// a static table plane, driven towards the registered nodes by feedback linearization (eq. 2) or,
// for comparison, by the plain PD law of the prior works. Its state is the published rope state
// and the next frame's registration prior.
//
// Rope model: N capsules (default 50 × 2 cm, radius 5 mm, 1.5 g/cm³ → 1.96 g each), link 0 is the
// free-floating base, consecutive capsules are joined by a 2-DOF joint without twist built from two
// revolute joints (yaw about the parent's z, pitch about the rotated y; see chain_ik.hpp). Why two
// revolutes rather than a spherical joint with its twist held at zero: the twist axis of a 5 mm
// capsule has an inertia of ~5e-9 kg·m², so holding a third DOF at zero needs a stiff constraint or
// motor (a stiff mode at a ~microsecond time scale) while two revolutes simply do not have that DOF;
// the generalised coordinates are then exactly the paper's "joint angles" and Bullet's
// inverse-dynamics tree (MultiBodyTree, built from this very btMultiBody) uses the same ones. Each
// pair of revolutes shares a joint point; the body between them is a light connector (1 % of a
// link's mass) without a collision shape. Gimbal singularity: a 90° bend out of the parent's plane
// within one 2 cm link, far beyond what a 5 mm rope does (bends are clamped to `max_joint_angle`).
// Table contact: on spheres of radius r at the nodes (exact for capsules against a plane), with
// isotropic Coulomb friction. Under FL the gravity term g(q) of eq. (2) makes the rope weightless:
// it rests on the table with ~zero normal force, so table friction no longer resists tracking.
// See docs/simulation.md for the formulation and its limits.
//
// Frames: the tracker works in the camera optical frame (x right, y down, z forward); the sim runs in
// the table's world frame (z up, table surface at z = 0) given as `world_from_camera`. Inputs and
// `nodes()` / `node_velocities()` are in the camera frame; `*_world` accessors in the world frame.
// Nodes are the N+1 link end points (51 for 50 links); the tracker resamples its registered
// nodes to N+1 to match.
//
// Time: `step` is called once per camera frame with its `utime` (µs). The sim advances by the time
// since the previous frame (first frame: `nominal_frame_period`; gaps clamped to
// `max_frame_gap`) in fixed sub-steps of `nominal_frame_period / substeps_per_frame`, so that it
// runs in real time. Deterministic: the same inputs give bit-identical states.
//
// Bullet is confined to the implementation (pimpl): including this header needs neither Bullet's
// include paths nor BT_USE_DOUBLE_PRECISION.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ropetrack/estimator/params.hpp"
#include "ropetrack/estimator/simulation/chain_ik.hpp"

namespace ropetrack::simulation {

struct RopeSimOptions {
  int num_links = 50;
  /// The rope's geometry. Not config keys: the tracker sets them from the `rope` section.
  double rope_length = 1.0;
  double radius = 0.005;
  double density = 1500.0;
  double nominal_frame_period = 1.0 / 30.0;
  int substeps_per_frame = 2;
  double max_frame_gap = 0.1;
  double gravity = 9.81;
  double friction = 0.5;
  bool table_enabled = true;
  double table_clearance = 0.001;
  int solver_iterations = 10;
  double max_joint_angle = 1.2;

  template <class V>
  void visit(V& v) {
    v("num_links", num_links, "number of capsules of the simulated rope", 2, 400);
    v("density", density, "rope density, kg/m^3 (1.5 g/cm^3 = 1500)", 10.0, 20000.0);
    v("nominal_frame_period", nominal_frame_period,
      "camera frame period used for the first frame and to size the sub-step, s", 1e-3, 1.0);
    v("substeps_per_frame", substeps_per_frame,
      "fixed Bullet sub-steps per nominal frame period (time step = period / substeps)", 1, 200);
    v("max_frame_gap", max_frame_gap, "longest time advanced for one frame, s", 1e-3, 10.0);
    v("gravity", gravity, "gravity along world -z, m/s^2", 0.0, 30.0);
    v("friction", friction, "Coulomb friction coefficient capsule/table", 0.0, 5.0);
    v("table_enabled", table_enabled, "collide the rope with the table plane z = 0", false, true);
    v("table_clearance", table_clearance,
      "the simulated table lies this far below the estimated one; a contact is solved only within half of it "
      "(0: Bullet's default, every contact within the margin), m",
      0.0, 0.01);
    v("solver_iterations", solver_iterations, "Bullet contact solver iterations", 1, 200);
    v("max_joint_angle", max_joint_angle, "bend limit per joint axis applied by ChainIK, rad", 0.1, 1.5);
  }
  bool check_fields(std::string* error) const;
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
  double link_length() const { return rope_length / num_links; }
  double time_step() const { return nominal_frame_period / substeps_per_frame; }
};

enum class ControlLaw : int {
  kFeedbackLinearization = 0,  ///< eq. (2): inverse-dynamics feed-forward + task-space PD
  kPd = 1,  ///< the prior works' law: task-space PD only
};
constexpr std::array<EnumName<ControlLaw>, 2> enum_names(ControlLaw) {
  return {{{ControlLaw::kFeedbackLinearization, "feedback_linearization"}, {ControlLaw::kPd, "pd"}}};
}
inline const char* to_string(ControlLaw law) { return enum_name(law); }

struct ControllerOptions {
  ControlLaw law = ControlLaw::kFeedbackLinearization;
  double kp = 10.0;
  double kd = 0.5;
  bool implicit_pd = true;
  double derivative_filter = 0.03;
  double max_node_error = 0.02;
  double max_target_jump = 0.05;
  double max_below_table = 0.05;
  /// A weak pull on nodes without cloud support: with 0 they move by the feed-forward alone and
  /// drift (hand_move: a lifted middle under the hand stayed down, 19 mm mean, LOST once); any
  /// value from 0.05 to 1 gives 7.5 mm there (`ropetrack accuracy --full-only --config` with
  /// controller.occluded_gain set; the other scenes within 0.6 mm).
  double occluded_gain = 0.1;
  double max_desired_acceleration = 5.0;
  double joint_damping = 1e-3;
  double spin_damping = 1e-4;
  double roll_kp = 1e-3;
  double roll_kd = 0.0;

  template <class V>
  void visit(V& v) {
    v("law", law, "control law: feedback_linearization (the paper's eq. 2) or pd (plain task-space PD)");
    v("kp", kp, "stiffness per node, N/m (paper: 10)", 0.0, 1e4);
    v("kd", kd, "damping per node, N·s/m (paper: 0.5)", 0.0, 1e3);
    v("implicit_pd", implicit_pd,
      "integrate the PD term linear-implicitly (stable at any sub-step; explicit needs ~1 ms)", false, true);
    v("derivative_filter", derivative_filter, "time constant of the low-pass on target velocities/accelerations, s",
      0.0, 1.0);
    v("max_node_error", max_node_error, "PD position error per node is saturated at this length, m", 1e-4, 10.0);
    v("max_target_jump", max_target_jump,
      "a target node moving more than this in one frame resets the derivative filters, m", 1e-3, 100.0);
    v("max_below_table", max_below_table,
      "targets deeper than this below the table are rejected (shallower ones clamped), m", 0.0, 10.0);
    v("occluded_gain", occluded_gain, "PD gain scale for nodes marked invalid (occluded/frozen): 0 = free, 1 = tracked",
      0.0, 1.0);
    v("max_desired_acceleration", max_desired_acceleration,
      "largest node acceleration the feed-forward asks for: q̈_d is scaled down as a whole to it "
      "(0: no feed-forward acceleration), m/s^2",
      0.0, 1e4);
    v("joint_damping", joint_damping,
      "damping of every joint's rate relative to the target's (the rope's internal friction; "
      "integrated implicitly), N·m·s/rad",
      0.0, 1.0);
    v("spin_damping", spin_damping,
      "damping of each capsule's spin about its own axis (the chain's one unobservable, nearly "
      "inertia-free mode, which table friction would otherwise spin up), N·m·s/rad",
      0.0, 1.0);
    v("roll_kp", roll_kp, "base roll (unobservable twist) stiffness, N·m/rad", 0.0, 1.0);
    v("roll_kd", roll_kd, "base roll damping, N·m·s/rad", 0.0, 1.0);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
  ControlLaw control_law() const { return law; }
};

/// Outcome of one `step`. The sim always advances; a rejected target keeps the previous one.
struct SimStatus {
  enum class Target : int {
    kAccepted = 0,
    kRejectedNonFinite,  ///< NaN/inf in the target or wrong size: previous target kept
    kRejectedBelowTable,  ///< a node deeper than max_below_table: previous target kept
    kNoTarget,  ///< no target yet (reset not called): the rope only falls/settles
  };
  Target target = Target::kAccepted;
  int clamped_below_table = 0;  ///< target nodes lifted to the table surface
  int clamped_joints = 0;  ///< ChainIK bend clamps
  int saturated_nodes = 0;  ///< nodes whose PD error hit max_node_error (last sub-step)
  bool jump_reset = false;  ///< a target jump reset the derivative filters
  bool sim_recovered = false;  ///< the Bullet state went non-finite and was restored
  int substeps = 0;  ///< sub-steps run for this frame
  int table_contacts = 0;  ///< rope/table contact points solved as constraints (last sub-step)
  double advanced = 0;  ///< simulated time advanced, s
  double ik_rms_residual = 0;  ///< ChainIK residual of the accepted target
  bool ok() const { return target == Target::kAccepted && !sim_recovered; }
  std::string describe() const;
};

/// Wall-clock split of the last step (measured only with RopeSim::set_measure_timings(true)).
struct SimTimings {
  double total_ms = 0;
  double inverse_dynamics_ms = 0;  ///< MultiBodyTree: RNEA, mass matrix, Jacobians
  double implicit_solve_ms = 0;  ///< assembling and factorising the implicit-PD system
  double bullet_step_ms = 0;  ///< btMultiBodyDynamicsWorld::stepSimulation
};

class RopeSim {
 public:
  /// Throws std::invalid_argument for invalid options or a non-rigid `world_from_camera`.
  RopeSim(const RopeSimOptions& options, const ControllerOptions& controller,
          const Eigen::Isometry3d& world_from_camera);
  ~RopeSim();
  RopeSim(const RopeSim&) = delete;
  RopeSim& operator=(const RopeSim&) = delete;
  RopeSim(RopeSim&&) noexcept;
  RopeSim& operator=(RopeSim&&) noexcept;

  /// Places the rope at rest on the chain fitted to `nodes_camera` (N+1 rows, camera frame),
  /// which also becomes the target; the frame clock restarts. Non-finite input: throws
  /// std::invalid_argument (an edge call, not per frame).
  void reset(const Eigen::MatrixX3d& nodes_camera);

  /// One camera frame: new target nodes (N+1 rows, camera frame) and per-node validity (empty =
  /// all valid; an invalid node — occluded, frozen by the registration — gets `occluded_gain` of the
  /// PD force). Advances the sim to `utime`.
  SimStatus step(const Eigen::MatrixX3d& target_nodes_camera, const std::vector<bool>& target_valid, int64_t utime);

  /// Drives the sim for `duration_s` with an explicit desired trajectory given in generalised
  /// coordinates (q_d, q̇_d, q̈_d in the layout of chain_ik.hpp), held constant over the call; for
  /// tests of the control law (no ChainIK, no differentiation filters).
  SimStatus step_generalized(const ChainConfiguration& q_d, const Eigen::VectorXd& u_d, const Eigen::VectorXd& du_d,
                             double duration_s);

  int num_nodes() const;
  const Eigen::MatrixX3d& nodes() const;  ///< camera frame, m
  const Eigen::MatrixX3d& node_velocities() const;  ///< camera frame, m/s
  Eigen::MatrixX3d nodes_world() const;
  Eigen::MatrixX3d node_velocities_world() const;
  ChainConfiguration configuration() const;  ///< q of the simulated rope (world)
  Eigen::VectorXd generalized_velocity() const;  ///< u of the simulated rope
  const Eigen::MatrixX3d& target_nodes_world() const;  ///< FK(q_d) of the current target
  double kinetic_energy() const;  ///< J
  double link_mass_kg() const;
  double sim_time() const;
  const Eigen::Isometry3d& world_from_camera() const;

  void set_measure_timings(bool on);
  const SimTimings& last_timings() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ropetrack::simulation
