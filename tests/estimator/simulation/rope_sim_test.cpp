#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <sstream>

#include <Bullet3Common/b3AlignedAllocator.h>
#include <LinearMath/btAlignedAllocator.h>

#include <cstdint>
#include <new>

#include "ropetrack/estimator/simulation/rope_sim.hpp"
#include "sim_test_util.hpp"

using namespace ropetrack::simulation;
using test::mean_node_error;
using test::s_curve;

namespace {

constexpr int64_t kFrameUs = 33333;

// Unoptimised (Debug) builds run Eigen ~20× slower: there the scenarios are shortened (same checks,
// shorter holds) so that the suite stays around a minute; Release runs the durations.
#ifdef NDEBUG
constexpr double kLongHoldS = 60.0;  // the 60 s of sim time (a few seconds in Release)
constexpr double kCompareS = 5.0;  // FL/PD comparison runs
constexpr double kTrajectoryS = 3.0;  // exact-trajectory tracking
constexpr int kTrajectorySubsteps = 16;  // h = 2 ms: the O(h) discretisation error is ~0.05 mm
constexpr double kTrajectoryTolerance = 2e-4;
constexpr int kMovingFrames = 60;  // 2 s of motion at 0.3 m/s
constexpr int kDeterminismFrames = 60;
#else
constexpr double kLongHoldS = 3.0;
constexpr double kCompareS = 2.5;
constexpr double kTrajectoryS = 1.7;
constexpr int kTrajectorySubsteps = 4;  // h = 8 ms: discretisation error ~0.3 mm
constexpr double kTrajectoryTolerance = 5e-4;
constexpr int kMovingFrames = 40;
constexpr int kDeterminismFrames = 30;
#endif

ControllerOptions controller(ControlLaw law) {
  ControllerOptions c;
  c.law = law;
  return c;
}

const char* name(ControlLaw law) { return law == ControlLaw::kFeedbackLinearization ? "FL" : "PD"; }

double max_segment_length_error(const Eigen::MatrixX3d& nodes, double link_length) {
  double worst = 0;
  for (Eigen::Index k = 0; k + 1 < nodes.rows(); ++k)
    worst = std::max(worst, std::abs((nodes.row(k + 1) - nodes.row(k)).norm() - link_length));
  return worst;
}

// Straight rope → S-shaped target on the table, held for `seconds`.
struct SShapeRun {
  double convergence_s = -1;  ///< first time the mean node error is < 5 mm
  double steady_error_m = 0;  ///< mean node error over the last second
  double max_late_error_m = 0;  ///< worst mean error after 2 s
  double min_height_m = 1e9;
  double max_kinetic_energy = 0;
  double diverged_at_s = -1;  ///< first time the error exceeded 0.5 m (blown up)
  bool all_finite = true;
};

SShapeRun run_s_shape(ControlLaw law, int substeps, double seconds) {
  RopeSimOptions options;
  options.substeps_per_frame = substeps;
  const Eigen::Isometry3d world_from_camera = test::world_from_camera();
  RopeSim sim(options, controller(law), world_from_camera);
  const int n = options.num_links;
  const double L = options.link_length();
  const Eigen::MatrixX3d target = s_curve(n, L, 0.8, options.radius);
  const Eigen::MatrixX3d target_camera = test::to_camera(world_from_camera, target);
  sim.reset(test::to_camera(world_from_camera, s_curve(n, L, 0.0, options.radius)));
  SShapeRun run;
  const int frames = static_cast<int>(seconds * 30);
  double last_second_sum = 0;
  int last_second_frames = 0;
  for (int f = 1; f <= frames; ++f) {
    sim.step(target_camera, {}, f * kFrameUs);
    const Eigen::MatrixX3d nodes = sim.nodes_world();
    run.all_finite = run.all_finite && nodes.allFinite() && sim.nodes().allFinite();
    const double error = mean_node_error(nodes, target);
    const double t = f / 30.0;
    if (run.convergence_s < 0 && error < 0.005) run.convergence_s = t;
    if (run.diverged_at_s < 0 && !(error < 0.5)) run.diverged_at_s = t;
    if (t > 2) run.max_late_error_m = std::max(run.max_late_error_m, error);
    if (f > frames - 30) {
      last_second_sum += error;
      ++last_second_frames;
    }
    run.min_height_m = std::min(run.min_height_m, nodes.col(2).minCoeff());
    if (t > 1) run.max_kinetic_energy = std::max(run.max_kinetic_energy, sim.kinetic_energy());
    if (run.diverged_at_s > 0) break;
  }
  run.steady_error_m = last_second_frames ? last_second_sum / last_second_frames : 1e9;
  return run;
}

std::string describe(const char* what, const SShapeRun& r) {
  std::ostringstream os;
  os << what << ": converged (<5 mm) at " << r.convergence_s << " s, steady error " << r.steady_error_m * 1e3
     << " mm, worst after 2 s " << r.max_late_error_m * 1e3 << " mm, lowest node " << r.min_height_m * 1e3
     << " mm, max KE after 1 s " << r.max_kinetic_energy << " J";
  if (r.diverged_at_s > 0) os << ", DIVERGED at " << r.diverged_at_s << " s";
  return os.str();
}

// An S-shaped target sliding sideways across the table at `speed` (after 1 s at rest); nodes
// with index < frozen_nodes stay where they are and are flagged invalid (occluded).
struct MovingRun {
  double mean_error_m = 0;  ///< mean node error over the last second of motion
  double lag_m = 0;  ///< mean along-motion offset target − sim over that second
  double min_height_m = 1e9;
  double max_segment_error_m = 0;
  double max_kinetic_energy = 0;
  bool all_finite = true;
};

MovingRun run_moving(ControlLaw law, int substeps, double speed, int frozen_nodes) {
  RopeSimOptions options;
  options.substeps_per_frame = substeps;
  const Eigen::Isometry3d world_from_camera = test::world_from_camera();
  RopeSim sim(options, controller(law), world_from_camera);
  const int n = options.num_links;
  const double L = options.link_length();
  const Eigen::Vector3d direction = Eigen::Vector3d::UnitY();
  const Eigen::MatrixX3d start = s_curve(n, L, 0.5, options.radius);
  sim.reset(test::to_camera(world_from_camera, start));
  std::vector<bool> valid(n + 1, true);
  for (int i = 0; i < frozen_nodes; ++i) valid[static_cast<size_t>(i)] = false;
  MovingRun run;
  const int rest_frames = 30, moving_frames = kMovingFrames;
  double error_sum = 0, lag_sum = 0;
  int count = 0;
  for (int f = 1; f <= rest_frames + moving_frames; ++f) {
    const double moving_s = std::max(0, f - rest_frames) / 30.0;
    Eigen::MatrixX3d target = start.rowwise() + (speed * moving_s * direction).transpose();
    target.topRows(frozen_nodes) = start.topRows(frozen_nodes);
    sim.step(test::to_camera(world_from_camera, target), frozen_nodes ? valid : std::vector<bool>{}, f * kFrameUs);
    const Eigen::MatrixX3d nodes = sim.nodes_world();
    run.all_finite = run.all_finite && nodes.allFinite();
    run.min_height_m = std::min(run.min_height_m, nodes.col(2).minCoeff());
    run.max_segment_error_m = std::max(run.max_segment_error_m, max_segment_length_error(nodes, L));
    run.max_kinetic_energy = std::max(run.max_kinetic_energy, sim.kinetic_energy());
    if (f > rest_frames + moving_frames - 30) {
      const auto free_rows = nodes.bottomRows(n + 1 - frozen_nodes);
      const auto free_target = target.bottomRows(n + 1 - frozen_nodes);
      error_sum += (free_rows - free_target).rowwise().norm().mean();
      lag_sum += ((free_target - free_rows) * direction).mean();
      ++count;
    }
  }
  run.mean_error_m = error_sum / count;
  run.lag_m = lag_sum / count;
  return run;
}

ChainConfiguration trajectory(double t, int num_links, Eigen::VectorXd* u, Eigen::VectorXd* du) {
  const double w = 1.5;  // rad/s of the base circle
  const double yaw_rate = 0.5;
  ChainConfiguration q;
  q.base_position = Eigen::Vector3d(0.1 * std::sin(w * t), 0.1 * std::cos(w * t), 0.3);
  q.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rate * t, Eigen::Vector3d::UnitZ()));
  const int joints = 2 * (num_links - 1);
  q.joint_angles.resize(joints);
  u->resize(6 + joints);
  du->resize(6 + joints);
  u->head<3>() = Eigen::Vector3d(0, 0, yaw_rate);  // body frame = world z for a yaw-only base
  du->head<3>().setZero();
  u->segment<3>(3) = Eigen::Vector3d(0.1 * w * std::cos(w * t), -0.1 * w * std::sin(w * t), 0);
  du->segment<3>(3) = Eigen::Vector3d(-0.1 * w * w * std::sin(w * t), -0.1 * w * w * std::cos(w * t), 0);
  for (int j = 0; j < joints; ++j) {
    const double a = j % 2 == 0 ? 0.15 : 0.08, f = j % 2 == 0 ? 2.0 : 1.3, phase = 0.1 * j;
    q.joint_angles(j) = a * std::sin(f * t + phase);
    (*u)(6 + j) = a * f * std::cos(f * t + phase);
    (*du)(6 + j) = -a * f * f * std::sin(f * t + phase);
  }
  return q;
}

}  // namespace

