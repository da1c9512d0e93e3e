// The physics scenes (driver/synthetic/src/physics_scripts): the rope moved by RopePhysics and hands,
// rendered by the scenes' renderer. Ground truth nodes are material points, grasped points follow
// their hands, hand paths are smooth and as fast as the scenes say, the hands and occluders are
// drawn and hide the rope in the truth, out-of-view frames are marked, and a frame does not depend
// on the frames rendered before it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "clean_options.hpp"
#include "physics_scripts.hpp"
#include "props.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "scripts.hpp"

using ropetrack::synthetic::Scene;
using ropetrack::synthetic::SceneFrame;
using ropetrack::synthetic::SceneOptions;
namespace detail = ropetrack::synthetic::detail;

namespace {

constexpr double kRadius = 0.005;
constexpr int kParticles = 81;  // RopePhysicsParams::particles, the scenes' default

detail::PhysicsScene physics(const std::string& name, const SceneOptions& o = clean_options()) {
  return detail::make_physics_scene(name, o, detail::CameraPlacement{});
}

Eigen::Vector3d world(const Scene& scene, const Eigen::Vector3d& camera_point) {
  return scene.camera_to_world() * camera_point;
}

Eigen::Vector3d node(const SceneFrame& f, int k) { return f.truth.nodes.row(k).transpose(); }

bool same_image(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a.reshape(1) != b.reshape(1)) == 0;
}

// Strongly red pixels (the rope's hue band), as a segmenter would count them.
int red_pixels(const cv::Mat& bgr) {
  cv::Mat hsv, low, high;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(0, 100, 50), cv::Scalar(10, 255, 255), low);
  cv::inRange(hsv, cv::Scalar(170, 100, 50), cv::Scalar(180, 255, 255), high);
  return cv::countNonZero(low | high);
}

// Pixels of the light grey glove (unsaturated and bright; the table is green, the rope red, the
// sleeve blue) within `radius` px of `centre`.
int glove_pixels(const cv::Mat& bgr, const Eigen::Vector2d& centre, double radius) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  int count = 0;
  for (int v = 0; v < hsv.rows; ++v)
    for (int u = 0; u < hsv.cols; ++u) {
      if ((Eigen::Vector2d(u, v) - centre).norm() > radius) continue;
      const cv::Vec3b c = hsv.at<cv::Vec3b>(v, u);
      if (c[1] < 40 && c[2] > 90) ++count;
    }
  return count;
}

// Pixels of the blue sleeve (OpenCV hue about 105) anywhere in the image.
int sleeve_pixels(const cv::Mat& bgr) {
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(95, 100, 30), cv::Scalar(120, 255, 255), mask);
  return cv::countNonZero(mask);
}

// Smallest distance between nodes at least `gap` apart along the rope.
double min_far(const Eigen::MatrixX3d& n, int gap) {
  double best = 1e9;
  for (Eigen::Index a = 0; a < n.rows(); ++a)
    for (Eigen::Index b = a + gap; b < n.rows(); ++b) best = std::min(best, (n.row(a) - n.row(b)).norm());
  return best;
}

// Speed of the grasped point, m/s, between target samples k-1 and k (one frame apart).
double target_speed(const detail::GraspRecord& g, size_t k, double fps) {
  return (g.target[k] - g.target[k - 1]).norm() * fps;
}

double horizontal_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).head<2>().norm(); }

}  // namespace

