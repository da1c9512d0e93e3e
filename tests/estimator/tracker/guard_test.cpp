// The guards of the loop (issue 22): a simulated state that runs away from the registration is
// never published, and a state the image contradicts is not published as TRACKING or OCCLUDED;
// the track starts again from the cloud within a few frames.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"

using namespace ropetrack;

namespace {

bool has_event(const tracker::TrackResult& r, tracker::TrackEvent e) {
  return std::find(r.events.begin(), r.events.end(), e) != r.events.end();
}

bool promised(tracker::TrackingStatus s) {
  return s == tracker::TrackingStatus::kTracking || s == tracker::TrackingStatus::kOccluded;
}

}  // namespace

TEST_CASE("a simulated rope that runs away is restarted from the registration, never published", "[tracker][guard]") {
  // An injected divergence: the explicit PD integration at the tracker's one 33 ms sub-step is
  // unstable (it needs about 1 ms; docs/simulation.md), so the simulated rope runs away.
  tracker::TrackerConfig config;
  config.controller.implicit_pd = false;
  const auto scene = synthetic::Scene::make("phys_drag_fast");
  tracker::Tracker tracker(config);
  int64_t restarts = 0, restart_events = 0, published = 0;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const auto r = tracker.step(scene.render(i).frame);
    restart_events += has_event(r, tracker::TrackEvent::kSimulationRestarted);
    REQUIRE(r.counters.count(tracker::TrackEvent::kSimulationRestarted) >= restarts);
    restarts = r.counters.count(tracker::TrackEvent::kSimulationRestarted);
    if (!r.has_state || !promised(r.status)) continue;
    ++published;
    INFO("frame " << i);
    // What is published is never faster than a hand moves a rope, nor beyond the gate from the
    // frame's registration.
    CHECK(r.velocities.rowwise().norm().maxCoeff() <= config.tracking.max_node_speed);
    CHECK((r.nodes - r.registered_nodes).rowwise().norm().maxCoeff() <= config.tracking.gate_distance);
  }
  CHECK(published > scene.frame_count() / 2);
  CHECK(restarts > 0);
  CHECK(restart_events == restarts);
}

TEST_CASE("the guard leaves a sound simulation alone", "[tracker][guard]") {
  const auto scene = synthetic::Scene::make("phys_drag_fast");
  tracker::Tracker tracker{tracker::TrackerConfig{}};
  tracker::TrackResult last;
  for (int i = 0; i < scene.frame_count(); ++i) last = tracker.step(scene.render(i).frame);
  CHECK(last.counters.count(tracker::TrackEvent::kSimulationRestarted) == 0);
  CHECK(last.counters.count(tracker::TrackEvent::kStateContradicted) == 0);
  CHECK(last.counters.initializations == 1);
}

TEST_CASE("a state the image contradicts is re-initialised within a few frames", "[tracker][guard]") {
  // The rope is tracked in one place, then (as after a full cover) it lies elsewhere: the old
  // state projects onto empty table. Frames of `shape_u` follow frames of `static` (same camera,
  // table and background; the rope in a U elsewhere).
  tracker::TrackerConfig config;
  const auto before = synthetic::Scene::make("static");
  const auto after = synthetic::Scene::make("shape_u");
  tracker::Tracker tracker(config);
  bool tracking = false;
  for (int i = 0; i < 40; ++i)
    tracking = tracker.step(before.render(i).frame).status == tracker::TrackingStatus::kTracking;
  REQUIRE(tracking);
  const int64_t period_us = before.render(1).frame.utime - before.render(0).frame.utime;
  const int64_t t0 = before.render(39).frame.utime;
  int first_good = -1;
  bool contradicted = false, reinitialized = false;
  for (int k = 0; k < 20; ++k) {
    const int index = std::min(after.frame_count() - 1, after.background_frames() + k);
    auto sf = after.render(index);
    sf.frame.utime = t0 + (k + 1) * period_us;
    const auto r = tracker.step(sf.frame);
    contradicted = contradicted || has_event(r, tracker::TrackEvent::kStateContradicted);
    reinitialized = reinitialized || has_event(r, tracker::TrackEvent::kReinitialized);
    if (!r.has_state || !promised(r.status)) continue;
    // Whatever is promised lies on the new rope.
    const double error = (r.nodes - sf.truth.nodes).rowwise().norm().mean();
    const double reversed = (r.nodes.colwise().reverse() - sf.truth.nodes).rowwise().norm().mean();
    INFO("frame " << k << " after the move");
    CHECK(std::min(error, reversed) < 0.015);
    if (first_good < 0) first_good = k;
  }
  CHECK(contradicted);
  CHECK(reinitialized);
  CHECK(first_good >= 0);
  CHECK(first_good <= config.tracking.contradicted_frames + 1);
}