TEST_CASE("FL: the simulated q tracks a trajectory the chain can follow exactly", "[simulation]") {
  // In the air (no table contact), gravity on: eq. (2)'s closed loop is linear in the error, so the
  // error decays to ~0 however the trajectory moves; PD at the same gains keeps a tracking error.
  RopeSimOptions options;
  options.table_enabled = false;
  options.substeps_per_frame = kTrajectorySubsteps;
  const double h = options.time_step();
  double fl_final = 0, pd_final = 0, initial = 0, fl_joint_final = 0;
  for (ControlLaw law : {ControlLaw::kFeedbackLinearization, ControlLaw::kPd}) {
    RopeSim sim(options, controller(law), Eigen::Isometry3d::Identity());
    Eigen::VectorXd u, du;
    ChainConfiguration q0 = trajectory(0, options.num_links, &u, &du);
    ChainConfiguration start = q0;
    start.base_position += Eigen::Vector3d(0.01, -0.005, 0.005);  // initial error ~1 cm
    sim.reset(chain_nodes(start, options.link_length()));
    initial = mean_node_error(sim.nodes_world(), chain_nodes(q0, options.link_length()));
    double error = 0, joint_error = 0;
    const int steps = static_cast<int>(kTrajectoryS / h);
    for (int k = 0; k < steps; ++k) {
      const ChainConfiguration q_d = trajectory(k * h, options.num_links, &u, &du);
      const SimStatus status = sim.step_generalized(q_d, u, du, h);
      REQUIRE(status.ok());
      const ChainConfiguration q_next = trajectory((k + 1) * h, options.num_links, &u, &du);
      error = mean_node_error(sim.nodes_world(), chain_nodes(q_next, options.link_length()));
      joint_error = (sim.configuration().joint_angles - q_next.joint_angles).cwiseAbs().maxCoeff();
      if (law == ControlLaw::kFeedbackLinearization && k * h > 1.5) CHECK(error < kTrajectoryTolerance);
    }
    (law == ControlLaw::kFeedbackLinearization ? fl_final : pd_final) = error;
    if (law == ControlLaw::kFeedbackLinearization) fl_joint_final = joint_error;
  }
  WARN("exact trajectory (in the air, gravity on): initial mean node error "
       << initial * 1e3 << " mm; after " << kTrajectoryS << " s FL " << fl_final * 1e3 << " mm (max joint-angle error "
       << fl_joint_final << " rad), PD " << pd_final * 1e3 << " mm");
  CHECK(fl_final < 0.04 * initial);  // 0.6 % at h = 2 ms (Release), 3 % at h = 8 ms (Debug)
  CHECK(fl_joint_final < 1e-2);
  CHECK(pd_final > 10 * fl_final);
}