TEST_CASE("physics scenes: each renders, and its rope is simulated, never taut and settled at the start",
          "[synthetic][physics_scenes]") {
  const std::vector<std::string> names = detail::physics_script_names();
  REQUIRE(names.size() == 8);
  const std::vector<std::string> all = Scene::names();
  for (const std::string& name : names) {
    INFO(name);
    CHECK(std::count(all.begin(), all.end(), name) == 1);
    CHECK(detail::is_physics_script(name));
    const Scene scene = Scene::make(name, clean_options());
    CHECK(scene.description().rfind("physics: ", 0) == 0);
    CHECK(scene.frame_count() >= 150);
    CHECK(scene.frame_count() <= 330);
    const detail::PhysicsScene ps = physics(name);
    CHECK(static_cast<int>(ps.particles.size()) == scene.frame_count() - scene.background_frames());
    CHECK(ps.taut_substeps == 0);
    CHECK(ps.settle_speed < 1e-3);
    CHECK_FALSE(ps.grasps.empty());
    int present = 0;
    for (int i = scene.background_frames(); i < scene.frame_count(); i += 10) {
      const SceneFrame f = scene.render(i);
      REQUIRE(f.frame.is_valid());
      if (!f.truth.rope_present) continue;
      ++present;
      CHECK(f.truth.nodes.rows() == 50);
      CHECK(red_pixels(f.frame.bgr) > 150);
    }
    CHECK(present > 10);
    // Nothing moves the rope before the first hand touches it: the settled rope lies still.
    int first_grasp = scene.frame_count();
    for (const auto& g : ps.grasps) first_grasp = std::min(first_grasp, g.grasp_frame);
    REQUIRE(first_grasp > 5);
    CHECK((ps.particles[static_cast<size_t>(first_grasp)] - ps.particles[0]).cwiseAbs().maxCoeff() < 1e-6);
  }
  CHECK_THROWS_AS(physics("phys_nope"), std::invalid_argument);
  CHECK_FALSE(detail::is_physics_script("static"));
}

TEST_CASE("physics scenes: truth nodes are material points at equal arc length of the physical rope",
          "[synthetic][physics_scenes]") {
  // 3921 truth nodes are the 50 nodes' material points (every 80th) and the 81 particles' (every 49th) at
  // once, on the particle polyline. Node k of the default 50 must be the fine node 80 k, and the rope
  // between two of them, measured along the fine nodes, L/49 long within 1 %.
  const int fine_n = 49 * 80 + 1;
  for (const std::string& name : detail::physics_script_names()) {
    const Scene coarse = Scene::make(name, clean_options());
    const Scene fine = Scene::make(name, clean_options(fine_n));
    double worst_coarse_match = 0, worst_along = 0, worst_particle = 0;
    int checked = 0;
    for (int i = coarse.background_frames(); i < coarse.frame_count(); i += 3) {
      const SceneFrame a = coarse.render(i), b = fine.render(i);
      REQUIRE(a.truth.rope_present == b.truth.rope_present);
      if (!a.truth.rope_present) continue;
      ++checked;
      REQUIRE(b.truth.nodes.rows() == fine_n);
      for (int k = 0; k < 50; ++k)
        worst_coarse_match = std::max(worst_coarse_match, (node(a, k) - node(b, 80 * k)).norm());
      for (int k = 0; k < 49; ++k) {
        double along = 0;
        for (int j = 80 * k; j < 80 * (k + 1); ++j) along += (node(b, j + 1) - node(b, j)).norm();
        worst_along = std::max(worst_along, std::abs(along * 49.0 - 1.0));
      }
      for (int p = 0; p + 1 < kParticles; ++p)  // neighbouring particles: segment strain
        worst_particle =
            std::max(worst_particle, std::abs((node(b, 49 * (p + 1)) - node(b, 49 * p)).norm() * 80.0 - 1.0));
    }
    INFO(name << ": " << checked << " frames; node vs fine node " << worst_coarse_match
              << " m, arc between nodes off by " << 100 * worst_along << " %, particle spacing off by "
              << 100 * worst_particle << " %");
    CHECK(checked > 30);
    CHECK(worst_coarse_match < 1e-9);
    CHECK(worst_along < 0.01);
    CHECK(worst_particle < 0.01);
  }
}

