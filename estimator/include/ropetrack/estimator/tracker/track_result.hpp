#pragma once
// What Tracker::step returns for every frame: the published rope state, the recovered cloud, the
// status, and the time each stage took.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ropetrack/estimator/perception/colour_survey.hpp"
#include "ropetrack/estimator/perception/downsample.hpp"
#include "ropetrack/estimator/perception/table_plane.hpp"
#include "ropetrack/estimator/tracker/grasp.hpp"

namespace ropetrack::tracker {

/// Values equal the STATUS_ constants of ropetrack.rope_state_t.
enum class TrackingStatus : int8_t {
  kCapturingBackground = 0,  ///< averaging the first K frames; no state yet
  kInitializing = 1,  ///< background ready, waiting for the rope to be clearly visible
  kTracking = 2,  ///< the whole rope is observed
  kOccluded = 3,  ///< tracking, part of the rope unseen (see node_visible)
  kLost = 4,  ///< registration diverged for several frames; re-initialising
};
const char* to_string(TrackingStatus status);
/// The status of a wire value (rope_state_t.status); false for a value that is none of them.
inline bool tracking_status_from_int(int value, TrackingStatus& status) {
  if (value < 0 || value > static_cast<int>(TrackingStatus::kLost)) return false;
  status = static_cast<TrackingStatus>(value);
  return true;
}

/// What happened to the track on a frame, besides its status (the text is composed at the edge).
enum class TrackEvent : uint8_t {
  kSimulationRestarted = 0,  ///< the simulated rope ran away from the registration: restarted from it
  kStateContradicted = 1,  ///< the image contradicts the state (empty table under it, rope elsewhere)
  kReinitialized = 2,  ///< the track started again from the cloud
  kGripperAttached = 3,  ///< a gripper closed on the rope: it holds a point (TrackResult::attachments)
  kGripperReleased = 4,  ///< a gripper that held the rope opened or went absent
  kNoRopeColour = 5,  ///< no state and no rope-coloured cloud for a while (TrackResult::colour_hint)
};
const char* to_string(TrackEvent event);

/// Without a state and without rope-coloured points for `seconds` of frame time: what colours the
/// camera sees in front of the background, and a segmentation range for the largest of them
/// (docs/design.md, "A rope of another colour"). The survey is taken again once a second.
struct ColourHint {
  double seconds = 0;  ///< frame time since the last frame with enough rope colour
  perception::ColourSurvey survey;
};

/// Running counts since the tracker was made (or reset): what tracker_status_t reports.
struct TrackCounters {
  int64_t simulation_restarts = 0;  ///< TrackEvent::kSimulationRestarted
  int64_t contradictions = 0;  ///< frames with TrackEvent::kStateContradicted
  int64_t initializations = 0;  ///< first initialisation and every re-initialisation
  int64_t attachments = 0;  ///< TrackEvent::kGripperAttached
};

/// Why a simulated state was not trusted (TrackEvent::kSimulationRestarted), measured before the
/// restart.
struct SimulationCheck {
  double peak_speed_m_s = 0;  ///< fastest simulated node
  double divergence_m = 0;  ///< largest distance of a simulated node from its registered one
};

/// The image's verdict on the state (docs/design.md, "A state the image contradicts").
struct StateEvidence {
  double free_fraction = 0;  ///< share of the state's nodes that project onto visible empty table
  double unexplained_fraction = 0;  ///< share of the seen cloud farther than the gate from the state
};

struct StageTime {
  const char* name;  ///< static string: "segmentation", "foreground_mask", "recovery", ...
  double ms = 0;
};

struct TrackResult {
  int64_t utime = 0;
  int64_t sequence = 0;
  TrackingStatus status = TrackingStatus::kCapturingBackground;
  std::string message;  ///< why a frame was skipped / what happened, empty if nothing
  std::vector<TrackEvent> events;  ///< this frame's events, in the order they happened
  TrackCounters counters;  ///< running counts, this frame included
  SimulationCheck simulation_check;  ///< the simulated state against the registration (tracked frames)
  StateEvidence evidence;  ///< the image against the state (tracked frames)
  bool has_state = false;  ///< nodes/velocities hold a rope state
  Eigen::MatrixX3d nodes;  ///< simulated rope: link end points, camera frame, m
  Eigen::MatrixX3d velocities;  ///< m/s
  Eigen::MatrixX3d registered_nodes;  ///< SPR + post-processing, before simulation
  std::vector<uint8_t> node_visible;  ///< 1 where the node has observed cloud points nearby
  std::vector<Attachment> attachments;  ///< the points grippers hold (docs/design.md, "Grippers")
  std::optional<ColourHint> colour_hint;  ///< set while no rope colour is seen (kNoRopeColour)
  double rope_length = 0;  ///< m
  perception::LabeledCloud cloud;  ///< recovered, downsampled cloud
  std::vector<StageTime> timings;  ///< per stage, in pipeline order, plus "total"
  perception::TablePlane table;
};

}  // namespace ropetrack::tracker
