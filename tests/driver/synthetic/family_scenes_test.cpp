// Scene families drawn at random (driver/synthetic/src/family_scenes): a seed is the same scene bit
// for bit and another seed another scene; every family draws within its stated ranges, starts
// without the rope crossing itself, keeps the rope in view, and its truth is material points;
// bad names are refused naming the input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "clean_options.hpp"
#include "family_scenes.hpp"
#include "physics_staging.hpp"
#include "ropetrack/estimator/perception/segmentation.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "scripts.hpp"

using ropetrack::synthetic::GroundTruth;
using ropetrack::synthetic::Scene;
using ropetrack::synthetic::SceneFrame;
using ropetrack::synthetic::SceneOptions;
namespace detail = ropetrack::synthetic::detail;

namespace {

std::string name_of(const std::string& family, unsigned seed) {
  return "family:" + family + ":" + std::to_string(seed);
}

detail::FamilyScene family(const std::string& family, unsigned seed, const SceneOptions& o = clean_options()) {
  return detail::make_family_scene(name_of(family, seed), o, detail::CameraPlacement{});
}

// Seeds 1-5 of every family, made once for the test cases that read them (a scene is made in
// about 60 ms, most of it the simulation).
const detail::FamilyScene& cached_draw(const std::string& f, unsigned seed) {
  static std::map<std::string, detail::FamilyScene> cache;
  const std::string name = name_of(f, seed);
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, family(f, seed)).first;
  return it->second;
}
const Scene& cached_scene(const std::string& f, unsigned seed) {
  static std::map<std::string, Scene> cache;
  const std::string name = name_of(f, seed);
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, Scene::make(name, clean_options())).first;
  return it->second;
}

// A drawn value from Scene::parameters() (as text there).
double parameter(const Scene& scene, const std::string& key) {
  for (const auto& [name, value] : scene.parameters())
    if (name == key) return std::stod(value);
  FAIL("no parameter " << key);
  return 0;
}

bool same_image(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a.reshape(1) != b.reshape(1)) == 0;
}

bool same_truth(const GroundTruth& a, const GroundTruth& b) {
  return a.rope_present == b.rope_present && a.nodes == b.nodes && a.node_occluded == b.node_occluded &&
         a.occluded_fraction == b.occluded_fraction;
}

Eigen::Vector3d world_node(const Scene& scene, const GroundTruth& t, int k) {
  return scene.camera_to_world() * Eigen::Vector3d(t.nodes.row(k).transpose());
}

// Do the plan-view segments (a, b) and (c, d) cross?
bool segments_cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const auto side = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return (q - p).x() * (r - p).y() - (q - p).y() * (r - p).x();
  };
  return side(a, b, c) * side(a, b, d) < 0 && side(c, d, a) * side(c, d, b) < 0;
}

}  // namespace

TEST_CASE("scene families: diagnostics over seeds 1-70 (attempts, time)", "[.][families_diagnostics]") {
  for (const std::string& f : detail::family_names()) {
    int most = 0, total = 0;
    double slowest = 0, sum = 0;
    for (unsigned seed = 1; seed <= 70; ++seed) {
      const auto t0 = std::chrono::steady_clock::now();
      const detail::FamilyScene s = family(f, seed);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      most = std::max(most, s.draw.attempts);
      total += s.draw.attempts;
      slowest = std::max(slowest, ms);
      sum += ms;
    }
    std::printf("%-15s attempts mean %.1f max %d, make mean %.0f ms max %.0f ms\n", f.c_str(), total / 70.0, most,
                sum / 70.0, slowest);
  }
}