TEST_CASE("physics scenes: a grasped point follows its hand, and hand paths are smooth",
          "[synthetic][physics_scenes]") {
  // With 81 truth nodes node p is particle p, the material point a grasp pins.
  for (const std::string& name : detail::physics_script_names()) {
    const SceneOptions o = clean_options(kParticles);
    const Scene scene = Scene::make(name, o);
    const detail::PhysicsScene ps = physics(name, o);
    const int bg = scene.background_frames();
    for (const detail::GraspRecord& g : ps.grasps) {
      INFO(name << ", grasp at s = " << g.s);
      const int p = static_cast<int>(std::lround(g.s * (kParticles - 1)));
      REQUIRE(g.release_frame > g.grasp_frame);
      REQUIRE(static_cast<int>(g.target.size()) == g.release_frame - g.grasp_frame + 1);
      double worst = 0;
      int present = 0;
      for (int j = g.grasp_frame; j <= g.release_frame; ++j) {
        const SceneFrame f = scene.render(bg + j);
        if (!f.truth.rope_present) continue;
        ++present;
        worst = std::max(worst, (world(scene, node(f, p)) - g.target[static_cast<size_t>(j - g.grasp_frame)]).norm());
      }
      CHECK(present > 10);
      CHECK(worst < 1e-9);
      // The hand picks the point up where it lies and moves it smoothly: no jump at the start, and
      // bounded acceleration (second differences of the path).
      CHECK((g.target[1] - g.target[0]).norm() * o.fps < 0.02);
      double max_accel = 0;
      for (size_t k = 2; k < g.target.size(); ++k)
        max_accel = std::max(max_accel, (g.target[k] - 2 * g.target[k - 1] + g.target[k - 2]).norm() * o.fps * o.fps);
      CHECK(max_accel < 6.0);  // m/s^2
    }
  }
}

TEST_CASE("physics scenes: each hand is a gripper, closed on the held material point while it holds it",
          "[synthetic][physics_scenes][grippers]") {
  // Issue 24: the truth carries the robot's grippers. While a (grasping) hand holds the rope its
  // gripper is closed, and its centre point is the held material point; otherwise it is open.
  for (const std::string& name : detail::physics_script_names()) {
    const SceneOptions o = clean_options(kParticles);
    const Scene scene = Scene::make(name, o);
    const detail::PhysicsScene ps = physics(name, o);
    const int bg = scene.background_frames();
    for (size_t h = 0; h < ps.grasps.size(); ++h) {
      const detail::GraspRecord& g = ps.grasps[h];
      if (g.release_frame <= g.grasp_frame) continue;
      INFO(name << ", hand " << h);
      const int p = static_cast<int>(std::lround(g.s * (kParticles - 1)));
      int closed = 0, open_or_absent = 0;
      for (int j = std::max(0, g.grasp_frame - 5); j <= g.release_frame + 5 && bg + j < scene.frame_count(); ++j) {
        const SceneFrame f = scene.render(bg + j);
        const auto it = std::find_if(f.truth.grippers.begin(), f.truth.grippers.end(),
                                     [&](const ropetrack::GripperState& s) { return s.id == static_cast<int>(h); });
        const bool holding = j >= g.grasp_frame && j < g.release_frame && !g.push;
        if (it == f.truth.grippers.end() || !it->closed) {
          ++open_or_absent;
          CHECK_FALSE(holding);
          continue;
        }
        ++closed;
        CHECK(holding);
        if (f.truth.rope_present) CHECK((it->position - node(f, p)).norm() < 1e-9);
      }
      CHECK((g.push ? closed == 0 : closed > 10));
      CHECK(open_or_absent >= 5);
    }
  }
  // A scene without hands has no grippers.
  CHECK(Scene::make("static").render(20).truth.grippers.empty());
}

