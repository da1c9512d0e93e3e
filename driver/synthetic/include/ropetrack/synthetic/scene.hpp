#pragma once
// Synthetic RGB-D scenes with ground truth: a red rope on a green table seen by a Kinect-like
// camera, scripted rope motion and box occluders, and a depth-noise model. Deterministic.
#include <string>
#include <memory>
#include <ostream>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/grippers.hpp"

namespace ropetrack::synthetic {

/// Ground-truth rope state of one frame, in the camera optical frame (metres).
struct GroundTruth {
  Eigen::MatrixX3d nodes;  ///< 50 nodes (SceneOptions::truth_nodes) by arc length
  std::vector<bool> node_occluded;  ///< node hidden from the camera by an occluder
  double occluded_fraction = 0.0;  ///< fraction of the rope's centreline hidden by occluders
  bool rope_present = false;  ///< false during the background frames / rope out of view
  /// The robot's grippers, one per hand while the hand is in the scene (id = the hand's index),
  /// camera optical frame: the centre point is the point the hand holds, closed while it holds
  /// it (never for a pushing hand); orientation identity. What `synth` writes to grippers.txt.
  std::vector<GripperState> grippers;
};

struct SceneFrame {
  RgbdFrame frame;
  GroundTruth truth;
};

struct SceneOptions {
  int width = 640;
  int height = 480;
  double fps = 30.0;
  int background_frames = 10;  ///< empty-table frames at the start (background capture)
  int truth_nodes = 50;
  double rope_length = 1.0;  ///< m (a family scene draws its own)
  double rope_radius = 0.005;  ///< m (a family scene draws its own)
  bool depth_noise = true;  ///< quantisation, z²-growing noise, invalid pixels at edges
  unsigned seed = 1;  ///< noise seed; the same seed gives the same frames. A family
                      ///< scene's noise seed is its family seed (this one is not used)
  // Added fields (after the fixed API):
  bool color_noise = true;  ///< small per-channel colour noise (about 2 grey levels sigma)
  int frames = 0;  ///< frame count; 0 = the scene's own length. Past their scripted
                   ///< end scenes stay valid (still, or their periodic motion goes on).
};

/// The most frames a scene may have: an hour at 30 Hz. A scene's truth and physics are made for
/// all its frames up front, so `--frames 1e8` would grow memory for hours before a frame is written.
inline constexpr int kMaxSceneFrames = 108000;

/// A scripted scene. Rendering frame i does not depend on having rendered frames before it.
class Scene {
 public:
  /// Names accepted by `make` (e.g. "static", "slow_motion", "arm_over", ...), the fixed scenes.
  static std::vector<std::string> names();
  /// Scene families (docs/synthetic.md, "Scene families"): `make` takes "family:NAME:SEED", a
  /// scene of family NAME drawn at random from SEED (a whole number, 0 to 4294967295). The same
  /// seed gives the same scene, bit for bit.
  static std::vector<std::string> families();
  /// One line on what a family's scenes do; throws std::invalid_argument for an unknown family.
  static std::string family_description(const std::string& family);
  /// Throws std::invalid_argument naming the scene when `name` is unknown (for a family scene:
  /// an unknown family, a malformed name or a bad seed, each named).
  static Scene make(const std::string& name, const SceneOptions& options = {});

  const std::string& name() const;
  const std::string& description() const;
  int frame_count() const;
  int background_frames() const;
  const CameraIntrinsics& intrinsics() const;
  /// Camera pose: the transform from camera optical frame to table/world frame (z up, table z=0).
  const Eigen::Isometry3d& camera_to_world() const;
  /// The rope's length and radius, m: the options' for the fixed scenes, drawn for a family scene.
  double rope_length() const;
  double rope_radius() const;
  /// What a family scene drew (name, value as text), in draw order; empty for the fixed scenes.
  const std::vector<std::pair<std::string, std::string>>& parameters() const;
  SceneFrame render(int index) const;
  /// render(index).truth without drawing the images (much cheaper).
  GroundTruth truth(int index) const;

  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

 private:
  struct Impl;
  explicit Scene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Writes the `tum:` layout (rgb.txt, depth.txt, rgb/*.png, depth/*.png, camera.yaml with
/// depth_scale) plus groundtruth.txt in the text-track format. Throws std::runtime_error naming the
/// path on I/O failure.
void write_tum(const Scene& scene, const std::string& out_dir);

/// groundtruth_occlusion.txt (docs/design.md, "File formats"), as write_tum writes it: the comment
/// header, then one line per frame with the rope present (`timestamp occluded_fraction b0 ...`).
void write_occlusion_header(std::ostream& out, const Scene& scene);
void write_occlusion_line(std::ostream& out, const SceneFrame& frame);

}  // namespace ropetrack::synthetic