TEST_CASE("scene families: a seed gives the same scene bit for bit, another seed another scene",
          "[synthetic][families]") {
  for (const std::string f : {"pull", "cover", "distractor"}) {
    INFO(f);
    const Scene a = Scene::make(name_of(f, 3)), b = Scene::make(name_of(f, 3)), c = Scene::make(name_of(f, 4));
    REQUIRE(a.frame_count() == b.frame_count());
    CHECK(a.parameters() == b.parameters());
    CHECK(a.description() == b.description());
    CHECK(a.parameters() != c.parameters());
    for (const int i : {0, 40, a.frame_count() - 1}) {
      INFO("frame " << i);
      const SceneFrame fa = a.render(i), fb = b.render(i);
      CHECK(same_image(fa.frame.bgr, fb.frame.bgr));
      CHECK(same_image(fa.frame.depth_mm, fb.frame.depth_mm));
      CHECK(same_truth(fa.truth, fb.truth));
    }
    const SceneFrame fa = a.render(40), fc = c.render(40);
    CHECK_FALSE(same_image(fa.frame.bgr, fc.frame.bgr));
    CHECK_FALSE(same_truth(fa.truth, fc.truth));
  }
  // The family seed is the noise seed, whatever SceneOptions::seed says; the draw does not depend on
  // the options (image size, length asked for, noise), so the rope moves the same at any size.
  SceneOptions other;
  other.seed = 99;
  other.width = 320;
  other.height = 240;
  other.frames = 60;
  other.depth_noise = false;
  const Scene d = Scene::make("family:drag:5"), e = Scene::make("family:drag:5", other);
  CHECK(d.parameters() == e.parameters());
  CHECK(e.frame_count() == 60);
  CHECK(d.rope_radius() == e.rope_radius());
  for (const int i : {10, 59}) CHECK(d.truth(i).nodes.isApprox(e.truth(i).nodes, 1e-12));
  SceneOptions seed_99;
  seed_99.seed = 99;
  CHECK(same_image(Scene::make("family:still:2", seed_99).render(20).frame.depth_mm,
                   Scene::make("family:still:2").render(20).frame.depth_mm));
}

TEST_CASE("scene families: Scene::truth is render's truth without the images", "[synthetic][families]") {
  const Scene scene = Scene::make("family:grasp_occluded:2", clean_options());
  for (int i = 0; i < scene.frame_count(); i += 37) CHECK(same_truth(scene.truth(i), scene.render(i).truth));
  const Scene fixed = Scene::make("arm_over", clean_options());
  CHECK(same_truth(fixed.truth(100), fixed.render(100).truth));
  CHECK_THROWS_AS(scene.truth(scene.frame_count()), std::out_of_range);
}

TEST_CASE("scene families: seeds 1-5 of every family draw within the stated ranges", "[synthetic][families]") {
  const ropetrack::perception::SegmentationOptions segmentation;  // the tracker's default colour rule
  const std::vector<std::string> families = detail::family_names();
  REQUIRE(families == std::vector<std::string>{"drag", "pull", "lift", "fold", "push", "cover", "grasp_occluded",
                                               "distractor", "still"});
  for (const std::string& f : families) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const detail::FamilyScene& s = cached_draw(f, seed);
      const detail::FamilyDraw& d = s.draw;
      INFO(f << " seed " << seed << ": " << s.physics.info.description);
      CHECK(d.length >= 0.6);
      CHECK(d.length <= 1.5);
      CHECK(d.radius >= 0.003);
      CHECK(d.radius <= 0.008);
      CHECK(d.frames >= 150);
      CHECK(d.frames <= 250);
      CHECK(d.in_view >= 0.95);
      CHECK(s.physics.taut_substeps == 0);
      CHECK(d.closest > 2 * d.radius);  // the rope never passes through itself
      CHECK(d.hand_speed <= 1.0);
      CHECK(d.look.ambient >= 0.4);
      CHECK(d.look.ambient + d.look.diffuse <= 1.05);
      CHECK(d.look.depth_sigma_mm >= 1.0);
      CHECK(d.look.depth_sigma_mm <= 3.0);
      // The rope's colour is rope to the tracker's default segmentation on its darkest and brightest side.
      for (const double shade : {d.look.ambient, d.look.ambient + d.look.diffuse}) {
        const Eigen::Vector3d bgr = (shade * d.look.rope).array().round();
        CHECK(bgr.maxCoeff() <= 255);
        CHECK(ropetrack::perception::hsv_in_range(static_cast<uint8_t>(bgr[0]), static_cast<uint8_t>(bgr[1]),
                                                  static_cast<uint8_t>(bgr[2]), segmentation));
      }
      const std::vector<std::string> shapes = {"straight", "arc", "u", "s", "loop"};
      CHECK(std::count(shapes.begin(), shapes.end(), d.shape) == 1);
      CHECK(d.hidden_max <= (f == "cover" ? 1.0 : f == "grasp_occluded" ? 0.65 : 0.6));
      if (f == "drag") {
        CHECK(d.hands == 1);
        CHECK(d.at("speed") >= 0.05);
        CHECK(d.at("speed") <= 0.6);
        CHECK(d.hand_speed <= 0.6 * 1.01);
        CHECK(d.lift <= 0.03 + 1e-9);
        CHECK(d.lift >= 0.005 - 1e-9);
        const double grasped = s.physics.grasps.at(0).s;
        CHECK((grasped == 0.0 || grasped == Approx(d.length)));  // an end
      } else if (f == "pull") {
        CHECK(d.at("peak_speed") <= 1.0);
        CHECK(d.hand_speed >= 0.3);
        CHECK(d.lift <= 0.02 + 1e-9);
      } else if (f == "lift") {
        CHECK(d.at("height") >= 0.05);
        CHECK(d.at("height") <= 0.4);
        CHECK(d.lift == Approx(d.at("height")).margin(1e-9));
        CHECK(d.at("carry_speed") <= 0.5);
      } else if (f == "fold") {
        CHECK(d.hands == 2);
        CHECK(d.at("fold_width") >= 0.1);
        CHECK(d.at("fold_width") <= 0.3);
        CHECK(d.at("ends_apart") <= d.at("fold_width") + 0.2);
      } else if (f == "push") {
        CHECK(s.physics.grasps.size() == static_cast<size_t>(d.hands));
        CHECK(d.at("speed") <= 0.3);
        CHECK(d.hand_speed <= 0.3 * 1.01);
        CHECK(d.lift == Approx(0.0).margin(1e-12));  // along the table
      } else if (f == "cover") {
        CHECK(d.at("cover") >= 0.0);
        CHECK(d.at("cover") <= 1.0);
        CHECK(d.at("hidden_in_place") == Approx(d.at("cover")).margin(0.15));
        CHECK(d.at("board_height") >= 0.12);
      } else if (f == "grasp_occluded") {
        CHECK(d.at("hidden_hold") >= 0.3);
        CHECK(d.at("hidden_hold") <= 0.6);
      } else if (f == "distractor") {
        CHECK(d.at("gap") >= 0.05);
        CHECK(d.at("gap") <= 0.15);
        CHECK(d.at("gap_min") >= 0.045);
        CHECK(d.at("gap_max") <= 0.155);
      } else if (f == "still") {
        CHECK(d.hands == 0);
        CHECK(s.physics.grasps.empty());
        CHECK((s.physics.particles.back() - s.physics.particles.front()).cwiseAbs().maxCoeff() < 1e-6);
      }
    }
  }
}

