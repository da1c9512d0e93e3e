// The tracker's phases (tracker.cpp, transition()): the published status follows from the phase
// and the frame's outcome, options that only matter together are checked together, and the
// simulation's troubles are reported as typed results, never dropped.
#include <catch2/catch.hpp>

#include <LinearMath/btAlignedAllocator.h>

#include <algorithm>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"

using namespace ropetrack;
using tracker::TrackEvent;
using tracker::TrackingStatus;

namespace {

bool has_event(const tracker::TrackResult& r, TrackEvent e) {
  return std::find(r.events.begin(), r.events.end(), e) != r.events.end();
}

std::string config_error(const tracker::TrackerConfig& c) {
  std::string error;
  return c.is_valid(&error) ? std::string() : error;
}

// Bullet's allocator, swapped for one that fails while a test needs it to (BulletRope's own is
// posix_memalign + free, installed at static initialisation; blocks from either are freed by free).
enum class AllocFailure { kNone, kOutOfMemory, kOtherError };
AllocFailure g_failure = AllocFailure::kNone;
void* test_alloc(size_t size, int alignment) {
  if (g_failure == AllocFailure::kOutOfMemory) throw std::bad_alloc();
  if (g_failure == AllocFailure::kOtherError) throw std::runtime_error("injected Bullet failure");
  void* p = nullptr;
  const size_t align = std::max<size_t>(static_cast<size_t>(alignment), sizeof(void*));
  if (::posix_memalign(&p, align, size ? size : 1) != 0) throw std::bad_alloc();
  return p;
}
void test_free(void* p) { std::free(p); }
struct FailingBulletAllocator {
  explicit FailingBulletAllocator(AllocFailure failure) {
    g_failure = failure;
    btAlignedAllocSetCustomAligned(test_alloc, test_free);
  }
  ~FailingBulletAllocator() { g_failure = AllocFailure::kNone; }  // test_alloc stays, allocating
};

}  // namespace

TEST_CASE("options that only matter together are checked together, by key", "[tracker][phases]") {
  tracker::TrackerConfig c;
  CHECK(config_error(c).empty());
  c.tracking.gate_distance = 0.02;  // lost_distance 0.03 beyond it: no frame would be bad by distance
  CHECK(config_error(c) == "tracking.lost_distance: must not exceed gate_distance");
  c = {};
  c.tracking.visibility_radius = 0.06;
  CHECK(config_error(c) == "tracking.visibility_radius: must not exceed gate_distance");
  c = {};
  c.tracking.min_points = 100;  // more than init_min_points: a new state would fail its first frame
  CHECK(config_error(c) == "tracking.min_points: must not exceed init_min_points");
  c = {};
  c.tracking.experimental.reinit_keeps_rope = false;
  c.tracking.experimental.reinit_max_height = 0.05;
  CHECK(config_error(c) == "tracking.experimental.reinit_max_height: applies only with reinit_keeps_rope");
  CHECK_THROWS_AS(tracker::Tracker(c), std::invalid_argument);
}

TEST_CASE("the status follows the phase: no state is never promised, INITIALIZING only before the first state",
          "[tracker][phases]") {
  for (const char* name : {"leave_return", "arm_over"}) {
    const auto scene = synthetic::Scene::make(name);
    tracker::Tracker tracker{tracker::TrackerConfig{}};
    bool left_background = false, had_state = false;
    for (int i = 0; i < scene.frame_count(); ++i) {
      const tracker::TrackResult r = tracker.step(scene.render(i).frame);
      INFO(name << " frame " << i << " status " << to_string(r.status));
      if (r.status != TrackingStatus::kCapturingBackground) left_background = true;
      if (left_background) CHECK(r.status != TrackingStatus::kCapturingBackground);
      if (r.status == TrackingStatus::kTracking || r.status == TrackingStatus::kOccluded) CHECK(r.has_state);
      if (had_state) CHECK(r.status != TrackingStatus::kInitializing);
      if (has_event(r, TrackEvent::kTrackLost)) CHECK((!r.has_state && r.status == TrackingStatus::kLost));
      if (has_event(r, TrackEvent::kReinitialized)) CHECK(r.has_state);
      had_state = had_state || r.has_state;
      // The counters count this frame's events.
      for (TrackEvent e : r.events) CHECK(r.counters.count(e) >= 1);
    }
    CHECK(had_state);
  }
}

TEST_CASE("out of memory while making the simulation is thrown, not a rope without simulation", "[tracker][phases]") {
  // ropetrackd ends on it with status 71 like on every other allocation that fails; before, the
  // tracker caught it and quietly published registered nodes.
  const auto scene = synthetic::Scene::make("static");
  const tracker::TrackerConfig config;
  tracker::Tracker tracker{config};
  tracker::TrackResult r;
  bool thrown = false;
  int i = 0;
  for (; i < scene.frame_count() && !thrown; ++i) {
    const RgbdFrame frame = scene.render(i).frame;
    FailingBulletAllocator failing(AllocFailure::kOutOfMemory);
    try {
      r = tracker.step(frame);
      REQUIRE_FALSE(r.has_state);  // the first state needs a simulation, which cannot be made
    } catch (const std::bad_alloc&) {
      thrown = true;
    }
  }
  CHECK(thrown);
  CHECK(i > config.perception.background.frames);  // on the first frame after the background
  // With memory again, a new tracker makes its simulation.
  tracker::Tracker fresh{tracker::TrackerConfig{}};
  bool simulated = false;
  for (int k = 0; k < scene.frame_count() && !simulated; ++k) {
    r = fresh.step(scene.render(k).frame);
    simulated = r.has_state && r.simulation.problem == tracker::SimulationProblem::kNone &&
                !has_event(r, TrackEvent::kSimulationUnavailable);
  }
  CHECK(simulated);
}

TEST_CASE("a simulation that cannot restart after a lift is reported, and tried again", "[tracker][phases]") {
  // hand_move lifts the rope's middle 4 cm: above 2 cm the simulation is suspended.
  tracker::TrackerConfig config;
  config.tracking.sim_max_height = 0.02;
  const auto scene = synthetic::Scene::make("hand_move");
  tracker::Tracker tracker(config);
  int suspended = 0, unavailable = 0, resumed = 0;
  for (int i = 0; i < scene.frame_count(); ++i) {
    // Bullet fails while the rope is in the air (the simulation is not stepped then): the restart
    // when it lies down fails, and succeeds once Bullet works again.
    const bool fail = suspended > 0 && unavailable < 3;
    const RgbdFrame frame = scene.render(i).frame;  // the scene's own physics is not under test
    tracker::TrackResult r;
    {
      FailingBulletAllocator failing(fail ? AllocFailure::kOtherError : AllocFailure::kNone);
      r = tracker.step(frame);
    }
    suspended += has_event(r, TrackEvent::kSimulationSuspended);
    if (has_event(r, TrackEvent::kSimulationUnavailable)) {
      ++unavailable;
      CHECK(r.simulation.problem == tracker::SimulationProblem::kCouldNotStart);
      CHECK(r.simulation.detail.find("injected Bullet failure") != std::string::npos);
      CHECK(r.has_state);  // the registered nodes are published meanwhile
    }
    resumed += has_event(r, TrackEvent::kSimulationResumed);
  }
  REQUIRE(suspended > 0);
  CHECK(unavailable == 3);
  CHECK(resumed > 0);
}
