// End anchoring: a rope whose nodes slid along it is moved back when the image shows one end
// running onto empty table while the other is hidden by a hand; nothing moves otherwise.
#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include "ropetrack/estimator/tracker/end_anchor.hpp"

using namespace ropetrack;
using namespace ropetrack::tracker;

namespace {

constexpr double kDepth = 1.0;  // the rope lies along x at y = 0, 1 m in front of the camera

// Nodes from x0 to x1, equally spaced.
Eigen::MatrixX3d rope_nodes(double x0, double x1, int n = 51) {
  Eigen::MatrixX3d nodes(n, 3);
  for (int k = 0; k < n; ++k) nodes.row(k) << x0 + (x1 - x0) * k / (n - 1), 0.0, kDepth;
  return nodes;
}

Eigen::MatrixX3d cloud_between(double x0, double x1) {
  const int n = static_cast<int>((x1 - x0) / 0.005) + 1;
  return rope_nodes(x0, x1, n);
}

struct Scene {
  CameraIntrinsics intrinsics;
  cv::Mat rope = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::Mat foreground = cv::Mat::zeros(480, 640, CV_8UC1);

  int u(double x) const { return static_cast<int>(std::lround(intrinsics.fx * x / kDepth + intrinsics.cx)); }
  int v0() const { return static_cast<int>(std::lround(intrinsics.cy)); }
  void seen_rope(double x0, double x1) {
    cv::line(rope, {u(x0), v0()}, {u(x1), v0()}, 255, 5);
    cv::line(foreground, {u(x0), v0()}, {u(x1), v0()}, 255, 5);
  }
  void hand(double x0, double x1) {  // an occluder over the rope between x0 and x1, 4 cm wide
    cv::rectangle(foreground, cv::Point(u(x0), v0() - 21), cv::Point(u(x1), v0() + 21), 255, cv::FILLED);
  }
  void held_by_two_hands(double x0, double x1) {  // seen between x0 and x1, a hand past each end
    seen_rope(x0, x1);
    hand(x0 - 0.15, x0);
    hand(x1, x1 + 0.18);
  }
  ImageEvidence evidence() const {
    ImageEvidence e;
    e.rope_mask = &rope;
    e.raw_foreground = &foreground;
    e.intrinsics = intrinsics;
    return e;
  }
};

}  // namespace

TEST_CASE("pixel evidence tells rope from occluder from empty table", "[tracker][end_anchor]") {
  Scene scene;
  scene.seen_rope(-0.2, 0.0);
  scene.hand(0.1, 0.2);
  const ImageEvidence e = scene.evidence();
  CHECK(e.at({-0.1, 0.0, kDepth}) == PixelEvidence::kRope);
  CHECK(e.at({0.15, 0.0, kDepth}) == PixelEvidence::kHidden);
  CHECK(e.at({0.3, 0.0, kDepth}) == PixelEvidence::kFree);
  CHECK(e.at({0.0, 0.0, -1.0}) == PixelEvidence::kUnknown);  // behind the camera
  CHECK(e.at({5.0, 0.0, kDepth}) == PixelEvidence::kUnknown);  // outside the image
}

