#pragma once
// Internal to ropetrack_synthetic: the physics scenes. Their rope is not scripted: it is a
// RopePhysics rope (rope_physics.hpp, a different model from the tracker's Bullet chain) laid on
// the table from a smooth centreline and settled, then moved by hands that grasp material points
// and carry them along smooth paths. The whole run is simulated when the scene is made, so a frame
// is a lookup and rendering frame i does not depend on the frames rendered before it. Each frame's
// world has the particles as an explicit centreline (WorldState::centreline) and the hands (glove
// and sleeve boxes, as the scripted arm scenes draw them) where the grasps are.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scripts.hpp"

namespace ropetrack::synthetic::detail {

/// One grasp of a physics scene as simulated. Script frame j is at t = j / fps after the
/// background frames.
struct GraspRecord {
  double s = 0;  ///< arc length of the grasped material point, snapped to a particle, m
  int grasp_frame = 0;  ///< first script frame at which the hand holds the point
  int release_frame = 0;  ///< last script frame at which it holds it
  /// World position of the grasped point (the hand's target, where the grasp pins it), one per
  /// frame grasp_frame..release_frame.
  std::vector<Eigen::Vector3d> target;
  bool push = false;  ///< a pushing finger, not a grip: its gripper is never closed
};

struct PhysicsScene {
  ScriptInfo info;
  std::vector<GraspRecord> grasps;
  std::vector<Eigen::Matrix3Xd> particles;  ///< world particle positions per script frame
  long taut_substeps = 0;  ///< RopePhysics::taut_substeps() at the end of the run (0: never taut)
  double settle_speed = 0;  ///< largest particle speed after the initial settling, m/s
};

/// Names of the physics scenes, in catalogue order.
std::vector<std::string> physics_script_names();
bool is_physics_script(const std::string& name);

/// Simulates the scene for max(1, frames − background frames) script frames (frames: the
/// options' count, or the scene's own length when that is 0). Past the end of its choreography a
/// scene's rope lies still. Throws std::invalid_argument for a name that is not a physics scene.
PhysicsScene make_physics_scene(const std::string& name, const SceneOptions& options, const CameraPlacement& camera);

}  // namespace ropetrack::synthetic::detail
