// The robot's grippers in the tracker (docs/design.md, "Grippers"): a gripper that closes on the
// rope holds the point under it until it opens; without gripper input nothing changes.
#include <catch2/catch.hpp>

#include <algorithm>

#include "ropetrack/estimator/tracker/grasp.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"

using namespace ropetrack;
using tracker::GraspTracker;

namespace {

Eigen::MatrixX3d straight_rope(int n) {
  Eigen::MatrixX3d nodes(n, 3);
  for (int i = 0; i < n; ++i) nodes.row(i) << static_cast<double>(i) / (n - 1), 0.0, 1.0;  // 1 m along x
  return nodes;
}

GripperState gripper(int id, bool closed, double x, double y = 0.0, double z = 1.0) {
  GripperState g;
  g.id = id;
  g.closed = closed;
  g.position = Eigen::Vector3d(x, y, z);
  return g;
}

bool has_event(const tracker::TrackResult& r, tracker::TrackEvent e) {
  return std::find(r.events.begin(), r.events.end(), e) != r.events.end();
}

}  // namespace

TEST_CASE("a gripper closing on the rope holds its nearest point until it opens", "[tracker][grasp]") {
  const Eigen::MatrixX3d rope = straight_rope(11);
  GraspTracker grasp;
  // Open: nothing held.
  CHECK(grasp.update({gripper(0, false, 0.3, 0.01)}, rope).attached.empty());
  // Closes 1 cm from the rope at 30 % of its length.
  const auto closed = grasp.update({gripper(0, true, 0.3, 0.01)}, rope);
  REQUIRE(closed.attached == std::vector<int>{0});
  REQUIRE(grasp.attachments().size() == 1);
  CHECK(grasp.attachments()[0].arc_fraction == Approx(0.3).margin(1e-9));
  // The held point as a pin of the 11-node chain: between nodes 3 and 4, at 0 of the way.
  const auto pins = grasp.pins(11);
  REQUIRE(pins.size() == 1);
  CHECK(pins[0].node + pins[0].fraction == Approx(3.0).margin(1e-9));
  // It moves: the attachment follows, the place along the rope stays.
  grasp.update({gripper(0, true, 0.3, 0.2, 0.9)}, rope);
  CHECK(grasp.attachments()[0].gripper_position.y() == Approx(0.2));
  CHECK(grasp.attachments()[0].arc_fraction == Approx(0.3).margin(1e-9));
  // Opens: released.
  const auto opened = grasp.update({gripper(0, false, 0.3, 0.2, 0.9)}, rope);
  CHECK(opened.released == std::vector<int>{0});
  CHECK(grasp.attachments().empty());
}

TEST_CASE("a gripper far from the rope, or absent, holds nothing", "[tracker][grasp]") {
  const Eigen::MatrixX3d rope = straight_rope(11);
  GraspTracker grasp;
  // Closes 10 cm away: decided, not holding, even when it then moves onto the rope closed.
  CHECK(grasp.update({gripper(1, true, 0.5, 0.10)}, rope).attached.empty());
  CHECK(grasp.update({gripper(1, true, 0.5, 0.0)}, rope).attached.empty());
  // Opens and closes on the rope: now it holds.
  grasp.update({gripper(1, false, 0.5, 0.0)}, rope);
  CHECK(grasp.update({gripper(1, true, 0.5, 0.0)}, rope).attached == std::vector<int>{1});
  // Its messages stop: an absent gripper holds nothing.
  CHECK(grasp.update({}, rope).released == std::vector<int>{1});
  // No state (no nodes): a closed gripper is not decided yet, and holds once there is a rope.
  GraspTracker later;
  CHECK(later.update({gripper(2, true, 0.2)}, Eigen::MatrixX3d(0, 3)).attached.empty());
  CHECK(later.update({gripper(2, true, 0.2)}, rope).attached == std::vector<int>{2});
  // Switched off: nothing ever holds.
  tracker::GraspOptions off;
  off.enabled = false;
  GraspTracker disabled(off);
  CHECK(disabled.update({gripper(0, true, 0.3)}, rope).attached.empty());
}

