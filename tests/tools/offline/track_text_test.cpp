// The tracker's typed results in words (describe_frame): the text is composed here, at the edge,
// from the problem, the simulation's report and the events with their numbers.
#include <catch2/catch.hpp>

#include "ropetrack/offline/track_text.hpp"

using namespace ropetrack;
using tracker::FrameProblem;
using tracker::TrackEvent;

TEST_CASE("a frame's problem, simulation report and events are joined in order", "[offline][track_text]") {
  tracker::TrackResult r;
  r.table.valid = true;
  CHECK(offline::describe_frame(r).empty());

  r.diagnosis.problem = FrameProblem::kPartOfRope;
  r.diagnosis.length = 0.6123;
  r.diagnosis.rope_length = 0.8;
  CHECK(offline::describe_frame(r) ==
        "waiting for the whole rope: a rope-like cluster of 0.612 m, the rope is 0.800 m");

  r = {};
  r.table.valid = true;
  r.rope_length = 0.3;
  r.simulation.problem = tracker::SimulationProblem::kFewerLinks;
  r.simulation.links = 30;
  r.events = {TrackEvent::kSimulationSuspended, TrackEvent::kEndSlid};
  r.end_slide.slide = -0.0042;
  CHECK(offline::describe_frame(r) ==
        "rope of 0.300 m simulated with 30 links (simulation.num_links would make links shorter than the rope's "
        "diameter); rope lifted: simulation suspended; nodes slid -4.2 mm along the rope to a seen end");
}

TEST_CASE("problems carry their numbers; a frame without one names an invalid table", "[offline][track_text]") {
  tracker::FrameDiagnosis d;
  d.problem = FrameProblem::kFrameTimeNotAfter;
  d.previous_utime = 2000;
  CHECK(offline::describe_problem(d, 1000) ==
        "frame time 1000 us is not after the last frame's 2000 us: frame skipped");
  d = {};
  d.problem = FrameProblem::kPoorFit;
  d.mean_distance = 0.0314;
  CHECK(offline::describe_problem(d, 0) == "poor fit: mean cloud-to-rope distance 31.4 mm");
  d = {};
  d.problem = FrameProblem::kFrontEndRefused;
  d.front_end_status = perception::FrontEndStatus::kNoValidDepth;
  d.front_end_detail = "frame: every depth pixel is invalid";
  CHECK(offline::describe_problem(d, 0) == "NO_VALID_DEPTH: frame: every depth pixel is invalid");
  d = {};
  d.problem = FrameProblem::kRegistrationFailed;
  d.registration_status = registration::RegistrationStatus::kDiverged;
  CHECK(offline::describe_problem(d, 0).rfind("registration: ", 0) == 0);

  tracker::TrackResult r;
  r.table.valid = false;
  r.table.message = "table: no plane found";
  CHECK(offline::describe_frame(r) == "table: no plane found");
  r.diagnosis.problem = FrameProblem::kTooFewPoints;
  r.diagnosis.points = 12;
  CHECK(offline::describe_frame(r) == "waiting for the rope: 12 cloud points");  // the problem says more
}
