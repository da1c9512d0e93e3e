// The closed loop on synthetic scenes: statuses, accuracy, distractors, loss and re-initialisation,
// bad frames, determinism.
#include <catch2/catch.hpp>

#include <algorithm>

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>

#include "ropetrack/estimator/polyline.hpp"
#include "ropetrack/estimator/registration/postprocess.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "run_stats.hpp"

using namespace ropetrack;

namespace {

// Mean distance between corresponding nodes, both resampled to the truth's N by arc length, with
// the better of the two orderings.
double node_error(const Eigen::MatrixX3d& tracked, const Eigen::MatrixX3d& truth) {
  const Eigen::MatrixX3d r = registration::resample_equal_arc_length(tracked, static_cast<int>(truth.rows()));
  const double forward = (r - truth).rowwise().norm().mean();
  const double backward = (r.colwise().reverse() - truth).rowwise().norm().mean();
  return std::min(forward, backward);
}

struct Run {
  std::vector<tracker::TrackingStatus> status;
  std::vector<double> error;  // frames with truth and state
  std::vector<double> occluded;  // truth occluded fraction of those frames
  std::vector<tracker::TrackingStatus> status_with_error;
  std::vector<Eigen::MatrixX3d> nodes;
  int frames_without_result_state = 0;
};

Run run_scene(const std::string& name, const tracker::TrackerConfig& config = {}) {
  const auto scene = synthetic::Scene::make(name);
  tracker::Tracker tracker(config);
  Run run;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const auto sf = scene.render(i);
    const tracker::TrackResult r = tracker.step(sf.frame);
    run.status.push_back(r.status);
    if (r.has_state) run.nodes.push_back(r.nodes);
    if (r.has_state && sf.truth.rope_present) {
      REQUIRE(r.nodes.allFinite());
      run.error.push_back(node_error(r.nodes, sf.truth.nodes));
      run.occluded.push_back(sf.truth.occluded_fraction);
      run.status_with_error.push_back(r.status);
    }
  }
  return run;
}

using test::mean;
using test::p95;
int count(const std::vector<tracker::TrackingStatus>& v, tracker::TrackingStatus s) {
  return static_cast<int>(std::count(v.begin(), v.end(), s));
}

}  // namespace

TEST_CASE("static rope: background, then tracking within 5 mm", "[tracker]") {
  const Run run = run_scene("static");
  for (int i = 0; i < 10; ++i)
    CHECK(run.status[static_cast<size_t>(i)] == tracker::TrackingStatus::kCapturingBackground);
  CHECK(count(run.status, tracker::TrackingStatus::kLost) == 0);
  CHECK(count(run.status, tracker::TrackingStatus::kOccluded) == 0);
  REQUIRE(run.error.size() > 100);
  INFO("mean node error " << mean(run.error) * 1e3 << " mm, p95 " << p95(run.error) * 1e3 << " mm");
  CHECK(mean(run.error) < 0.005);
  CHECK(p95(run.error) < 0.015);
}

TEST_CASE("slow motion: mean node error within 5 mm", "[tracker]") {
  const Run run = run_scene("slow_motion");
  CHECK(count(run.status, tracker::TrackingStatus::kLost) == 0);
  INFO("mean node error " << mean(run.error) * 1e3 << " mm, p95 " << p95(run.error) * 1e3 << " mm");
  CHECK(mean(run.error) < 0.005);
  CHECK(p95(run.error) < 0.015);
}

TEST_CASE("arm over half the rope: OCCLUDED while covered, never LOST, within 10 mm", "[tracker]") {
  const Run run = run_scene("arm_over");
  CHECK(count(run.status, tracker::TrackingStatus::kLost) == 0);
  int covered = 0, covered_occluded = 0;
  for (size_t i = 0; i < run.occluded.size(); ++i) {
    if (run.occluded[i] > 0.3) {
      ++covered;
      covered_occluded += run.status_with_error[i] == tracker::TrackingStatus::kOccluded;
    }
  }
  REQUIRE(covered > 20);
  CHECK(covered_occluded >= 0.9 * covered);
  INFO("mean node error " << mean(run.error) * 1e3 << " mm, p95 " << p95(run.error) * 1e3 << " mm");
  CHECK(mean(run.error) < 0.010);
  CHECK(p95(run.error) < 0.015);
}

TEST_CASE("objects of the rope's colour do not capture the tracker", "[tracker]") {
  for (const char* name : {"distractor_static", "distractor_later"}) {
    DYNAMIC_SECTION(name) {
      const Run run = run_scene(name);
      CHECK(count(run.status, tracker::TrackingStatus::kLost) == 0);
      INFO("mean node error " << mean(run.error) * 1e3 << " mm, max "
                              << *std::max_element(run.error.begin(), run.error.end()) * 1e3);
      REQUIRE_FALSE(run.error.empty());
      CHECK(mean(run.error) < 0.006);
      CHECK(p95(run.error) < 0.015);
    }
  }
}