TEST_CASE("FL converges from a straight rope to an S on the table and stays stable", "[simulation]") {
  const RopeSimOptions defaults;
  const SShapeRun fl = run_s_shape(ControlLaw::kFeedbackLinearization, defaults.substeps_per_frame, kLongHoldS);
  WARN(describe("FL, default sub-steps", fl) << " (" << kLongHoldS << " s)");
  CHECK(fl.all_finite);
  CHECK(fl.diverged_at_s < 0);
  CHECK(fl.convergence_s > 0);
  CHECK(fl.convergence_s <= 1.0);
  CHECK(fl.max_late_error_m < 0.001);
  CHECK(fl.min_height_m > defaults.radius - 0.001);
  CHECK(fl.max_kinetic_energy < 1e-4);

  // PD at the same gains and the same step diverges (the velocity-product terms that FL cancels
  // are left to Bullet's explicit integrator); at 4× the sub-steps it is stable but keeps the
  // friction dead band as a steady error.
  const SShapeRun pd_same_step = run_s_shape(ControlLaw::kPd, defaults.substeps_per_frame, kCompareS);
  const SShapeRun pd = run_s_shape(ControlLaw::kPd, 4 * defaults.substeps_per_frame, kCompareS);
  const SShapeRun fl_fine = run_s_shape(ControlLaw::kFeedbackLinearization, 4 * defaults.substeps_per_frame, kCompareS);
  WARN(describe("PD, default sub-steps", pd_same_step));
  WARN(describe("PD, 4x sub-steps", pd));
  WARN(describe("FL, 4x sub-steps", fl_fine));
  CHECK(fl_fine.convergence_s <= 1.0);
  CHECK(pd.diverged_at_s < 0);
  CHECK(pd.steady_error_m > fl_fine.steady_error_m + 0.0005);  // measurably worse
  CHECK((pd_same_step.diverged_at_s > 0 || pd_same_step.steady_error_m > fl.steady_error_m + 0.0005));
}

