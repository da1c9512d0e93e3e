#pragma once
// Internal to ropetrack_synth: the catalogue of scripted scenes.
#include <string>
#include <vector>

#include "ropetrack/synthetic/scene.hpp"
#include "world.hpp"

namespace ropetrack::synthetic::detail {

/// Where the synthetic camera sits: eye and look-at point in the world (table) frame, metres.
struct CameraPlacement {
  Eigen::Vector3d eye{0.0, -0.6, 0.88};
  Eigen::Vector3d target{0.0, 0.05, 0.0};
};

/// Camera optical frame (x right, y down, z forward) → world, looking from eye at target.
Eigen::Isometry3d look_at(const CameraPlacement& placement);

struct ScriptInfo {
  std::string description;
  int frames = 0;   ///< default length, background frames included
  Script script;
};

std::vector<std::string> script_names();
/// Throws std::invalid_argument naming `name` and listing the valid names.
ScriptInfo make_script(const std::string& name, const SceneOptions& options,
                       const CameraPlacement& camera);

}  // namespace ropetrack::synthetic::detail
