#pragma once
// Internal to ropetrack_synthetic: staging a physics scene. The rope is laid on the table along a
// smooth centreline and settled; hands grasp material points and move them along smooth paths
// (quintic smooth steps between rests, motions at a stated speed that ramp up and down, Cruise);
// run() simulates it all once and turns it into a script. Shared by the fixed physics scenes
// (physics_scripts.cpp) and the scene families drawn at random (family_scenes.cpp).
//
// World frame as in scripts.cpp: table z = 0, x to the camera's right, y away from it; times t in
// seconds after the background frames.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "physics_scripts.hpp"
#include "rope_physics.hpp"

namespace ropetrack::synthetic::detail {

inline constexpr int kSettleFrames = 30;  ///< the laid-down rope rests 1 s before the first frame
inline constexpr int kInitialSteps = 400;  ///< integration steps of the starting centreline

// Hands, drawn as the scripted hand_move scene draws its hand: a light grey glove box on top of the
// held point and a blue sleeve beam from it towards the elbow.
inline const Eigen::Vector3d kGloveHalf(0.045, 0.04, 0.02);
inline constexpr double kForearmLength = 0.40;
inline constexpr double kForearmHalfSection = 0.035;
// A pushing hand: a finger box standing on the table behind the pushed point, the glove (palm)
// above and behind it.
inline const Eigen::Vector3d kFingerHalf(0.03, 0.01, 0.02);  // along the push, across it, up

struct Ctx {
  SceneOptions options;
  CameraPlacement camera;
  double length() const { return options.rope_length; }
  double radius() const { return options.rope_radius; }
};

/// Target of a grasped point for t in [t_grasp, t_release], given where the point lay when it was
/// grasped (p0): path(t_grasp, p0) = p0.
using GraspPath = std::function<Eigen::Vector3d(double t, const Eigen::Vector3d& p0)>;

struct Hand {
  double s = 0;  ///< material point to grasp (arc length), m
  double t_grasp = 1.0, t_release = 2.0;
  double approach = 1.0, leave = 0.8;  ///< s: the hand moves in before t_grasp, out after t_release
  Eigen::Vector3d arm = Eigen::Vector3d(0.0, 0.5, 0.85).normalized();  ///< unit, hand → elbow
  double reach = 0.8;  ///< m along `arm` from the grasp where the hand comes from / goes to
  double yaw = 0;  ///< glove yaw, rad
  bool push = false;  ///< a finger pushing along push_dir instead of a grip from above
  Eigen::Vector2d push_dir = Eigen::Vector2d::UnitY();
  double forearm = kForearmLength;  ///< length of the sleeve beam, m
  double sleeve = kForearmHalfSection;  ///< its half section, m
  GraspPath path;
};

struct Staged {
  std::string description;
  int frames = 0;  ///< default length, background frames included
  RopePhysics rope;
  double settle_speed = 0;
  std::vector<Hand> hands;
  std::function<std::vector<Box>(double t)> props;  ///< boxes other than the hands
};

/// The rope laid on the table along `spec`'s centreline and settled.
Staged stage(const Ctx& c, const RopeSpec& spec, std::string description, int frames);

/// A motion along a path at a stated speed: from rest at t0 the speed rises to `speed` over `ramp`
/// seconds (a smooth step), stays there, and falls back to rest over `ramp` seconds, having covered
/// `distance` at end() = t0 + distance / speed + ramp.
struct Cruise {
  double t0 = 0, distance = 0, speed = 1, ramp = 0.5;
  double end() const { return t0 + distance / speed + ramp; }
  double at(double t) const;
};

/// Point at arc length s along a circular arc in the table plane that leaves `from` with heading
/// `heading` (rad from +x) and curvature `kappa` (1/m, positive turns left).
Eigen::Vector2d arc(const Eigen::Vector2d& from, double heading, double kappa, double s);

/// 0 before up0, rising to 1 over [up0, up1], back to 0 over [down0, down1] (smooth steps).
double bump(double t, double up0, double up1, double down0, double down1);

struct Waypoint {
  double t;
  Eigen::Vector3d p;
};

/// Rests at each waypoint, a smooth step from one to the next in between.
Eigen::Vector3d through(const std::vector<Waypoint>& w, double t);

double heading_of(const Eigen::Vector3d& d);
/// Tangent heading of the settled rope at particle i (towards higher s).
double rope_heading(const RopePhysics& rope, int i);
int particle_at(const RopePhysics& rope, double s);

/// Boxes of a hand holding the point q (world), shifted by `offset` (approach and leave).
void draw_hand(const Hand& hand, const Eigen::Vector3d& q, const Eigen::Vector3d& offset, double radius,
               std::vector<Box>& boxes);

/// Simulates the staged scene and turns it into a script.
PhysicsScene run(Staged st, const Ctx& c);

}  // namespace ropetrack::synthetic::detail