TEST_CASE("A target moving at 0.3 m/s is followed and FL lags less than PD", "[simulation]") {
  const RopeSimOptions defaults;
  const MovingRun fl = run_moving(ControlLaw::kFeedbackLinearization, defaults.substeps_per_frame, 0.3, 0);
  const MovingRun fl_fine = run_moving(ControlLaw::kFeedbackLinearization, 4 * defaults.substeps_per_frame, 0.3, 0);
  const MovingRun pd = run_moving(ControlLaw::kPd, 4 * defaults.substeps_per_frame, 0.3, 0);
  auto text = [](const char* what, const MovingRun& r) {
    std::ostringstream os;
    os << what << ": mean error " << r.mean_error_m * 1e3 << " mm, lag " << r.lag_m * 1e3 << " mm ("
       << r.lag_m / 0.3 * 1e3 << " ms), lowest node " << r.min_height_m * 1e3 << " mm";
    return os.str();
  };
  WARN(text("FL, default sub-steps", fl) << "\n"
                                         << text("FL, 4x sub-steps", fl_fine) << "\n"
                                         << text("PD, 4x sub-steps", pd));
  CHECK(fl.all_finite);
  CHECK(fl.mean_error_m < 0.01);
  CHECK(std::abs(fl_fine.lag_m) < std::abs(pd.lag_m));
  CHECK(fl.min_height_m > defaults.radius - 0.001);
}

TEST_CASE("With 30 % of the target frozen (occluded) the free part stays physical", "[simulation]") {
  const RopeSimOptions defaults;
  const int frozen = static_cast<int>(0.3 * (defaults.num_links + 1));  // 15 of 51 nodes
  for (ControlLaw law : {ControlLaw::kFeedbackLinearization}) {
    const MovingRun run = run_moving(law, defaults.substeps_per_frame, 0.3, frozen);
    WARN(name(law) << " with " << frozen << " frozen nodes: free-part error " << run.mean_error_m * 1e3
                   << " mm, lowest node " << run.min_height_m * 1e3 << " mm, worst segment-length error "
                   << run.max_segment_error_m << " m, max KE " << run.max_kinetic_energy << " J");
    CHECK(run.all_finite);
    CHECK(run.min_height_m > defaults.radius - 0.001);  // no penetration of the table
    CHECK(run.max_segment_error_m < 1e-9);  // segment lengths exact
    CHECK(run.max_kinetic_energy < 0.5 * 0.1 * 0.5 * 0.5);  // below a 0.1 kg rope at 0.5 m/s
  }
}