TEST_CASE("physics scenes: the stated speeds, distances and shapes, measured from the truth",
          "[synthetic][physics_scenes]") {
  const SceneOptions o = clean_options();
  const double fps = o.fps;
  // Speed of truth node k between frames i-1 and i (both present), m/s.
  const auto node_speed = [&](const Scene& s, int i, int k) {
    return (node(s.render(i), k) - node(s.render(i - 1), k)).norm() * fps;
  };
  SECTION("an end dragged along a curve at 0.15 and 0.3 m/s, 0.8 m of path") {
    for (const auto& [name, speed] :
         {std::pair<std::string, double>{"phys_drag_slow", 0.15}, {"phys_drag_fast", 0.3}}) {
      INFO(name);
      const Scene scene = Scene::make(name, o);
      const detail::PhysicsScene ps = physics(name);
      REQUIRE(ps.grasps.size() == 1);
      const detail::GraspRecord& g = ps.grasps[0];
      CHECK(g.s == 0.0);  // truth node 0
      std::vector<double> speeds;
      double fastest = 0, path = 0;
      for (int j = g.grasp_frame + 1; j <= g.release_frame; ++j) {
        const double v = node_speed(scene, scene.background_frames() + j, 0);
        speeds.push_back(v);
        fastest = std::max(fastest, v);
        path += v / fps;
      }
      std::sort(speeds.begin(), speeds.end());
      CHECK(speeds[speeds.size() / 2] == Approx(speed).epsilon(0.02));  // most of the path at the stated speed
      CHECK(fastest < speed * 1.02);
      CHECK(path == Approx(0.8 + 2 * 0.015).margin(0.01));  // 0.8 m along the table, lifted 1.5 cm and down
      // The path is a curve (a 0.8 m arc of radius 0.5 m: 0.72 m chord), and the rope followed it.
      CHECK(horizontal_distance(g.target.front(), g.target.back()) == Approx(0.717).margin(0.01));
      const SceneFrame first = scene.render(scene.background_frames());
      const SceneFrame last = scene.render(scene.frame_count() - 1);
      CHECK((last.truth.nodes - first.truth.nodes).rowwise().norm().minCoeff() > 0.1);  // all of it moved
    }
  }
  SECTION("an end pulled fast: about 0.5 m in about 1 s, peak at least 0.6 m/s") {
    const Scene scene = Scene::make("phys_pull_fast", o);
    const detail::PhysicsScene ps = physics("phys_pull_fast");
    const detail::GraspRecord& g = ps.grasps.at(0);
    CHECK(g.s == 1.0);  // truth node 49
    double peak = 0;
    int fast_frames = 0;  // frames faster than 0.1 m/s
    for (int j = g.grasp_frame + 1; j <= g.release_frame; ++j) {
      const double v = node_speed(scene, scene.background_frames() + j, 49);
      peak = std::max(peak, v);
      fast_frames += v > 0.1;
    }
    CHECK(peak >= 0.6);
    CHECK(peak < 1.0);
    CHECK(fast_frames <= 33);  // the pull takes about a second
    CHECK(horizontal_distance(g.target.front(), g.target.back()) == Approx(0.5).margin(1e-9));
  }
  SECTION("the middle lifted 2-5 cm and carried 0.3 m at 0.1 m/s") {
    const SceneOptions o81 = clean_options(kParticles);
    const Scene scene = Scene::make("phys_lift_middle", o81);
    const detail::PhysicsScene ps = physics("phys_lift_middle", o81);
    const detail::GraspRecord& g = ps.grasps.at(0);
    CHECK(g.s == 0.5);  // particle 40
    double lift = 0, moved = 0;
    std::vector<double> speeds;
    for (size_t k = 1; k < g.target.size(); ++k) {
      lift = std::max(lift, g.target[k].z() - kRadius);
      moved = std::max(moved, horizontal_distance(g.target[k], g.target[0]));
      if (std::abs(g.target[k].z() - g.target[k - 1].z()) < 1e-9)  // carried, not lifting or lowering
        speeds.push_back(horizontal_distance(g.target[k], g.target[k - 1]) * fps);
    }
    CHECK(lift >= 0.02);
    CHECK(lift <= 0.05);
    CHECK(moved == Approx(0.3).margin(0.005));
    std::sort(speeds.begin(), speeds.end());
    REQUIRE(speeds.size() > 60);
    CHECK(speeds[speeds.size() / 2] == Approx(0.1).epsilon(0.03));
    CHECK(speeds.back() < 0.102);
    // The truth sees it lifted: the held particle 40 is the highest point.
    const SceneFrame f = scene.render(scene.background_frames() + (g.grasp_frame + g.release_frame) / 2);
    double top = 0;
    int top_node = -1;
    for (int k = 0; k < kParticles; ++k) {
      const double z = world(scene, node(f, k)).z();
      if (z > top) {
        top = z;
        top_node = k;
      }
    }
    CHECK(top_node == 40);
    CHECK(top == Approx(kRadius + 0.035).margin(1e-9));
  }
  SECTION("two hands fold the rope into a U") {
    const Scene scene = Scene::make("phys_fold_u", o);
    const detail::PhysicsScene ps = physics("phys_fold_u");
    REQUIRE(ps.grasps.size() == 2);
    const SceneFrame first = scene.render(scene.background_frames());
    const SceneFrame last = scene.render(scene.frame_count() - 1);
    const Eigen::Vector3d a = world(scene, node(last, 0)), b = world(scene, node(last, 49)),
                          mid = world(scene, node(last, 24));
    CHECK((world(scene, node(first, 0)) - world(scene, node(first, 49))).norm() > 0.9);  // nearly straight first
    CHECK((a - b).norm() < 0.3);  // then the ends are close together
    CHECK((0.5 * (a + b) - mid).norm() > 0.3);  // and the bend is far from them: a U
    // Both arms run side by side: the nodes of one arm have a partner on the other arm 20-40 cm away
    // (the ends 24 cm apart, the bend a little wider).
    for (int k = 0; k < 15; ++k) {
      const double across = (node(last, k) - node(last, 49 - k)).norm();
      CHECK(across > 0.2);
      CHECK(across < 0.4);
    }
    CHECK(min_far(last.truth.nodes, 4) > 0.04);  // not crossing itself
  }
  SECTION("a slow push at 0.05 m/s") {
    const detail::PhysicsScene ps = physics("phys_push_distractor");
    const detail::GraspRecord& g = ps.grasps.at(0);
    double fastest = 0;
    for (size_t k = 1; k < g.target.size(); ++k) fastest = std::max(fastest, target_speed(g, k, fps));
    CHECK(fastest == Approx(0.05).epsilon(0.01));
    CHECK(horizontal_distance(g.target.front(), g.target.back()) == Approx(0.12).margin(1e-9));
    for (const auto& t : g.target) CHECK(t.z() == Approx(kRadius).margin(1e-12));  // pushed along the table
  }
  SECTION("a slow drag under a passing occluder") {
    const detail::PhysicsScene ps = physics("phys_drag_occluder");
    const detail::GraspRecord& g = ps.grasps.at(0);
    double fastest = 0;
    for (size_t k = 1; k < g.target.size(); ++k) fastest = std::max(fastest, target_speed(g, k, fps));
    CHECK(fastest == Approx(0.08).epsilon(0.01));
    CHECK(horizontal_distance(g.target.front(), g.target.back()) == Approx(0.35).margin(1e-9));
  }
}