TEST_CASE("scene families: the truth agrees with the draws: hidden shares, the rope in view", "[synthetic][families]") {
  for (const std::string& f : detail::family_names()) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const Scene& scene = cached_scene(f, seed);
      INFO(scene.description());
      const int bg = scene.background_frames();
      int present = 0;
      double most_hidden = 0;
      for (int i = bg; i < scene.frame_count(); ++i) {
        const GroundTruth t = scene.truth(i);
        present += t.rope_present;
        most_hidden = std::max(most_hidden, t.occluded_fraction);
      }
      CHECK(present >= 0.95 * (scene.frame_count() - bg));
      for (int i = bg; i < bg + 10; ++i) CHECK(scene.truth(i).occluded_fraction == 0.0);  // a clear view first
      CHECK(scene.truth(bg).rope_present);
      CHECK(scene.truth(scene.frame_count() - 1).rope_present);
      CHECK(most_hidden == Approx(parameter(scene, "hidden_max")).margin(0.05));
      if (f == "grasp_occluded") {  // the hold's median hidden share, from the truth
        const detail::GraspRecord& g = cached_draw(f, seed).physics.grasps.at(0);
        std::vector<double> shares;
        for (int j = g.grasp_frame; j <= g.release_frame; j += 2)
          shares.push_back(scene.truth(bg + j).occluded_fraction);
        std::sort(shares.begin(), shares.end());
        CHECK(shares[shares.size() / 2] >= 0.28);
        CHECK(shares[shares.size() / 2] <= 0.62);
      }
    }
  }
}

