#include "ropetrack/offline/track_text.hpp"

#include <cstdio>
#include <vector>

namespace ropetrack::offline {

namespace {

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string describe_simulation(const tracker::SimulationReport& s, double rope_length) {
  using tracker::SimulationProblem;
  switch (s.problem) {
    case SimulationProblem::kNone: return "";
    case SimulationProblem::kInvalidForRope:
      return "simulation off for this rope (publishing registered nodes): rope of " + fixed(rope_length, 3) +
             " m: " + s.detail;
    case SimulationProblem::kFewerLinks:
      return "rope of " + fixed(rope_length, 3) + " m simulated with " + std::to_string(s.links) +
             " links (simulation.num_links would make links shorter than the rope's diameter)";
    case SimulationProblem::kCouldNotStart: return "simulation unavailable, publishing registered nodes: " + s.detail;
  }
  return "";
}

std::string describe_event(tracker::TrackEvent e, const tracker::TrackResult& r) {
  if (e == tracker::TrackEvent::kEndSlid)
    return "nodes slid " + fixed(r.end_slide.slide * 1e3, 1) + " mm along the rope to a seen end";
  return tracker::to_string(e);
}

}  // namespace

std::string describe_problem(const tracker::FrameDiagnosis& d, int64_t utime) {
  using tracker::FrameProblem;
  switch (d.problem) {
    case FrameProblem::kNone: return "";
    case FrameProblem::kCapturingBackground: return d.front_end_detail;
    case FrameProblem::kFrontEndRefused:
      return std::string(perception::to_string(d.front_end_status)) + ": " + d.front_end_detail;
    case FrameProblem::kFrameTimeNotAfter:
      return "frame time " + std::to_string(utime) + " us is not after the last frame's " +
             std::to_string(d.previous_utime) + " us: frame skipped";
    case FrameProblem::kTooFewPoints: return "waiting for the rope: " + std::to_string(d.points) + " cloud points";
    case FrameProblem::kNoRopeLikeCluster: return "waiting for the rope: no rope-like cluster in the cloud";
    case FrameProblem::kInitializationFailed:
      return std::string("initialisation failed: ") + registration::to_string(d.registration_status);
    case FrameProblem::kPartOfRope:
      return "waiting for the whole rope: a rope-like cluster of " + fixed(d.length, 3) + " m, the rope is " +
             fixed(d.rope_length, 3) + " m";
    case FrameProblem::kRopeInTheAir:
      return "waiting for the rope to lie on the table: 10 % of it is over " + fixed(d.height, 3) + " m above it";
    case FrameProblem::kRopeNotSeen:
      return "rope not seen: " + std::to_string(d.points) + " cloud points near the rope";
    case FrameProblem::kRegistrationFailed:
      return std::string("registration: ") + registration::to_string(d.registration_status);
    case FrameProblem::kPoorFit:
      return "poor fit: mean cloud-to-rope distance " + fixed(d.mean_distance * 1e3, 1) + " mm";
  }
  return "";
}

std::string describe_frame(const tracker::TrackResult& r) {
  std::vector<std::string> parts;
  auto add = [&](std::string text) {
    if (!text.empty()) parts.push_back(std::move(text));
  };
  add(describe_problem(r.diagnosis, r.utime));
  if (r.diagnosis.problem == tracker::FrameProblem::kNone && !r.table.valid) add(r.table.message);
  add(describe_simulation(r.simulation, r.rope_length));
  for (tracker::TrackEvent e : r.events) add(describe_event(e, r));
  if (r.simulation.failed_step) add("simulation: " + r.simulation.failed_step->describe());
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

}  // namespace ropetrack::offline