TEST_CASE("the prior is carried with a held point, the far rope stays", "[tracker][grasp]") {
  const Eigen::MatrixX3d rope = straight_rope(41);
  GraspTracker grasp;
  grasp.update({gripper(0, true, 0.25), gripper(1, true, 0.75)}, rope);
  REQUIRE(grasp.attachments().size() == 2);
  // Both grippers lift 5 cm.
  grasp.update({gripper(0, true, 0.25, -0.05), gripper(1, true, 0.75, -0.05)}, rope);
  const Eigen::MatrixX3d carried = grasp.carry(rope);
  // Each held point lands on its gripper (to within the carried rope's own stretch, < 1 mm here,
  // which the registration's refinement takes out).
  for (const tracker::Attachment& a : grasp.attachments())
    CHECK((tracker::point_at_arc_fraction(carried, a.arc_fraction) - a.gripper_position).norm() < 1e-3);
  // The rope beside them is carried less with the distance along it (Gaussian, 15 cm): the ends,
  // 25 cm away, by about a quarter of the lift; the middle, between both, by more.
  const double end_move = (carried.row(0) - rope.row(0)).norm();
  CHECK(end_move < 0.3 * 0.05);
  CHECK((carried.row(40) - rope.row(40)).norm() < 0.3 * 0.05);
  CHECK((carried.row(20) - rope.row(20)).norm() > end_move);
  // Without attachments: the prior itself.
  GraspTracker none;
  CHECK(none.carry(rope) == rope);
}

TEST_CASE("with the hands as grippers the tracker holds the lifted point", "[tracker][grasp]") {
  const auto scene = synthetic::Scene::make("family:lift:2");
  tracker::TrackerConfig config;
  config.rope.radius = scene.rope_radius();
  tracker::Tracker with(config), without(config);
  tracker::TrackerConfig off = config;
  off.tracking.grasp.enabled = false;
  tracker::Tracker disabled(off);
  int attached = 0, released = 0, held_frames = 0, near = 0, simulated_frames = 0, published_near = 0;
  bool identical = true;
  for (int i = 0; i < scene.frame_count(); ++i) {
    synthetic::SceneFrame f = scene.render(i);
    const tracker::TrackResult plain = without.step(f.frame);
    f.frame.grippers = f.truth.grippers;
    const tracker::TrackResult r = with.step(f.frame);
    const tracker::TrackResult ignored = disabled.step(f.frame);
    // Switched off, gripper input changes nothing, bit for bit.
    identical = identical && ignored.has_state == plain.has_state && ignored.status == plain.status &&
                ignored.nodes == plain.nodes && ignored.velocities == plain.velocities;
    attached += has_event(r, tracker::TrackEvent::kGripperAttached);
    released += has_event(r, tracker::TrackEvent::kGripperReleased);
    if (r.attachments.empty() || !r.has_state) continue;
    ++held_frames;
    // The registration holds the point at its gripper.
    const tracker::Attachment& a = r.attachments.front();
    near += (tracker::point_at_arc_fraction(r.registered_nodes, a.arc_fraction) - a.gripper_position).norm() < 0.005;
    // Where the simulated rope is published, it holds the point within 5 mm of it: the
    // simulation lags the hand, the gripper does not.
    if (r.nodes != r.registered_nodes) {
      ++simulated_frames;
      published_near += a.distance < 0.005;
    }
  }
  CHECK(identical);
  CHECK(attached >= 1);
  CHECK(released >= 1);
  INFO(near << " of " << held_frames << " held frames with the registered held point within 5 mm");
  CHECK(held_frames > 20);
  // Not every frame: the end anchoring continues an end hidden under the hand straight, and may
  // move the held point with it (74 of 85 frames here; docs/accuracy.md, "Grippers").
  CHECK(near >= 0.8 * held_frames);
  INFO(published_near << " of " << simulated_frames << " held frames with the simulated held point within 5 mm");
  CHECK(simulated_frames > 10);
  CHECK(published_near == simulated_frames);
}

TEST_CASE("a simulated rope a lifting hand outruns restarts from the pinned registration instead of LOST",
          "[tracker][grasp]") {
  // family:fold:3: one hand lifts an end over the rope. The simulated rope lags it onto empty table
  // (contradicted); the registration, pinned to the gripper and mostly seen, is not. Before the
  // restart this scene was LOST on 142 frames and never tracked again.
  const auto scene = synthetic::Scene::make("family:fold:3");
  tracker::TrackerConfig config;
  config.rope.radius = scene.rope_radius();
  tracker::Tracker tracker(config);
  int lost_after_tracking = 0, restarts_while_held = 0;
  bool tracked = false;
  for (int i = 0; i < scene.frame_count(); ++i) {
    synthetic::SceneFrame f = scene.render(i);
    f.frame.grippers = f.truth.grippers;
    const tracker::TrackResult r = tracker.step(f.frame);
    tracked = tracked || r.status == tracker::TrackingStatus::kTracking;
    lost_after_tracking += tracked && r.status == tracker::TrackingStatus::kLost;
    restarts_while_held += !r.attachments.empty() && has_event(r, tracker::TrackEvent::kSimulationRestarted);
  }
  CHECK(lost_after_tracking == 0);
  CHECK(restarts_while_held >= 1);
}