TEST_CASE("Bad targets are rejected or clamped and the sim stays finite", "[simulation]") {
  RopeSimOptions options;
  const Eigen::Isometry3d world_from_camera = test::world_from_camera();
  RopeSim sim(options, controller(ControlLaw::kFeedbackLinearization), world_from_camera);
  const int n = options.num_links;
  const double L = options.link_length();
  const Eigen::MatrixX3d rest = s_curve(n, L, 0.5, options.radius);
  sim.reset(test::to_camera(world_from_camera, rest));
  int64_t utime = 0;
  auto step_world = [&](const Eigen::MatrixX3d& world, const std::vector<bool>& valid = {}) {
    utime += kFrameUs;
    return sim.step(test::to_camera(world_from_camera, world), valid, utime);
  };
  Eigen::MatrixX3d bad = rest;
  bad(10, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK(step_world(bad).target == SimStatus::Target::kRejectedNonFinite);
  Eigen::MatrixX3d deep = rest;
  deep.col(2).array() -= 0.3;
  CHECK(step_world(deep).target == SimStatus::Target::kRejectedBelowTable);
  Eigen::MatrixX3d shallow = rest;
  shallow.col(2).array() -= 0.01;
  const SimStatus clamped = step_world(shallow);
  CHECK(clamped.target == SimStatus::Target::kAccepted);
  CHECK(clamped.clamped_below_table == n + 1);
  utime += kFrameUs;
  CHECK(sim.step(Eigen::MatrixX3d::Zero(7, 3), {}, utime).target == SimStatus::Target::kRejectedNonFinite);
  CHECK(step_world(rest, std::vector<bool>(3, true)).target == SimStatus::Target::kRejectedNonFinite);
  // A huge jump (1 m in one frame) and an absurd bend: bounded forces, no explosion.
  const Eigen::MatrixX3d far = rest.rowwise() + Eigen::RowVector3d(1.0, 0.5, 0.0);
  const SimStatus jump = step_world(far);
  CHECK(jump.jump_reset);
  double max_ke = 0;
  for (int f = 0; f < 120; ++f) {  // 4 s
    Eigen::MatrixX3d wild = far;
    if (f % 10 == 0) wild.row(25) += Eigen::RowVector3d(0, 0, 0.3);  // spikes
    step_world(wild);
    REQUIRE(sim.nodes().allFinite());
    REQUIRE(sim.node_velocities().allFinite());
    max_ke = std::max(max_ke, sim.kinetic_energy());
  }
  WARN("after a 1.1 m jump: max KE " << max_ke << " J, mean error after 4 s "
                                     << mean_node_error(sim.nodes_world(), far) * 1e3 << " mm");
  CHECK(max_ke < 0.5);  // bounded: below a 0.1 kg rope at 3 m/s
  // The simulated table lies table_clearance below the estimated one; the contact solve leaves
  // a fraction of a millimetre of penetration.
  CHECK(sim.nodes_world().col(2).minCoeff() > options.radius - options.table_clearance - 0.0005);
  CHECK(mean_node_error(sim.nodes_world(), far) < 0.05);
}

TEST_CASE("Table contacts are solved only when the rope presses into the table", "[simulation]") {
  // FL cancels gravity, so a rope following targets on the table surface needs no contact force:
  // with the clearance no contact becomes a constraint (the Bullet step's set-up cost is gone);
  // with Bullet's default (clearance 0) every node's contact does. PD does not cancel gravity: the
  // rope rests on the lowered table with its contacts solved, at most the clearance below z = r.
  const Eigen::Isometry3d world_from_camera = test::world_from_camera();
  auto hold = [&](ControlLaw law, double clearance, int substeps, double* min_height) {
    RopeSimOptions options;
    options.table_clearance = clearance;
    options.substeps_per_frame = substeps;
    RopeSim sim(options, controller(law), world_from_camera);
    const Eigen::MatrixX3d target = s_curve(options.num_links, options.link_length(), 0.5, options.radius);
    sim.reset(test::to_camera(world_from_camera, target));
    SimStatus status;
    *min_height = 1e9;
    for (int f = 1; f <= 60; ++f) {
      status = sim.step(test::to_camera(world_from_camera, target), {}, f * kFrameUs);
      if (f > 30) *min_height = std::min(*min_height, sim.nodes_world().col(2).minCoeff());
    }
    return status.table_contacts;
  };
  const RopeSimOptions defaults;
  double min_height = 0;
  CHECK(hold(ControlLaw::kFeedbackLinearization, defaults.table_clearance, 1, &min_height) == 0);
  CHECK(min_height > defaults.radius - 0.5 * defaults.table_clearance);
  CHECK(hold(ControlLaw::kFeedbackLinearization, 0.0, 1, &min_height) > defaults.num_links / 2);
  CHECK(hold(ControlLaw::kPd, defaults.table_clearance, 8, &min_height) > defaults.num_links / 2);
  CHECK(min_height > defaults.radius - defaults.table_clearance - 1e-4);
  CHECK(min_height < defaults.radius);  // resting on the lowered plane, not floating
}

TEST_CASE("The sim advances by the frame timestamps", "[simulation]") {
  RopeSimOptions options;
  RopeSim sim(options, controller(ControlLaw::kFeedbackLinearization), Eigen::Isometry3d::Identity());
  const Eigen::MatrixX3d rest = s_curve(options.num_links, options.link_length(), 0.3, options.radius);
  sim.reset(rest);
  const double h = options.time_step();
  CHECK(sim.step(rest, {}, 1'000'000).substeps == options.substeps_per_frame);  // first: nominal
  CHECK(sim.step(rest, {}, 1'000'000 + 2 * kFrameUs).substeps == 2 * options.substeps_per_frame);
  CHECK(sim.step(rest, {}, 1'000'000 + 2 * kFrameUs).substeps == 0);  // repeated timestamp
  const SimStatus gap = sim.step(rest, {}, 10'000'000);  // 9 s gap: clamped
  CHECK(gap.advanced == Approx(options.max_frame_gap).margin(h));
  // 3 frame periods (the first nominal, then two), a repeated stamp, then the clamped gap.
  CHECK(sim.sim_time() == Approx(3 * options.substeps_per_frame * h + options.max_frame_gap).margin(h));
}

TEST_CASE("Same inputs give bit-identical states", "[simulation]") {
  RopeSimOptions options;
  const Eigen::Isometry3d world_from_camera = test::world_from_camera();
  auto run = [&]() {
    RopeSim sim(options, controller(ControlLaw::kFeedbackLinearization), world_from_camera);
    const Eigen::MatrixX3d start = s_curve(options.num_links, options.link_length(), 0.4, options.radius);
    sim.reset(test::to_camera(world_from_camera, start));
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0, 0.002);
    std::vector<Eigen::MatrixX3d> states;
    for (int f = 1; f <= kDeterminismFrames; ++f) {
      Eigen::MatrixX3d target = start.rowwise() + Eigen::RowVector3d(0, 0.01 * f / 3.0, 0);
      for (Eigen::Index i = 0; i < target.size(); ++i) target.data()[i] += noise(rng);
      sim.step(test::to_camera(world_from_camera, target), {}, f * kFrameUs + (f % 3));
      states.push_back(sim.nodes());
      states.push_back(sim.node_velocities());
    }
    return states;
  };
  const auto a = run();
  const auto b = run();
  REQUIRE(a.size() == b.size());
  for (size_t i = 0; i < a.size(); ++i) REQUIRE((a[i].array() == b[i].array()).all());
}

