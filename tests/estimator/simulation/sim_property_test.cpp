// Property test (issue 22): the simulated rope cannot run away. Thousands of random target
// sequences of the kinds a tracker feeds it (jumps up to the gate distance, targets stretched
// past the rope's length, lifted, pushed into the table, folded, one end held, registration-like
// jitter), with random unsupported stretches, at 1 and 2 sub-steps of the tracker's 33 ms frame.
// Asserted: node speeds below a hand-moved rope's bound and bounded kinetic energy.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <random>
#include <string>

#include "ropetrack/estimator/simulation/rope_sim.hpp"
#include "sim_test_util.hpp"

using namespace ropetrack::simulation;

namespace {

constexpr int64_t kFrameUs = 33333;
constexpr double kSpeedBound = 5.0;  // m/s: the physical bound for a hand-moved rope
// 20 sequences of 60 frames per kind and sub-step count in the suite (280 in all, about 20 s);
// ROPETRACK_PROPERTY_SEQUENCES=N runs N per kind (docs/simulation.md gives a run of thousands).
#ifdef NDEBUG
constexpr int kDefaultSequencesPerKind = 20;
#else
constexpr int kDefaultSequencesPerKind = 3;
#endif
constexpr int kFrames = 60;

int sequences_per_kind() {
  const char* env = std::getenv("ROPETRACK_PROPERTY_SEQUENCES");
  const int n = env ? std::atoi(env) : 0;
  return n > 0 ? n : kDefaultSequencesPerKind;
}

// Uniform draws from the raw engine output (portable across standard libraries).
struct Draw {
  std::mt19937_64 engine;
  double operator()(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(engine() >> 11) * 0x1.0p-53; }
};

enum class Motion { kJumps, kStretched, kLifted, kPushedIn, kFolded, kEndHeld, kJitter };
constexpr Motion kMotions[] = {Motion::kJumps,  Motion::kStretched, Motion::kLifted, Motion::kPushedIn,
                               Motion::kFolded, Motion::kEndHeld,   Motion::kJitter};
const char* name(Motion m) {
  switch (m) {
    case Motion::kJumps: return "jumps";
    case Motion::kStretched: return "stretched";
    case Motion::kLifted: return "lifted";
    case Motion::kPushedIn: return "pushed into the table";
    case Motion::kFolded: return "folded";
    case Motion::kEndHeld: return "one end held";
    case Motion::kJitter: return "registration-like jitter";
  }
  return "?";
}

// A planar rope on the table with heading θ(s) = yaw + amplitude·sin(2π k s + phase).
Eigen::MatrixX3d random_shape(Draw& draw, int links, double link_length, double radius) {
  const double amplitude = draw(0.0, 1.2), phase = draw(0.0, 2 * M_PI), k = draw(0.5, 2.0), yaw = draw(0.0, 2 * M_PI);
  Eigen::MatrixX3d nodes(links + 1, 3);
  Eigen::RowVector3d p(0, 0, radius);
  nodes.row(0) = p;
  for (int i = 0; i < links; ++i) {
    const double heading = yaw + amplitude * std::sin(2 * M_PI * k * (i + 0.5) / links + phase);
    p += link_length * Eigen::RowVector3d(std::cos(heading), std::sin(heading), 0);
    nodes.row(i + 1) = p;
  }
  Eigen::RowVector3d centre = nodes.colwise().mean();
  centre(2) = 0;
  return nodes.rowwise() - centre;
}

struct Sequence {
  Motion motion;
  Eigen::MatrixX3d base;
  double link_length = 0, radius = 0;
  Eigen::RowVector3d jump = Eigen::RowVector3d::Zero();
  double fold_radius = 0;
  int pivot = 0;
  double heading = 0;
};

// The target of frame f (world frame).
Eigen::MatrixX3d target_at(Sequence& q, Draw& draw, int f) {
  const int n = static_cast<int>(q.base.rows()) - 1;
  const double t = f / 30.0;
  Eigen::MatrixX3d target = q.base;
  switch (q.motion) {
    case Motion::kJumps:  // the whole registration jumps by up to the gate distance every few frames
      if (f % 5 == 0) q.jump += Eigen::RowVector3d(draw(-0.05, 0.05), draw(-0.05, 0.05), draw(0.0, 0.02));
      target.rowwise() += q.jump;
      break;
    case Motion::kStretched:  // 30 % longer than the rope within a second
      for (int i = 0; i <= n; ++i)
        target.row(i) = q.base.row(0) + (1.0 + 0.3 * std::min(1.0, t)) * (q.base.row(i) - q.base.row(0));
      break;
    case Motion::kLifted:  // the middle up to 0.4 m in 1.5 s
      for (int i = 0; i <= n; ++i)
        target(i, 2) += 0.4 * std::min(1.0, t / 1.5) * std::exp(-std::pow((double(i) / n - 0.5) / 0.15, 2));
      break;
    case Motion::kPushedIn:  // 4 cm into the table
      target.col(2).array() -= 0.04 * std::min(1.0, t);
      break;
    case Motion::kFolded: {  // the rope beyond `pivot` bent round a semicircle of 2-6 cm, lifted 2 cm on the way
      const double angle = M_PI * std::min(1.0, t / 1.5);
      Eigen::RowVector3d p = q.base.row(q.pivot);
      for (int i = q.pivot + 1; i <= n; ++i) {
        const double s = (i - q.pivot - 0.5) * q.link_length;
        const double h = q.heading + std::min(s / q.fold_radius, angle);
        p += q.link_length * Eigen::RowVector3d(std::cos(h), std::sin(h), 0);
        target.row(i) = p;
        target(i, 2) = q.radius + 0.02 * std::sin(angle);
      }
      break;
    }
    case Motion::kEndHeld: {  // node 0 held, the far end dragged at 0.6 m/s, 1.2 cm up
      const Eigen::RowVector3d d(0.6 * t * std::cos(q.heading), 0.6 * t * std::sin(q.heading), 0.012);
      for (int i = 0; i <= n; ++i) target.row(i) += std::pow(double(i) / n, 2) * d;
      break;
    }
    case Motion::kJitter: {  // a new smooth error of up to 1 cm plus 2 mm per node, every frame
      const double a = draw(-0.01, 0.01), k = draw(1.0, 4.0), phase = draw(0.0, 2 * M_PI);
      for (int i = 0; i <= n; ++i) {
        const double x = 2 * M_PI * k * i / n + phase;
        target.row(i) += Eigen::RowVector3d(a * std::sin(x) + draw(-0.002, 0.002),
                                            a * std::cos(x) + draw(-0.002, 0.002), draw(-0.002, 0.004));
      }
      break;
    }
  }
  return target;
}

struct Outcome {
  double peak_speed = 0;
  double peak_energy = 0;
  int worst_seed = 0;
};

Outcome run(Motion motion, int substeps, int seeds) {
  Outcome out;
  const Eigen::Isometry3d world_from_camera = test::world_from_camera();
  for (int seed = 1; seed <= seeds; ++seed) {
    Draw draw{std::mt19937_64(static_cast<uint64_t>(seed) * 7919 + static_cast<uint64_t>(motion))};
    RopeSimOptions options;
    options.substeps_per_frame = substeps;
    options.friction = 0.0;  // as the tracker runs it (tracker_simulation_defaults)
    RopeSim sim(options, ControllerOptions{}, world_from_camera);
    Sequence q;
    q.motion = motion;
    q.link_length = options.link_length();
    q.radius = options.radius;
    q.base = random_shape(draw, options.num_links, q.link_length, q.radius);
    q.fold_radius = draw(0.02, 0.06);
    q.pivot = static_cast<int>(draw(0.3, 0.7) * options.num_links);
    const Eigen::RowVector3d along = q.base.row(q.pivot) - q.base.row(q.pivot - 1);
    q.heading = std::atan2(along.y(), along.x());
    sim.reset(test::to_camera(world_from_camera, q.base));
    for (int f = 0; f < kFrames; ++f) {
      // A random unsupported stretch (occluded nodes) on 30 % of the frames.
      std::vector<bool> valid(static_cast<size_t>(options.num_links + 1), true);
      if (draw(0.0, 1.0) < 0.3) {
        const int from = static_cast<int>(draw(0.0, options.num_links));
        const int to = std::min(options.num_links, from + static_cast<int>(draw(0.0, 40.0)));
        for (int i = from; i <= to; ++i) valid[static_cast<size_t>(i)] = false;
      }
      sim.step(test::to_camera(world_from_camera, target_at(q, draw, f)), valid, (f + 1) * kFrameUs);
      const double speed = sim.node_velocities().rowwise().norm().maxCoeff();
      if (!(speed <= out.peak_speed)) {
        out.peak_speed = std::isfinite(speed) ? speed : INFINITY;
        out.worst_seed = seed;
      }
      out.peak_energy = std::max(out.peak_energy, sim.kinetic_energy());
    }
  }
  return out;
}

}  // namespace

TEST_CASE("random target sequences never make the simulated rope run away", "[simulation][property]") {
  const int substeps = GENERATE(1, 2);
  for (const Motion motion : kMotions) {
    const Outcome o = run(motion, substeps, sequences_per_kind());
    INFO(name(motion) << " at " << substeps << " sub-steps: peak node speed " << o.peak_speed << " m/s (seed "
                      << o.worst_seed << "), peak kinetic energy " << o.peak_energy << " J");
    CHECK(o.peak_speed < kSpeedBound);
    // A 0.1 kg rope at the speed bound has 1.25 J.
    CHECK(o.peak_energy < 1.25);
  }
}
