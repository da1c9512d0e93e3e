// The tracker on ropes moved by hands in the independent physics scenes (driver/synthetic's
// position-based rope, not the tracker's Bullet model): material points, node order, re-acquiring.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "ropetrack/estimator/registration/postprocess.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "run_stats.hpp"

using namespace ropetrack;

namespace {

// Node k against truth node k (both resampled to the truth's N by arc length), in the ordering
// fixed on the first frame with a state: a slide along the rope or a reversed node order after a
// re-initialisation counts in full.
struct MaterialRun {
  std::vector<double> error;  // per frame with a state and a truth
  std::vector<tracker::TrackingStatus> status;
  std::vector<tracker::FrameProblem> problems;
  std::vector<tracker::TrackEvent> events;
  std::vector<double> rope_length;  // per frame with a state
};

MaterialRun run_material(const std::string& name, const tracker::TrackerConfig& config = {}) {
  const auto scene = synthetic::Scene::make(name);
  tracker::Tracker tracker(config);
  MaterialRun run;
  int reversed = -1;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const auto sf = scene.render(i);
    const tracker::TrackResult r = tracker.step(sf.frame);
    run.status.push_back(r.status);
    run.problems.push_back(r.diagnosis.problem);
    run.events.insert(run.events.end(), r.events.begin(), r.events.end());
    if (!r.has_state || !sf.truth.rope_present) continue;
    REQUIRE(r.nodes.allFinite());
    run.rope_length.push_back(r.rope_length);
    const Eigen::MatrixX3d& truth = sf.truth.nodes;
    Eigen::MatrixX3d nodes = registration::resample_equal_arc_length(r.nodes, static_cast<int>(truth.rows()));
    if (reversed < 0)
      reversed = (nodes.colwise().reverse() - truth).rowwise().norm().mean() < (nodes - truth).rowwise().norm().mean();
    if (reversed) nodes = nodes.colwise().reverse().eval();
    run.error.push_back((nodes - truth).rowwise().norm().mean());
  }
  return run;
}

using test::mean;
using test::p95;

}  // namespace

TEST_CASE("an end dragged by a hand at 0.3 m/s: the nodes stay on their piece of rope", "[tracker][manipulation]") {
  const MaterialRun run = run_material("phys_drag_fast");
  CHECK(std::count(run.status.begin(), run.status.end(), tracker::TrackingStatus::kLost) == 0);
  REQUIRE(run.error.size() > 150);
  INFO("material node error: mean " << mean(run.error) * 1e3 << " mm, p95 " << p95(run.error) * 1e3 << " mm");
  CHECK(mean(run.error) < 0.010);
  CHECK(p95(run.error) < 0.020);
}

TEST_CASE("an end pulled 0.5 m in 1 s: followed with no loss and no order flip", "[tracker][manipulation]") {
  const MaterialRun run = run_material("phys_pull_fast");
  CHECK(std::count(run.status.begin(), run.status.end(), tracker::TrackingStatus::kLost) == 0);
  INFO("material node error: mean " << mean(run.error) * 1e3 << " mm, p95 " << p95(run.error) * 1e3 << " mm, max "
                                    << *std::max_element(run.error.begin(), run.error.end()) * 1e3 << " mm");
  CHECK(mean(run.error) < 0.010);
  CHECK(p95(run.error) < 0.020);
  CHECK(*std::max_element(run.error.begin(), run.error.end()) < 0.1);  // a flip would be ~0.5 m

  // Without end anchoring the hidden end's length piles up at the free end: the nodes slide.
  // (Measured on the pull since issue 22: with the simulation no longer running away, the 0.3 m/s
  // drag slides little without it, p95 7.3 against 6.8 mm; the pull 29.1 against 9.2 mm.)
  tracker::TrackerConfig no_anchor;
  no_anchor.tracking.end_anchor.enabled = false;
  const MaterialRun sliding = run_material("phys_pull_fast", no_anchor);
  INFO("without end anchoring: mean " << mean(sliding.error) * 1e3 << " mm, p95 " << p95(sliding.error) * 1e3 << " mm");
  CHECK(p95(sliding.error) > p95(run.error) + 0.005);
}

TEST_CASE("a rope lifted out of view and laid back: followed in the air, re-acquired with its node 0 and length",
          "[tracker][manipulation]") {
  const auto scene = synthetic::Scene::make("phys_lift_away");
  const MaterialRun run = run_material("phys_lift_away");
  // LOST only while part of the rope is out of the image or hidden (never with 70 % of it in view).
  for (int i = 0; i < scene.frame_count(); ++i) {
    if (run.status[static_cast<size_t>(i)] != tracker::TrackingStatus::kLost) continue;
    const auto truth = scene.render(i).truth;
    INFO("frame " << i);
    CHECK((!truth.rope_present || truth.occluded_fraction > 0.3));
  }
  REQUIRE(std::count(run.status.begin(), run.status.end(), tracker::TrackingStatus::kLost) > 0);
  auto happened = [&](tracker::TrackEvent e) { return std::count(run.events.begin(), run.events.end(), e) > 0; };
  // It waits for most of the rope before re-initialising, and the lifted rope is followed by
  // registration alone: the simulation is suspended while it is in the air and restarted on the table.
  CHECK(std::count(run.problems.begin(), run.problems.end(), tracker::FrameProblem::kPartOfRope) > 0);
  CHECK(happened(tracker::TrackEvent::kSimulationSuspended));
  CHECK(happened(tracker::TrackEvent::kSimulationResumed));
  CHECK_FALSE(happened(tracker::TrackEvent::kSimulationUnavailable));
  // The rope's length is the one measured first, after every re-initialisation.
  REQUIRE(!run.rope_length.empty());
  for (double length : run.rope_length) CHECK(length == run.rope_length.front());
  // Node k is the same piece of rope throughout, in the first frame's order (a flip would be ~0.5 m).
  REQUIRE(run.error.size() > 150);
  INFO("material node error: mean " << mean(run.error) * 1e3 << " mm, p95 " << p95(run.error) * 1e3 << " mm, max "
                                    << *std::max_element(run.error.begin(), run.error.end()) * 1e3 << " mm");
  CHECK(mean(run.error) < 0.010);
  CHECK(p95(run.error) < 0.020);
  CHECK(*std::max_element(run.error.begin(), run.error.end()) < 0.1);
  const std::vector<double> last(run.error.end() - 30, run.error.end());
  CHECK(*std::max_element(last.begin(), last.end()) < 0.010);
}

TEST_CASE("without suspending the simulation the lifted rope is followed worse", "[tracker][manipulation]") {
  tracker::TrackerConfig always_simulated;
  always_simulated.tracking.sim_max_height = 0;
  const MaterialRun suspended = run_material("phys_lift_away");
  const MaterialRun simulated = run_material("phys_lift_away", always_simulated);
  INFO("p95 with suspension " << p95(suspended.error) * 1e3 << " mm, without " << p95(simulated.error) * 1e3 << " mm");
  CHECK(p95(simulated.error) > p95(suspended.error) + 0.005);
}