TEST_CASE("rope leaves and returns in another shape: LOST, then a fresh initialisation", "[tracker]") {
  const Run run = run_scene("leave_return");
  CHECK(count(run.status, tracker::TrackingStatus::kLost) > 0);
  // The last second is tracked again, close to the truth (not a stretched chain).
  REQUIRE(run.error.size() > 30);
  const std::vector<double> tail(run.error.end() - 30, run.error.end());
  INFO("mean node error over the last 30 frames " << mean(tail) * 1e3 << " mm");
  CHECK(mean(tail) < 0.006);
  CHECK(run.status.back() == tracker::TrackingStatus::kTracking);
}

namespace {
struct MoveoutRun {
  double worst = 0;  // the recovered point farthest from the true centreline, m
  int worst_frame = -1, recovered = 0;
  std::vector<double> errors;
};

MoveoutRun run_moveout(const tracker::TrackerConfig& config) {
  const auto scene = synthetic::Scene::make("occluder_moveout");
  tracker::Tracker tracker{config};
  MoveoutRun run;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const auto sf = scene.render(i);
    const tracker::TrackResult r = tracker.step(sf.frame);
    if (!sf.truth.rope_present) continue;
    const PolylineDistance to_truth(sf.truth.nodes);
    for (int p = 0; p < r.cloud.size(); ++p) {
      if (!r.cloud.recovered[static_cast<size_t>(p)]) continue;
      ++run.recovered;
      const double d = to_truth(r.cloud.points.row(p).transpose());
      if (d > run.worst) run.worst_frame = i;
      run.worst = std::max(run.worst, d);
    }
    if (r.has_state) run.errors.push_back(node_error(r.nodes, sf.truth.nodes));
  }
  return run;
}
}  // namespace

TEST_CASE("rope sliding out from under a still occluder: stale recovered points are pruned", "[tracker]") {
  const MoveoutRun run = run_moveout(tracker::TrackerConfig{});
  INFO("recovered points " << run.recovered << " (worst in frame " << run.worst_frame
                           << "), farthest from the true centreline " << run.worst * 1e3 << " mm; node error mean "
                           << mean(run.errors) * 1e3 << " mm, p95 " << p95(run.errors) * 1e3);
  CHECK(run.recovered > 100);
  CHECK(run.worst < 0.020);  // issue 2: no recovered point more than 2 cm from the true rope
  CHECK(mean(run.errors) < 0.010);
  CHECK(p95(run.errors) < 0.015);

  // What makes it hold: the rope seen beside the hidden piece moved (tracking.stale_motion). The
  // camera sees the table obliquely, so the rope, slid 1-2 cm out, lies a few pixels beside its old
  // place and still touches it in the image; without the motion test the piece stays longer.
  tracker::TrackerConfig without;
  without.tracking.stale_motion = 0;
  const MoveoutRun old = run_moveout(without);
  INFO("without the motion test: farthest " << old.worst * 1e3 << " mm in frame " << old.worst_frame);
  CHECK(old.worst > 0.020);
}

TEST_CASE("bad frames give a status and a message, never a throw", "[tracker]") {
  const auto scene = synthetic::Scene::make("static");
  tracker::Tracker tracker{tracker::TrackerConfig{}};
  for (int i = 0; i < 40; ++i) tracker.step(scene.render(i).frame);
  RgbdFrame good = scene.render(40).frame;
  const tracker::TrackResult before = tracker.step(good);
  REQUIRE(before.has_state);

  RgbdFrame empty = good;
  empty.bgr.release();
  tracker::TrackResult r = tracker.step(empty);
  CHECK(r.diagnosis.problem == tracker::FrameProblem::kFrontEndRefused);
  CHECK(r.diagnosis.front_end_status == perception::FrontEndStatus::kBadFrame);
  CHECK(r.has_state);  // the last state is published again, with no node seen: OCCLUDED, not TRACKING
  CHECK(r.status == tracker::TrackingStatus::kOccluded);
  CHECK(std::count(r.node_visible.begin(), r.node_visible.end(), 0) == static_cast<long>(r.node_visible.size()));

  RgbdFrame nan = good;
  nan.intrinsics.fx = std::nan("");
  r = tracker.step(nan);
  CHECK(r.diagnosis.problem == tracker::FrameProblem::kFrontEndRefused);
  CHECK(r.diagnosis.front_end_detail.find("intrinsics") != std::string::npos);

  RgbdFrame small = good;
  small.bgr = cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0));
  small.depth_mm = cv::Mat(240, 320, CV_16UC1, cv::Scalar(1000));
  small.intrinsics.width = 320;
  small.intrinsics.height = 240;
  small.intrinsics.cx = 160;
  small.intrinsics.cy = 120;
  r = tracker.step(small);
  CHECK(r.diagnosis.front_end_status == perception::FrontEndStatus::kSizeMismatch);
  CHECK(r.diagnosis.front_end_detail.find("differs from the background") != std::string::npos);

  RgbdFrame invalid = good;
  invalid.depth_mm.setTo(0);
  r = tracker.step(invalid);
  CHECK(r.diagnosis.front_end_status == perception::FrontEndStatus::kNoValidDepth);
  CHECK(r.diagnosis.front_end_detail.find("invalid") != std::string::npos);

  // Tracking carries on afterwards.
  r = tracker.step(scene.render(41).frame);
  CHECK(r.status == tracker::TrackingStatus::kTracking);
}