TEST_CASE("nodes slid past the free end move back under the hand that hides the other end", "[tracker][end_anchor]") {
  // The rope runs from -0.55 to 0.45; a hand hides it left of -0.50. The nodes slid 5 cm to the
  // right: they run from -0.50 to 0.50, 5 cm onto empty table.
  Scene scene;
  scene.seen_rope(-0.50, 0.45);
  scene.hand(-0.62, -0.50);
  Eigen::MatrixX3d nodes = rope_nodes(-0.50, 0.50);
  const EndSlide slide = anchor_ends(nodes, cloud_between(-0.50, 0.45), scene.evidence(), {});
  CHECK(slide.last_contradicted);
  CHECK_FALSE(slide.first_contradicted);
  CHECK(slide.slide == Approx(-0.05).margin(0.004));
  CHECK(nodes(50, 0) == Approx(0.45).margin(0.004));
  CHECK(nodes(0, 0) == Approx(-0.55).margin(0.004));
  CHECK(nodes.col(1).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("the same overhang is left alone when the other end is seen free too", "[tracker][end_anchor]") {
  // No hand: both ends are in view, so the overhang says the length is wrong, not the nodes' places.
  Scene scene;
  scene.seen_rope(-0.50, 0.45);
  Eigen::MatrixX3d nodes = rope_nodes(-0.50, 0.50);
  const Eigen::MatrixX3d before = nodes;
  const EndSlide slide = anchor_ends(nodes, cloud_between(-0.50, 0.45), scene.evidence(), {});
  CHECK(slide.last_contradicted);
  CHECK(slide.slide == 0.0);
  CHECK(nodes == before);
}

TEST_CASE("an overhang under an occluder is not moved", "[tracker][end_anchor]") {
  // A box hides the rope right of 0.45: the nodes there are where the rope may well be.
  Scene scene;
  scene.seen_rope(-0.50, 0.45);
  scene.hand(0.45, 0.60);
  Eigen::MatrixX3d nodes = rope_nodes(-0.50, 0.50);
  const Eigen::MatrixX3d before = nodes;
  const EndSlide slide = anchor_ends(nodes, cloud_between(-0.50, 0.45), scene.evidence(), {});
  CHECK_FALSE(slide.last_contradicted);
  CHECK(nodes == before);
}

TEST_CASE("a hidden end bent onto empty table is continued straight under the hand", "[tracker][end_anchor]") {
  // Seen from -0.50 to 0.40, held by a hand right of 0.40; the last 10 cm of nodes bend away
  // (in y) onto the table, the straight continuation runs under the hand.
  Scene scene;
  scene.seen_rope(-0.50, 0.40);
  scene.hand(0.40, 0.55);
  Eigen::MatrixX3d nodes = rope_nodes(-0.50, 0.50);
  for (Eigen::Index k = 0; k < nodes.rows(); ++k)
    if (nodes(k, 0) > 0.40) nodes(k, 1) = 1.5 * (nodes(k, 0) - 0.40);  // 15 cm off at the end
  const EndSlide slide = anchor_ends(nodes, cloud_between(-0.50, 0.40), scene.evidence(), {});
  CHECK(slide.straightened_last);
  CHECK(slide.slide == 0.0);
  CHECK(std::abs(nodes(50, 1)) < 0.002);
  CHECK(nodes(50, 0) > 0.48);
}

TEST_CASE("end anchoring off changes nothing", "[tracker][end_anchor]") {
  Scene scene;
  scene.seen_rope(-0.50, 0.45);
  scene.hand(-0.62, -0.50);
  Eigen::MatrixX3d nodes = rope_nodes(-0.50, 0.50);
  const Eigen::MatrixX3d before = nodes;
  EndAnchorOptions off;
  off.enabled = false;
  anchor_ends(nodes, cloud_between(-0.50, 0.45), scene.evidence(), off);
  CHECK(nodes == before);
}

TEST_CASE("with both ends under hands the nodes keep the prior's places along the rope", "[tracker][end_anchor]") {
  // The rope runs from -0.52 to 0.48; hands hide it left of -0.45 and right of 0.40. The prior
  // had the nodes right; the registration slid them 3 cm to the left, which nothing in the image
  // contradicts: both ends still end under a hand.
  Scene scene;
  scene.held_by_two_hands(-0.45, 0.40);
  const Eigen::MatrixX3d prior = rope_nodes(-0.52, 0.48);
  Eigen::MatrixX3d nodes = rope_nodes(-0.55, 0.45);
  const EndSlide slide = anchor_ends(nodes, cloud_between(-0.45, 0.40), scene.evidence(), {}, &prior);
  CHECK(slide.held);
  CHECK_FALSE(slide.first_seen);
  CHECK_FALSE(slide.last_seen);
  CHECK(slide.slide == Approx(0.03).margin(0.002));
  CHECK((nodes - prior).rowwise().norm().maxCoeff() < 0.002);

  // Without the prior (or with the hold off) the frame alone decides: nothing moves.
  Eigen::MatrixX3d alone = rope_nodes(-0.55, 0.45);
  const EndSlide no_prior = anchor_ends(alone, cloud_between(-0.45, 0.40), scene.evidence(), {});
  CHECK_FALSE(no_prior.held);
  CHECK((alone - rope_nodes(-0.55, 0.45)).cwiseAbs().maxCoeff() < 1e-9);  // straightened in place
  EndAnchorOptions no_hold;
  no_hold.hold_when_hidden = false;
  Eigen::MatrixX3d off = rope_nodes(-0.55, 0.45);
  CHECK_FALSE(anchor_ends(off, cloud_between(-0.45, 0.40), scene.evidence(), no_hold, &prior).held);
  CHECK((off - rope_nodes(-0.55, 0.45)).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("the hold never moves a node into the seen rope", "[tracker][end_anchor]") {
  // The prior lies 8 cm to the right, but the cloud starts 2 cm after node 0: the slide stops
  // there, so the seen rope stays covered.
  Scene scene;
  scene.held_by_two_hands(-0.48, 0.40);
  const Eigen::MatrixX3d prior = rope_nodes(-0.42, 0.58);
  Eigen::MatrixX3d nodes = rope_nodes(-0.50, 0.50);
  CHECK(anchor_ends(nodes, cloud_between(-0.48, 0.40), scene.evidence(), {}, &prior).held);
  CHECK(nodes(0, 0) == Approx(-0.48).margin(0.003));
}

TEST_CASE("an end is seen when the cloud reaches it and the table is seen past it", "[tracker][end_anchor]") {
  Scene scene;
  scene.seen_rope(-0.50, 0.50);
  scene.hand(0.50, 0.60);  // the last end runs into a hand: not seen as an end
  Eigen::MatrixX3d nodes = rope_nodes(-0.50, 0.50);
  const EndSlide slide = anchor_ends(nodes, cloud_between(-0.50, 0.50), scene.evidence(), {});
  CHECK(slide.first_seen);
  CHECK_FALSE(slide.last_seen);
}

TEST_CASE("a hidden end past a lifted piece falls to the table instead of running on into the air",
          "[tracker][end_anchor]") {
  // The table is the plane z = 1 m, up towards the camera. The rope lies on it from x = -0.50,
  // rises at 45° from x = 0.30 for 10 cm (a hand lifting it by a point) and is seen up to there;
  // the hand hides the rest. The registration left the hidden 15 cm running on straight up.
  const Eigen::Isometry3d camera_to_table =
      Eigen::Translation3d(0, 0, kDepth) * Eigen::Isometry3d(Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal()));
  auto height = [&](const Eigen::RowVector3d& p) { return (camera_to_table * p.transpose()).z(); };
  const double c = std::sqrt(0.5);
  auto rope_at = [&](double s) -> Eigen::RowVector3d {  // arc length s from x = -0.50
    if (s <= 0.80) return {-0.50 + s, 0.0, kDepth};
    return {0.30 + c * (s - 0.80), 0.0, kDepth - c * (s - 0.80)};
  };
  Eigen::MatrixX3d nodes(51, 3), cloud(181, 3);
  for (int k = 0; k <= 50; ++k) nodes.row(k) = rope_at(1.05 * k / 50);
  for (int k = 0; k <= 180; ++k) cloud.row(k) = rope_at(0.90 * k / 180);
  Scene scene;
  scene.seen_rope(-0.50, 0.33);
  scene.hand(0.33, 0.60);
  ImageEvidence evidence = scene.evidence();
  evidence.camera_to_table = &camera_to_table;
  EndAnchorOptions options;
  options.held_length = 0.02;
  const double end_height = height(rope_at(0.90));
  Eigen::MatrixX3d draped = nodes;
  const EndSlide slide = anchor_ends(draped, cloud, evidence, options);
  REQUIRE(slide.straightened_last);
  CHECK(height(draped.row(50)) < 0.002);  // on the table
  for (int k = 43; k <= 50; ++k) CHECK(height(draped.row(k)) <= end_height + c * options.held_length + 1e-6);
  CHECK((draped.row(42) - nodes.row(42)).norm() < 1e-9);  // the seen rope is not moved
  // Without the table the hidden end is continued straight, 18 cm up.
  Eigen::MatrixX3d straight = nodes;
  anchor_ends(straight, cloud, scene.evidence(), options);
  CHECK(height(straight.row(50)) > 0.15);
}

TEST_CASE("a hidden end longer than a hand covers keeps its shape under a board", "[tracker][end_anchor]") {
  // Seen from -0.50 to 0.05; a board hides everything right of it. The registration bent the
  // hidden 45 cm (a U under the board): not contradicted, it is not straightened.
  auto board = [](Scene& scene, double x0) {
    cv::rectangle(scene.foreground, cv::Point(scene.u(x0), scene.v0() - 100), cv::Point(639, scene.v0() + 100), 255,
                  cv::FILLED);
  };
  auto bent = [](double from, double slope) {
    Eigen::MatrixX3d nodes = rope_nodes(-0.50, 0.50);
    for (Eigen::Index k = 0; k < nodes.rows(); ++k)
      if (nodes(k, 0) > from) nodes(k, 1) = slope * (nodes(k, 0) - from);
    return nodes;
  };
  Scene scene;
  scene.seen_rope(-0.50, 0.05);
  board(scene, 0.05);
  Eigen::MatrixX3d nodes = bent(0.05, 0.3);
  const Eigen::MatrixX3d before = nodes;
  const EndSlide slide = anchor_ends(nodes, cloud_between(-0.50, 0.05), scene.evidence(), {});
  CHECK_FALSE(slide.straightened_last);
  CHECK(nodes == before);
  // The same end 15 cm long (a hand's) is straightened.
  Scene hand;
  hand.seen_rope(-0.50, 0.35);
  board(hand, 0.35);
  Eigen::MatrixX3d short_end = bent(0.35, 1.0);
  CHECK(anchor_ends(short_end, cloud_between(-0.50, 0.35), hand.evidence(), {}).straightened_last);
  CHECK(std::abs(short_end(50, 1)) < 0.04);  // was 0.15; straight on from where the support ends
}
