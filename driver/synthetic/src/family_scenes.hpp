#pragma once
// Internal to ropetrack_synthetic: scene families drawn at random (docs/synthetic.md, "Scene
// families"). A scene "family:NAME:SEED" is a physics scene (physics_staging.hpp: the RopePhysics
// rope moved by hands) whose rope, look, hands, paths, speeds and props are drawn from SEED with
// std::mt19937_64 and the project's own uniform and normal draws from its raw output, so a seed
// gives the same scene, bit for bit, with any standard library. A draw that fails a check (the
// rope crossing or passing through itself, out of view in more than 5 % of the frames, stretched
// taut between two hands, faster than 3 m/s anywhere, hidden more than its family allows, the
// family's own ranges) is drawn again from the same generator; the draws do not depend on the
// SceneOptions (image size, length, noise).
#include <string>
#include <utility>
#include <vector>

#include "physics_scripts.hpp"
#include "scripts.hpp"

namespace ropetrack::synthetic::detail {

/// What one seed of a family drew, and what its simulated scene measured.
struct FamilyDraw {
  std::string family;
  unsigned seed = 0;
  int attempts = 0;  ///< draws made until one passed every check (1: the first)
  std::string shape;  ///< starting shape: straight, arc, u, s or loop
  double length = 0;  ///< m (whole millimetres)
  double radius = 0;  ///< m (tenths of a millimetre)
  double hue_deg = 0;  ///< the rope's colour before shading: hue in degrees, in (-180, 180]
  double saturation = 0;  ///< HSV saturation, 0..1
  double brightness = 0;  ///< HSV value, 0..1
  Look look;  ///< the rope's BGR albedo, the lighting levels, the depth noise
  int hands = 0;  ///< hands that grasp or push the rope
  double hand_speed = 0;  ///< fastest speed of a held point, m/s (from the grasp targets)
  double lift = 0;  ///< highest a held point is lifted above where it lay, m
  double hidden_max = 0;  ///< largest share of the rope hidden by boxes in one frame
  double in_view = 0;  ///< share of the frames with all of the rope in the image
  double closest = 0;  ///< smallest distance between rope pieces ≥ 12 cm apart along it, m
  int frames = 0;  ///< scene length, background frames included
  /// The family's own draws and measures, in draw order (e.g. "speed", "cover", "gap_min").
  std::vector<std::pair<std::string, double>> values;
  /// The value named `key`; throws std::out_of_range naming it.
  double at(const std::string& key) const;
};

struct FamilyScene {
  PhysicsScene physics;
  FamilyDraw draw;
};

/// The families, in catalogue order: drag, pull, lift, fold, push, cover, grasp_occluded,
/// distractor, still.
std::vector<std::string> family_names();
/// One line on what a family's scenes do; throws std::invalid_argument for an unknown family.
std::string family_description(const std::string& family);
/// True for a name that starts with "family:" (whether or not the rest is valid).
bool is_family_scene(const std::string& name);

/// The scene "family:NAME:SEED". Throws std::invalid_argument naming the input for a name that is
/// not of that form, an unknown family (listing the families) or a seed that is not a whole
/// number in [0, 4294967295]; std::runtime_error if no draw passes the checks.
FamilyScene make_family_scene(const std::string& name, const SceneOptions& options, const CameraPlacement& camera);
/// The same as a script (with the drawn rope, look, noise seed and parameters), for Scene::make.
ScriptInfo make_family_script(const std::string& name, const SceneOptions& options, const CameraPlacement& camera);

}  // namespace ropetrack::synthetic::detail
