#pragma once
// The tracker's result in words, for people: the estimator gives typed problems, events and
// numbers (tracker::TrackResult), and the text is composed here, at the edge.
#include <cstdint>
#include <string>

#include "ropetrack/estimator/tracker/track_result.hpp"

namespace ropetrack::offline {

/// What stood in the way on this frame and what happened to the track, "; "-separated; empty
/// when there is nothing to say. E.g. "waiting for the whole rope: a rope-like cluster of 0.61 m,
/// the rope is 0.80 m" or "rope lifted: simulation suspended".
std::string describe_frame(const tracker::TrackResult& r);

/// The problem alone (no events) of the frame at `utime`; empty for FrameProblem::kNone.
std::string describe_problem(const tracker::FrameDiagnosis& d, int64_t utime);

}  // namespace ropetrack::offline