TEST_CASE("the tracker is deterministic", "[tracker]") {
  const Run a = run_scene("arm_over");
  const Run b = run_scene("arm_over");
  REQUIRE(a.nodes.size() == b.nodes.size());
  for (size_t i = 0; i < a.nodes.size(); ++i) REQUIRE(a.nodes[i] == b.nodes[i]);
}

TEST_CASE("an invalid config is refused with the key's name", "[tracker]") {
  tracker::TrackerConfig c;
  c.tracking.gate_distance = -1;
  try {
    tracker::Tracker t(c);
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("tracking.gate_distance") != std::string::npos);
  }
}

TEST_CASE("a rope too short for simulation.num_links is simulated with fewer links, and says so", "[tracker]") {
  // 0.3 m of 5 mm radius: 50 links would be 6 mm long, shorter than the 10 mm diameter.
  tracker::TrackerConfig config;
  config.rope.length = 0.3;
  const auto scene = synthetic::Scene::make("static");
  tracker::Tracker tracker(config);
  bool said = false;
  int rows = 0;
  for (int i = 0; i < scene.frame_count() && rows == 0; ++i) {
    const tracker::TrackResult r = tracker.step(scene.render(i).frame);
    if (r.has_state) {
      rows = static_cast<int>(r.nodes.rows());
      said = r.simulation.problem == tracker::SimulationProblem::kFewerLinks && r.simulation.links == 30;
    }
  }
  CHECK(rows == 31);
  CHECK(said);
}

TEST_CASE("frames without usable depth while tracking are bad frames: OCCLUDED and then LOST", "[tracker]") {
  const auto scene = synthetic::Scene::make("static");
  tracker::TrackerConfig config;
  tracker::Tracker tracker{config};
  int i = 0;
  for (; i < 41; ++i) tracker.step(scene.render(i).frame);
  REQUIRE(tracker.step(scene.render(i++).frame).status == tracker::TrackingStatus::kTracking);
  // A camera whose depth died: every frame has no valid depth.
  std::vector<tracker::TrackingStatus> statuses;
  for (int k = 0; k < config.tracking.lost_frames + 3; ++k) {
    RgbdFrame dead = scene.render(i++).frame;
    dead.depth_mm.setTo(0);
    statuses.push_back(tracker.step(dead).status);
  }
  for (int k = 0; k + 1 < config.tracking.lost_frames; ++k)
    CHECK(statuses[static_cast<size_t>(k)] == tracker::TrackingStatus::kOccluded);
  for (size_t k = static_cast<size_t>(config.tracking.lost_frames) - 1; k < statuses.size(); ++k) {
    CHECK(statuses[k] == tracker::TrackingStatus::kLost);
  }
}

TEST_CASE("a frame whose time is not after the last one is skipped with a message", "[tracker]") {
  const auto scene = synthetic::Scene::make("static");
  tracker::Tracker tracker{tracker::TrackerConfig{}};
  for (int i = 0; i < 41; ++i) tracker.step(scene.render(i).frame);
  const tracker::TrackResult last = tracker.step(scene.render(41).frame);
  REQUIRE(last.status == tracker::TrackingStatus::kTracking);
  RgbdFrame back = scene.render(42).frame;
  back.utime = last.utime - 1000000;  // the source's clock went back a second
  const tracker::TrackResult r = tracker.step(back);
  CHECK(r.diagnosis.problem == tracker::FrameProblem::kFrameTimeNotAfter);
  CHECK(r.diagnosis.previous_utime == last.utime);
  CHECK(r.status == tracker::TrackingStatus::kOccluded);
  // The next frame in order is tracked again.
  CHECK(tracker.step(scene.render(43).frame).status == tracker::TrackingStatus::kTracking);
}
