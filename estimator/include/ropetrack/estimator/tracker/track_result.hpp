#pragma once
// What Tracker::step returns for every frame: the published rope state, the recovered cloud, the
// status, and the time each stage took.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ropetrack/estimator/perception/colour_survey.hpp"
#include "ropetrack/estimator/perception/downsample.hpp"
#include "ropetrack/estimator/perception/front_end.hpp"
#include "ropetrack/estimator/perception/table_plane.hpp"
#include "ropetrack/estimator/registration/status.hpp"
#include "ropetrack/estimator/simulation/rope_sim.hpp"
#include "ropetrack/estimator/tracker/end_anchor.hpp"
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
  kSimulationSuspended = 6,  ///< the rope is lifted: the registered nodes are published (tracking.sim_max_height)
  kSimulationResumed = 7,  ///< the rope lies down again: the simulation restarted from the registration
  kSimulationUnavailable = 8,  ///< no simulation could be made (TrackResult::simulation): registered nodes published
  kTrackLost = 9,  ///< the state was dropped: tracking.lost_frames bad frames in a row
  kEndSlid = 10,  ///< end anchoring slid the nodes along the rope (TrackResult::end_slide.slide)
  kEndsHeld = 11,  ///< neither end seen: the prior's places along the rope were kept (end_slide.held)
};
inline constexpr int kNumTrackEvents = 12;
const char* to_string(TrackEvent event);  ///< a short phrase, for text
const char* event_name(TrackEvent event);  ///< snake_case identifier (tracker_status_t.event_names)

/// Why this frame did not move the state, or what a tracker without one waits for (kNone: nothing
/// stood in the way). The numbers that go with it are in FrameDiagnosis.
enum class FrameProblem : uint8_t {
  kNone = 0,
  kCapturingBackground,  ///< the front end is averaging the background (front_end_detail)
  kFrontEndRefused,  ///< the front end refused the frame (front_end_status, front_end_detail)
  kFrameTimeNotAfter,  ///< utime is not after the last used frame's (previous_utime)
  kTooFewPoints,  ///< no state: fewer cloud points than tracking.init_min_points (points)
  kNoRopeLikeCluster,  ///< no state: no rope-like cluster in the cloud
  kInitializationFailed,  ///< no state: the registration could not initialise (registration_status)
  kPartOfRope,  ///< a re-initialisation waits for the whole rope: a cluster of `length`, the rope `rope_length`
  kRopeInTheAir,  ///< a re-initialisation waits for the rope on the table: 10 % of it `height` up
  kRopeNotSeen,  ///< tracking: fewer gated points than tracking.min_points (points)
  kRegistrationFailed,  ///< tracking: the registration failed (registration_status)
  kPoorFit,  ///< tracking: the registered rope does not explain the cloud (mean_distance)
};

struct FrameDiagnosis {
  FrameProblem problem = FrameProblem::kNone;
  perception::FrontEndStatus front_end_status = perception::FrontEndStatus::kOk;
  std::string front_end_detail;  ///< the front end's own account of a frame it refused or is capturing
  registration::RegistrationStatus registration_status = registration::RegistrationStatus::kOk;
  int64_t points = 0;  ///< kTooFewPoints: cloud points; kRopeNotSeen: gated points
  double length = 0;  ///< m, kPartOfRope: the rope-like cluster's length ...
  double rope_length = 0;  ///< m, ... and the rope's
  double height = 0;  ///< m, kRopeInTheAir: the 90th-percentile height above the table
  double mean_distance = 0;  ///< m, kPoorFit: mean cloud-to-rope distance
  int64_t previous_utime = 0;  ///< kFrameTimeNotAfter: the last used frame's time, us
};

/// Whether the simulated rope is made as configured, on the frames that make one.
enum class SimulationProblem : uint8_t {
  kNone = 0,
  kInvalidForRope,  ///< the simulation's options do not fit this rope (detail): registered nodes published
  kFewerLinks,  ///< a rope too short for simulation.num_links is simulated with `links`
  kCouldNotStart,  ///< making the simulation threw (detail): registered nodes published
};

struct SimulationReport {
  SimulationProblem problem = SimulationProblem::kNone;
  int links = 0;  ///< links of the simulated rope (kFewerLinks)
  std::string detail;  ///< the validator's or the exception's message
  std::optional<simulation::SimStatus> failed_step;  ///< a step whose target was rejected or state restored
};

/// Without a state and without rope-coloured points for `seconds` of frame time: what colours the
/// camera sees in front of the background, and a segmentation range for the largest of them
/// (docs/design.md, "A rope of another colour"). The survey is taken again once a second.
struct ColourHint {
  double seconds = 0;  ///< frame time since the last frame with enough rope colour
  perception::ColourSurvey survey;
};

/// Running counts since the tracker was made (or reset): what tracker_status_t reports.
struct TrackCounters {
  int64_t initializations = 0;  ///< first initialisation and every re-initialisation
  std::array<int64_t, kNumTrackEvents> events{};  ///< per TrackEvent, indexed by its value
  int64_t count(TrackEvent e) const { return events[static_cast<size_t>(e)]; }
};

/// Why a simulated state was not trusted (TrackEvent::kSimulationRestarted), measured before the
/// restart.
struct SimulationCheck {
  double peak_speed = 0;  ///< fastest simulated node
  double divergence = 0;  ///< largest distance of a simulated node from its registered one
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
  FrameDiagnosis diagnosis;  ///< what stood in the way on this frame (text: composed at the edge)
  std::vector<TrackEvent> events;  ///< this frame's events, in the order they happened
  TrackCounters counters;  ///< running counts, this frame included
  SimulationCheck simulation_check;  ///< the simulated state against the registration (tracked frames)
  StateEvidence evidence;  ///< the image against the state (tracked frames)
  SimulationReport simulation;  ///< the simulation made or stepped on this frame, where it is not as configured
  EndSlide end_slide;  ///< this frame's end anchoring (registered frames; docs/design.md, "Sliding along the rope")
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
