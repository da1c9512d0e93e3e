#pragma once
// Internal to ropetrack_synth: the scripted world of one frame (rope centreline spec, boxes) and
// the geometry shared by the renderer, the ground truth and the scene scripts.
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ropetrack::synthetic::detail {

/// BGR albedo, 0..255 per channel (before Lambert shading).
using Albedo = Eigen::Vector3d;

/// An oriented box (arm, hand, occluder, distractor) in the world frame.
struct Box {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns: the box's axes in the world
  Eigen::Vector3d half = Eigen::Vector3d::Constant(0.05);  ///< half extents along its axes, m
  Albedo albedo{150, 150, 150};
  /// A prop stands on the table from the start (shown during the background frames); every other
  /// box is an occluder that the background frames leave out.
  bool prop = false;
};

/// The rope's centreline, parametrised by arc length s ∈ [0, L] so that its length is exact: the
/// planar heading integrates a curvature function, the height follows a lift profile, and every
/// integration step is a unit tangent times ds.
struct RopeSpec {
  std::function<double(double)> curvature;  ///< κ(s), 1/m; positive turns left seen from above
  Eigen::Vector2d mid = Eigen::Vector2d::Zero();  ///< world xy of the midpoint (s = L/2), m
  double mid_heading = 0.0;  ///< rad, tangent direction at the midpoint (0 = world +x)
  double lift_height = 0.0;  ///< m, how far a hand lifts the centreline around lift_s
  double lift_s = 0.5;  ///< held point, as a fraction of the length
  double lift_half_width = 0.12;  ///< m of arc length on each side of the held point
};

/// A robot gripper where a hand is (world frame): its tool centre point is the point the hand
/// holds, `closed` while it holds it (a pushing hand is never closed).
struct GripperPose {
  int id = 0;
  bool closed = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct WorldState {
  bool rope_present = false;
  std::vector<GripperPose> grippers;
  RopeSpec rope;
  /// An explicit rope instead of `rope` when it has at least 2 columns (the physics scenes): the
  /// centreline in the world frame, its points at equal material spacing (point j is the piece of
  /// rope at arc length j·L/(m−1) of the rope at rest, the same piece in every frame), straight in
  /// between. Drawn and sampled like a RopeSpec's centreline; the truth of such a rope counts as
  /// present only while all of it is inside the image (see Scene::render).
  Eigen::Matrix3Xd centreline;
  std::vector<Box> boxes;
};

/// Scene script: the world at time t seconds after the background frames (t < 0 during them).
using Script = std::function<WorldState(double t)>;

/// Centreline samples (steps + 1 points, world frame) of `spec`, each step exactly length/steps
/// long; resting parts at z = radius.
std::vector<Eigen::Vector3d> integrate_centreline(const RopeSpec& spec, double length, double radius, int steps);

/// `steps + 1` samples of an explicit centreline (`WorldState::centreline`), equally spaced in the
/// material parameter: sample k at k/steps of the way from point 0 to point m−1, linear between
/// points. Sample k therefore lies at arc length k·L/steps of the rope at rest.
std::vector<Eigen::Vector3d> sample_material_centreline(const Eigen::Matrix3Xd& points, int steps);

/// Slab test of a ray (origin o, direction d, both in the box's own frame) against an
/// axis-aligned box of half extents `half`. On a hit returns the entry and exit parameters.
inline bool ray_slab(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half, double& t_enter,
                     double& t_exit, int& enter_axis) {
  t_enter = -std::numeric_limits<double>::infinity();
  t_exit = std::numeric_limits<double>::infinity();
  enter_axis = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (std::abs(o[i]) > half[i]) return false;
      continue;
    }
    const double inv = 1.0 / d[i];
    double t1 = (-half[i] - o[i]) * inv;
    double t2 = (half[i] - o[i]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_enter) {
      t_enter = t1;
      enter_axis = i;
    }
    t_exit = std::min(t_exit, t2);
  }
  return t_exit >= std::max(t_enter, 0.0);
}

/// Quintic smoothstep: 0 before t0, 1 after t1, C2 in between (scripted motions start and stop
/// without jerks).
inline double smooth_step(double t0, double t1, double t) {
  if (t <= t0) return 0.0;
  if (t >= t1) return 1.0;
  const double x = (t - t0) / (t1 - t0);
  return x * x * x * (x * (x * 6.0 - 15.0) + 10.0);
}

/// splitmix64: a counter-based generator, so each image row gets its own reproducible stream.
inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace ropetrack::synthetic::detail