TEST_CASE("physics scenes: the hands are drawn where the grasps are, not in the rope's colour",
          "[synthetic][physics_scenes]") {
  for (const std::string& name : detail::physics_script_names()) {
    const Scene scene = Scene::make(name, clean_options());
    const detail::PhysicsScene ps = physics(name);
    const auto& k = scene.intrinsics();
    const int bg = scene.background_frames();
    // Before any hand comes in, no glove or sleeve anywhere.
    const SceneFrame empty = scene.render(bg);
    CHECK(glove_pixels(empty.frame.bgr, {k.cx, k.cy}, 1e4) == 0);
    CHECK(sleeve_pixels(empty.frame.bgr) == 0);
    for (const detail::GraspRecord& g : ps.grasps) {
      INFO(name << ", grasp at s = " << g.s);
      for (int j = g.grasp_frame; j <= g.release_frame; j += std::max(1, (g.release_frame - g.grasp_frame) / 4)) {
        const SceneFrame f = scene.render(bg + j);
        const Eigen::Vector3d held =
            scene.camera_to_world().inverse() * g.target[static_cast<size_t>(j - g.grasp_frame)];
        if (held.z() < 0.1) continue;
        const Eigen::Vector2d px = k.project(held);
        if (px.x() < 0 || px.y() < 0 || px.x() > k.width - 1 || px.y() > k.height - 1) continue;  // carried out of view
        INFO("frame " << bg + j);
        CHECK(glove_pixels(f.frame.bgr, px, 40) > 100);
        CHECK(sleeve_pixels(f.frame.bgr) > 300);
      }
    }
    // Every box is a glove, a sleeve or an occluder, never in the rope's red, except the red box
    // that phys_push_distractor puts down on purpose.
    const SceneOptions o = clean_options();
    const detail::ScriptInfo script = detail::make_script(name, o, detail::CameraPlacement{});
    int boxes = 0;
    for (int i = bg; i < scene.frame_count(); i += 5)
      for (const detail::Box& box : script.script((i - bg) / o.fps).boxes) {
        ++boxes;
        const bool hand_or_occluder = box.albedo == detail::kGloveGrey || box.albedo == detail::kSleeveBlue ||
                                      box.albedo == detail::kOccluderGrey;
        CHECK((hand_or_occluder || (name == "phys_push_distractor" && box.albedo == detail::kDistractorRed)));
      }
    CHECK(boxes > 0);
  }
  // The glove and sleeve cover the grasped point from the camera.
  const Scene lift = Scene::make("phys_lift_middle", clean_options());
  const detail::PhysicsScene ps = physics("phys_lift_middle");
  const int mid_frame = lift.background_frames() + (ps.grasps[0].grasp_frame + ps.grasps[0].release_frame) / 2;
  const SceneFrame f = lift.render(mid_frame);
  CHECK(f.truth.node_occluded[24]);
  CHECK(f.truth.node_occluded[25]);
  CHECK_FALSE(f.truth.node_occluded[0]);
  CHECK_FALSE(f.truth.node_occluded[49]);
}