TEST_CASE("scene families: the rope does not cross or touch itself at the start", "[synthetic][families]") {
  for (const std::string& f : detail::family_names()) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const Scene& scene = cached_scene(f, seed);
      INFO(scene.description());
      const GroundTruth t = scene.truth(scene.background_frames());
      REQUIRE(t.rope_present);
      const int n = static_cast<int>(t.nodes.rows());
      std::vector<Eigen::Vector2d> plan;
      for (int k = 0; k < n; ++k) plan.push_back(world_node(scene, t, k).head<2>());
      int crossings = 0;
      double closest = 1e9;
      const int apart = static_cast<int>(std::ceil(0.12 / (scene.rope_length() / (n - 1))));
      for (int a = 0; a + 1 < n; ++a)
        for (int b = a + 2; b + 1 < n; ++b) {
          crossings += segments_cross(plan[a], plan[a + 1], plan[b], plan[b + 1]);
          if (b - a >= apart) closest = std::min(closest, (plan[a] - plan[b]).norm());
        }
      CHECK(crossings == 0);
      CHECK(closest >= 0.03 - 1e-3);
    }
  }
}

TEST_CASE("scene families: the truth is material points", "[synthetic][families]") {
  // With 81 truth nodes node p is particle p; with 3921 the 50 default nodes are every 80th, and
  // the rope between two of them, measured along the fine nodes, is L/49 long within 1 %.
  const int fine_n = 49 * 80 + 1;
  for (const std::string& f : detail::family_names()) {
    const Scene& coarse = cached_scene(f, 1);
    const Scene fine = Scene::make(name_of(f, 1), clean_options(fine_n));
    const double L = coarse.rope_length();
    double worst_match = 0, worst_along = 0;
    for (int i = coarse.background_frames(); i < coarse.frame_count(); i += 4) {
      const GroundTruth a = coarse.truth(i), b = fine.truth(i);
      if (!a.rope_present) continue;
      for (int k = 0; k < 50; ++k) worst_match = std::max(worst_match, (a.nodes.row(k) - b.nodes.row(80 * k)).norm());
      for (int k = 0; k < 49; ++k) {
        double along = 0;
        for (int j = 80 * k; j < 80 * (k + 1); ++j) along += (b.nodes.row(j + 1) - b.nodes.row(j)).norm();
        worst_along = std::max(worst_along, std::abs(along * 49.0 / L - 1.0));
      }
    }
    INFO(f << ": node vs fine node " << worst_match << " m, arc between nodes off by " << 100 * worst_along << " %");
    CHECK(worst_match < 1e-9);
    CHECK(worst_along < 0.01);
    // A grasped point is the same node in every frame: it follows its hand. (Node p of 81 is
    // particle p up to the renderer's sampling: the 1961 centreline samples fall on every other
    // particle only, and between them the node lies on the chord of two samples, microns away.)
    const detail::FamilyScene& s = cached_draw(f, 1);
    const Scene scene = Scene::make(name_of(f, 1), clean_options(81));
    for (const detail::GraspRecord& g : s.physics.grasps) {
      const int p = static_cast<int>(std::lround(g.s / L * 80));
      for (int j = g.grasp_frame; j <= g.release_frame; j += 7) {
        const GroundTruth t = scene.truth(scene.background_frames() + j);
        if (t.rope_present)
          CHECK((world_node(scene, t, p) - g.target[static_cast<size_t>(j - g.grasp_frame)]).norm() < 1e-4);
      }
    }
  }
}

TEST_CASE("scene families: bad names are refused naming the input", "[synthetic][families]") {
  CHECK_THROWS_WITH(Scene::make("family:nope:1"),
                    Catch::Contains("unknown scene family 'nope' in 'family:nope:1'") && Catch::Contains("drag, pull"));
  CHECK_THROWS_AS(Scene::make("family:nope:1"), std::invalid_argument);
  CHECK_THROWS_WITH(Scene::make("family:drag:x7"), Catch::Contains("family scene 'family:drag:x7': seed 'x7'"));
  CHECK_THROWS_WITH(Scene::make("family:drag:-1"), Catch::Contains("seed '-1' is not a whole number"));
  CHECK_THROWS_WITH(Scene::make("family:drag:4294967296"), Catch::Contains("seed '4294967296'"));
  CHECK_THROWS_WITH(Scene::make("family:drag:"), Catch::Contains("seed ''"));
  CHECK_THROWS_WITH(Scene::make("family:drag"), Catch::Contains("expected family:NAME:SEED"));
  CHECK_NOTHROW(Scene::make("family:drag:4294967295"));
  CHECK_THROWS_WITH(Scene::family_description("nope"), Catch::Contains("unknown scene family 'nope'"));
  // The fixed scenes' list does not hold the families (`accuracy` without --family runs that list).
  for (const std::string& name : Scene::names()) CHECK_FALSE(detail::is_family_scene(name));
}