TEST_CASE("Invalid options are refused at construction", "[simulation]") {
  RopeSimOptions options;
  options.radius = 0.02;  // thicker than half a 2 cm link
  CHECK_THROWS_AS(RopeSim(options, ControllerOptions{}, Eigen::Isometry3d::Identity()), std::invalid_argument);
  ControllerOptions bad_gain;
  bad_gain.kp = -1;
  CHECK_THROWS_AS(RopeSim(RopeSimOptions{}, bad_gain, Eigen::Isometry3d::Identity()), std::invalid_argument);
  Eigen::Isometry3d skewed = Eigen::Isometry3d::Identity();
  skewed.linear()(0, 1) = 0.5;
  CHECK_THROWS_AS(RopeSim(RopeSimOptions{}, ControllerOptions{}, skewed), std::invalid_argument);
  RopeSim sim(RopeSimOptions{}, ControllerOptions{}, Eigen::Isometry3d::Identity());
  CHECK_THROWS_AS(sim.reset(Eigen::MatrixX3d::Zero(3, 3)), std::invalid_argument);
}

TEST_CASE("Bullet's allocations that cannot be met throw bad_alloc instead of returning NULL", "[simulation]") {
  // Bullet writes through what btAlignedAlloc returns; with its default allocator a failed malloc
  // under `ulimit -v` was a segfault in btDefaultCollisionConfiguration. The simulation installs
  // one that throws (the daemon then exits 71).
  CHECK_THROWS_AS(btAlignedAlloc(size_t{1} << 62, 16), std::bad_alloc);
  CHECK_THROWS_AS(b3AlignedAlloc(size_t{1} << 62, 16), std::bad_alloc);  // Bullet3Common's, for the inverse dynamics
  void* p = btAlignedAlloc(100, 16);
  REQUIRE(p != nullptr);
  CHECK(reinterpret_cast<uintptr_t>(p) % 16 == 0);
  btAlignedFree(p);
}