TEST_CASE("physics scenes: the occluded fraction rises where the forearm or the occluder covers the rope",
          "[synthetic][physics_scenes]") {
  const SceneOptions o = clean_options();
  {
    const Scene scene = Scene::make("phys_lift_middle", o);
    const detail::PhysicsScene ps = physics("phys_lift_middle");
    const detail::GraspRecord& g = ps.grasps.at(0);
    const int bg = scene.background_frames();
    CHECK(scene.render(bg).truth.occluded_fraction == 0.0);
    CHECK(scene.render(scene.frame_count() - 1).truth.occluded_fraction == 0.0);
    double least_held = 1;
    for (int j = g.grasp_frame; j <= g.release_frame; j += 5)
      least_held = std::min(least_held, scene.render(bg + j).truth.occluded_fraction);
    CHECK(least_held > 0.08);  // the forearm, reaching in from the camera's side, hides the middle
  }
  {
    const Scene scene = Scene::make("phys_drag_occluder", o);
    const int bg = scene.background_frames();
    // The box crosses from t = 1.5 s to 6 s; over the rope's middle around t = 3.75 s.
    double during = 0, outside = 0;
    for (int i = bg; i < scene.frame_count(); i += 3) {
      const double t = (i - bg) / o.fps;
      const double occ = scene.render(i).truth.occluded_fraction;
      if (t > 3.4 && t < 4.1) during = std::max(during, occ);
      if (t < 1.5 || t > 6.0) outside = std::max(outside, occ);
    }
    CHECK(during > 0.25);
    CHECK(outside < 0.1);  // only the hand on the dragged end
    CHECK(during > 4 * outside);
  }
}

TEST_CASE("physics scenes: the rope carried out of view is not present, and comes back in a new shape",
          "[synthetic][physics_scenes]") {
  const SceneOptions o = clean_options();
  const Scene scene = Scene::make("phys_lift_away", o);
  const auto& k = scene.intrinsics();
  const int bg = scene.background_frames();
  std::vector<int> present;
  int gone_without_red = 0;
  for (int i = bg; i < scene.frame_count(); ++i) {
    const SceneFrame f = scene.render(i);
    if (f.truth.rope_present) {
      present.push_back(i);
      // Present means all of it is in the image.
      for (int n = 0; n < 50; ++n) {
        const Eigen::Vector2d px = k.project(node(f, n));
        CHECK((px.x() >= 0 && px.y() >= 0 && px.x() <= k.width - 1 && px.y() <= k.height - 1));
      }
    } else {
      CHECK(f.truth.occluded_fraction == 0.0);
      gone_without_red += red_pixels(f.frame.bgr) == 0;
    }
  }
  REQUIRE(present.size() > 100);
  // One gap: present, then away (part of that time wholly out of view), then back.
  int gaps = 0;
  for (size_t q = 1; q < present.size(); ++q) gaps += present[q] > present[q - 1] + 1;
  CHECK(gaps == 1);
  CHECK(gone_without_red >= 10);
  CHECK(present.front() == bg);
  CHECK(present.back() == scene.frame_count() - 1);
  const SceneFrame first = scene.render(present.front()), last = scene.render(present.back());
  CHECK((last.truth.nodes - first.truth.nodes).rowwise().norm().mean() > 0.2);  // elsewhere
  CHECK(min_far(last.truth.nodes, 4) > 0.04);  // not crossing itself
  // A different shape: the laid-down rope has a hook, its ends' directions differ by far more than
  // the first shape's.
  const auto end_angle = [&](const SceneFrame& f) {
    const Eigen::Vector3d a = node(f, 8) - node(f, 0), b = node(f, 49) - node(f, 41);
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
  };
  CHECK(end_angle(last) > end_angle(first) + 1.0);
  for (int i : {present.front(), present.back()})
    for (int n = 0; n < 50; ++n) CHECK(world(scene, node(scene.render(i), n)).z() == Approx(kRadius).margin(1e-4));
}

