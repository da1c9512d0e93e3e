#include "ropetrack/estimator/tracker/track_result.hpp"

namespace ropetrack::tracker {

const char* to_string(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::kCapturingBackground: return "CAPTURING_BACKGROUND";
    case TrackingStatus::kInitializing: return "INITIALIZING";
    case TrackingStatus::kTracking: return "TRACKING";
    case TrackingStatus::kOccluded: return "OCCLUDED";
    case TrackingStatus::kLost: return "LOST";
  }
  return "UNKNOWN";
}

const char* to_string(TrackEvent event) {
  switch (event) {
    case TrackEvent::kSimulationRestarted: return "simulation restarted from the registration";
    case TrackEvent::kStateContradicted: return "state contradicted by the image";
    case TrackEvent::kReinitialized: return "re-initialised";
    case TrackEvent::kGripperAttached: return "a gripper holds the rope";
    case TrackEvent::kGripperReleased: return "a gripper let the rope go";
    case TrackEvent::kNoRopeColour: return "no rope colour in view";
    case TrackEvent::kSimulationSuspended: return "rope lifted: simulation suspended";
    case TrackEvent::kSimulationResumed: return "rope down: simulation restarted";
    case TrackEvent::kSimulationUnavailable: return "simulation unavailable: publishing registered nodes";
    case TrackEvent::kTrackLost: return "lost";
    case TrackEvent::kEndSlid: return "nodes slid along the rope to a seen end";
    case TrackEvent::kEndsHeld: return "neither end seen: places along the rope kept";
  }
  return "unknown event";
}

const char* event_name(TrackEvent event) {
  switch (event) {
    case TrackEvent::kSimulationRestarted: return "simulation_restarted";
    case TrackEvent::kStateContradicted: return "state_contradicted";
    case TrackEvent::kReinitialized: return "reinitialized";
    case TrackEvent::kGripperAttached: return "gripper_attached";
    case TrackEvent::kGripperReleased: return "gripper_released";
    case TrackEvent::kNoRopeColour: return "no_rope_colour";
    case TrackEvent::kSimulationSuspended: return "simulation_suspended";
    case TrackEvent::kSimulationResumed: return "simulation_resumed";
    case TrackEvent::kSimulationUnavailable: return "simulation_unavailable";
    case TrackEvent::kTrackLost: return "track_lost";
    case TrackEvent::kEndSlid: return "end_slid";
    case TrackEvent::kEndsHeld: return "ends_held";
  }
  return "unknown";
}

}  // namespace ropetrack::tracker