namespace {
// A rope hanging in the air as a U in the world xz plane: heading from −1.2 to +1.2 rad (a
// circular arc 0.27 m deep), its ends `height` above the table, moved up by `lift_speed`.
Eigen::MatrixX3d hanging_u(int num_links, double link_length, double height) {
  Eigen::MatrixX3d nodes(num_links + 1, 3);
  Eigen::Vector3d p(0, 0, height);
  nodes.row(0) = p.transpose();
  for (int k = 0; k < num_links; ++k) {
    const double heading = -1.2 + 2.4 * (k + 0.5) / num_links;
    p += link_length * Eigen::Vector3d(std::cos(heading), 0, std::sin(heading));
    nodes.row(k + 1) = p.transpose();
  }
  const double mid_x = 0.5 * (nodes(0, 0) + nodes(num_links, 0));
  nodes.col(0).array() -= mid_x;
  return nodes;
}
}  // namespace

TEST_CASE("FL holds a rope hanging in the air and follows it lifted at 1 m/s", "[simulation]") {
  RopeSimOptions options;
  options.substeps_per_frame = GENERATE(1, 2);
  const Eigen::Isometry3d world_from_camera = test::world_from_camera();
  RopeSim sim(options, controller(ControlLaw::kFeedbackLinearization), world_from_camera);
  const int n = options.num_links;
  const double L = options.link_length();
  const double height = GENERATE(0.35, 0.27, 0.262);
  const Eigen::MatrixX3d held = hanging_u(n, L, height);
  sim.reset(test::to_camera(world_from_camera, held));
  double worst_hold = 0, worst_lift = 0;
  for (int f = 1; f <= 30; ++f) {
    sim.step(test::to_camera(world_from_camera, held), {}, f * kFrameUs);
    worst_hold = std::max(worst_hold, mean_node_error(sim.nodes_world(), held));
  }
  for (int f = 31; f <= 45; ++f) {
    Eigen::MatrixX3d lifted = held;
    lifted.col(2).array() += 1.0 * (f - 30) / 30.0;
    sim.step(test::to_camera(world_from_camera, lifted), {}, f * kFrameUs);
    worst_lift = std::max(worst_lift, mean_node_error(sim.nodes_world(), lifted));
  }
  WARN(options.substeps_per_frame << " sub-steps, lowest node " << held.col(2).minCoeff() << " m: hanging hold worst "
                                  << worst_hold * 1e3 << " mm, lift worst " << worst_lift * 1e3 << " mm");
  CHECK(worst_hold < 0.005);
  CHECK(worst_lift < 0.02);
}
