#pragma once
// Accuracy on scene families drawn at random (`ropetrack accuracy --family NAME --seeds A-B`,
// docs/accuracy.md, "Scene families"): each seed's scene family:NAME:SEED through the tracker in
// process, scored against its truth with evaluate_track, and summarised per family.
#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "ropetrack/estimator/tracker/tracker_config.hpp"
#include "ropetrack/offline/evaluation.hpp"

namespace ropetrack::offline {

/// Frames after the rope reappears from 90 % or more hidden (or from out of view) that are not
/// scored: no tracker can know where the rope went meanwhile (issue 22).
inline constexpr int kFramesAfterHidden = 15;
/// A frame with this share of the rope hidden is not scored.
inline constexpr double kHiddenNotScored = 0.9;
/// m: a scored frame published TRACKING or OCCLUDED this far off (node error) broke the status's
/// promise to the planner (issue 22's "no frame over 50 mm").
inline constexpr double kBrokenPromiseError = 0.05;

/// Per frame of a scene (background frames included): is it scored? A frame is not when the rope is
/// out of view (`present` false) or at least kHiddenNotScored hidden after the background, nor
/// the kFramesAfterHidden frames after such a frame.
std::vector<bool> scored_frames(const std::vector<bool>& present, const std::vector<double>& occluded,
                                int background_frames);

/// "A-B" (A <= B) or "A": the seeds A to B; throws std::invalid_argument naming `text` otherwise.
std::pair<unsigned, unsigned> parse_seed_range(const std::string& text);

/// One frame of a scene, for finding out what went wrong (`accuracy --per-frame`).
struct FamilyFrame {
  int frame = 0;
  int status = 0;  ///< tracker::TrackingStatus
  bool present = false;  ///< the whole rope in the image
  bool scored = false;
  double occluded = 0;  ///< the truth's hidden share
  /// With a state and the rope present, m: the published and the registered nodes' error (the
  /// better of the two node orders, resampled as the evaluation does), the largest distance
  /// between a published and its registered node, and the fastest node (m/s). -1: none.
  double error = -1, registered_error = -1, sim_registered = -1, speed = -1;
  /// With a state: the share of its nodes without observed points near them, and the share on
  /// visible empty table (TrackResult::evidence). -1: none.
  double unseen = -1, on_empty_table = -1;
  /// m: the largest distance of a point a gripper holds from that gripper. -1: none held.
  double held = -1;
  std::string message;  ///< the tracker's message, if any
};

struct FamilySceneScore {
  std::string family;
  unsigned seed = 0;
  std::string description;
  double rope_length = 0, rope_radius = 0;  ///< m
  int frames = 0;  ///< scene frames, background included
  int background_frames = 0;
  Evaluation ev;  ///< over the scored frames
  std::array<int, 5> status_counts{};  ///< every frame's tracker status (tracker::TrackingStatus)
  int lost_in_view = 0;  ///< scored frames LOST with the whole rope in view and at most 30 % hidden
  int broken_promises = 0;  ///< scored frames TRACKING or OCCLUDED with a node error over kBrokenPromiseError
  int lost_while_held = 0;  ///< scored frames LOST while a hand (a closed gripper in the truth) holds the rope in view
  int held_frames = 0;  ///< scored frames on which the tracker had a gripper holding the rope
  double worst_held_distance = -1;  ///< m: the largest distance of a held point from its gripper (-1: none held)
  int worst_frame = -1;  ///< scene frame of the largest node error (-1: nothing scored)
  double worst_error = 0;  ///< m
  std::vector<FamilyFrame> per_frame;  ///< every frame, when FamilyRunOptions::per_frame
};

struct FamilyRunOptions {
  std::vector<std::string> families;
  unsigned first_seed = 1, last_seed = 1;
  tracker::TrackerConfig config;
  /// Set rope.radius from each scene (a user knows their rope's radius); rope.length stays as
  /// `config` has it (by default 0: estimated, like a user who did not measure it).
  bool radius_from_scene = true;
  int jobs = 1;  ///< scenes tracked at once, each in its own thread
  int max_frames = 0;  ///< 0: each scene's own length
  bool per_frame = false;  ///< keep FamilySceneScore::per_frame
  /// Give the tracker each frame's gripper states (the truth's: the hands' held points, as a
  /// robot reports its grippers; docs/design.md "Grippers").
  bool grippers = false;
  /// Called after each scene with the scenes done, all of them and the scene's name
  /// ("family:drag:7"); from the jobs' threads, so it must be thread-safe. Empty: none.
  std::function<void(size_t done, size_t total, const std::string& scene)> on_scene_done;
};

/// Tracks and scores every scene; ordered by family (as given), then seed, whatever `jobs`.
/// Throws (the first failing scene's error, naming it) if a scene cannot be made.
std::vector<FamilySceneScore> run_family_scenes(const FamilyRunOptions& options);

/// Markdown: one row per family (seeds; mean of the scenes' mean node errors; the 95th percentile
/// of those means; the worst scene and its mean; the worst frame; frames LOST in view; frames
/// TRACKING or OCCLUDED over kBrokenPromiseError; order flips; mean slip; mean curve error), with
/// its header.
std::string family_table(const std::vector<FamilySceneScore>& scores);
/// Markdown: one row per scene (seed, mean, p95, max, worst frame, T/O/L, LOST in view, flips, ...).
std::string per_scene_table(const std::vector<FamilySceneScore>& scores);
/// Markdown: one row per frame of every scene (FamilyFrame), in mm and m/s.
std::string per_frame_table(const std::vector<FamilySceneScore>& scores);

}  // namespace ropetrack::offline
