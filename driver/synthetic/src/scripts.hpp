#pragma once
// Internal to ropetrack_synth: the catalogue of scripted scenes.
#include <optional>
#include <string>
#include <utility>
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

/// How a scene looks and how noisy its camera is. The defaults are every fixed scene's; a scene
/// family draws its own per seed.
struct Look {
  Albedo rope{38, 38, 200};  ///< BGR, before shading: red, hue about 0
  double ambient = 0.45;  ///< Lambert shading: ambient + diffuse · max(0, n·l)
  double diffuse = 0.55;
  double depth_sigma_mm = 1.5;  ///< depth noise σ at 1 m (it grows with z²), mm
};

struct ScriptInfo {
  std::string description;
  int frames = 0;  ///< default length, background frames included
  Script script;
  Look look = {};
  /// Set by scenes that choose them (the families): the rope's length and radius, m, and the noise
  /// seed, in place of the SceneOptions' ones.
  std::optional<double> rope_length = {}, rope_radius = {};
  std::optional<unsigned> noise_seed = {};
  /// What a family scene drew (name, value as text), in draw order; empty for the fixed scenes.
  std::vector<std::pair<std::string, std::string>> parameters = {};
};

/// The intrinsics of the scenes' Kinect-like camera at width × height: Kinect v1's focal length
/// at 640 × 480 (525 px), scaled with the width; the principal point at the centre.
CameraIntrinsics scene_intrinsics(int width, int height);

/// Is the camera-frame point in front of the camera (z ≥ 5 cm) and inside the image, at least
/// margin_px from its border?
bool in_image(const CameraIntrinsics& k, const Eigen::Vector3d& p_camera, double margin_px = 0.0);

std::vector<std::string> script_names();
/// Throws std::invalid_argument naming `name` and listing the valid names.
ScriptInfo make_script(const std::string& name, const SceneOptions& options, const CameraPlacement& camera);

}  // namespace ropetrack::synthetic::detail