TEST_CASE("physics scenes: a red box is put down beside the pushed rope, never touching it",
          "[synthetic][physics_scenes]") {
  const SceneOptions o = clean_options();
  const Scene scene = Scene::make("phys_push_distractor", o);
  const detail::ScriptInfo script = detail::make_script("phys_push_distractor", o, detail::CameraPlacement{});
  const int bg = scene.background_frames();
  const int red_start = red_pixels(scene.render(bg).frame.bgr);
  const int red_end = red_pixels(scene.render(scene.frame_count() - 1).frame.bgr);
  CHECK(red_end > red_start + 100);
  double closest = 1e9;
  int with_box = 0;
  for (int i = bg; i < scene.frame_count(); i += 2) {
    const detail::WorldState w = script.script((i - bg) / o.fps);
    const SceneFrame f = scene.render(i);
    for (const detail::Box& box : w.boxes) {
      if (box.albedo != detail::kDistractorRed) continue;  // the rope's own red
      ++with_box;
      for (int n = 0; n < 50; ++n) {
        const Eigen::Vector3d local = box.axes.transpose() * (world(scene, node(f, n)) - box.centre);
        const Eigen::Vector3d outside = (local.cwiseAbs() - box.half).cwiseMax(0.0);
        closest = std::min(closest, outside.norm());
      }
    }
  }
  CHECK(with_box > 40);
  CHECK(closest > 0.03);
  CHECK(closest < 0.12);  // beside it
}

TEST_CASE("physics scenes: a frame rendered alone equals the frame rendered after others (bit-identical)",
          "[synthetic][physics_scenes]") {
  for (const std::string& name : detail::physics_script_names()) {
    INFO(name);
    const Scene alone = Scene::make(name);  // with noise
    const Scene after = Scene::make(name);
    const int n = after.frame_count();
    for (int i = 0; i < n; i += 5) (void)after.render(n - 1 - i);  // others first, backwards
    for (int i : {alone.background_frames() + 3, n / 2, n - 2}) {
      const SceneFrame a = alone.render(i);
      (void)after.render(i - 1);
      const SceneFrame b = after.render(i);
      CHECK(same_image(a.frame.bgr, b.frame.bgr));
      CHECK(same_image(a.frame.depth_mm, b.frame.depth_mm));
      CHECK(a.truth.nodes == b.truth.nodes);
      CHECK(a.truth.node_occluded == b.truth.node_occluded);
      CHECK(a.truth.occluded_fraction == b.truth.occluded_fraction);
      CHECK(a.truth.rope_present == b.truth.rope_present);
    }
  }
}

TEST_CASE("physics scenes: a longer run keeps the same frames, and the rope then lies still",
          "[synthetic][physics_scenes]") {
  SceneOptions longer = clean_options();
  longer.frames = 400;
  const Scene a = Scene::make("phys_pull_fast", clean_options());
  const Scene b = Scene::make("phys_pull_fast", longer);
  CHECK(b.frame_count() == 400);
  for (int i : {20, 60, a.frame_count() - 1}) {
    CHECK(a.render(i).truth.nodes == b.render(i).truth.nodes);
    CHECK(same_image(a.render(i).frame.bgr, b.render(i).frame.bgr));
  }
  const Eigen::MatrixX3d late = b.render(399).truth.nodes;
  CHECK((late - b.render(300).truth.nodes).cwiseAbs().maxCoeff() < 1e-4);
  SceneOptions shorter = clean_options();
  shorter.frames = 13;
  const Scene c = Scene::make("phys_pull_fast", shorter);
  CHECK(c.frame_count() == 13);
  CHECK(c.render(12).truth.nodes == a.render(12).truth.nodes);
}
