// Synthetic scenes: determinism, background frames, depth vs geometry, ground-truth invariants
// (length, spacing, in view, non-self-intersecting), occlusion truth, the scripted events, and
// the tum: writer's round trip.
#include <catch2/catch.hpp>

#include <chrono>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ropetrack/formats/gripper_file.hpp"
#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/synthetic/scene.hpp"

using ropetrack::synthetic::Scene;
using ropetrack::synthetic::SceneFrame;
using ropetrack::synthetic::SceneOptions;

namespace {

// `frames` frames of scene `name` written by write_tum into a new folder of the build tree.
std::filesystem::path written_scene(const std::string& name, int frames, const std::string& folder) {
  const std::filesystem::path dir = std::filesystem::path(ROPETRACK_BINARY_DIR) / folder;
  std::filesystem::remove_all(dir);
  SceneOptions o;
  o.frames = frames;
  ropetrack::synthetic::write_tum(Scene::make(name, o), dir.string());
  return dir;
}

SceneOptions clean_options() {
  SceneOptions o;
  o.depth_noise = false;
  o.color_noise = false;
  return o;
}

// Strongly red pixels (the rope's hue band), counted through HSV as a segmenter would.
int red_pixels(const cv::Mat& bgr) {
  cv::Mat hsv, low, high;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(0, 100, 50), cv::Scalar(10, 255, 255), low);
  cv::inRange(hsv, cv::Scalar(170, 100, 50), cv::Scalar(180, 255, 255), high);
  return cv::countNonZero(low | high);
}

bool same_image(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a.reshape(1) != b.reshape(1)) == 0;
}

double world_z(const Scene& scene, const Eigen::Vector3d& camera_point) {
  return (scene.camera_to_world() * camera_point).z();
}

}  // namespace

TEST_CASE("all scenes exist, unknown names throw naming the scene", "[synth]") {
  const std::vector<std::string> expected = {
      "static", "slow_motion", "arm_over", "tip_occluded", "hand_move", "occluder_moveout", "shape_straight", "shape_u",
      "shape_s", "shape_spiral", "distractor_static", "distractor_later", "leave_return",
      // Moved by the scenes' rope physics (physics_scenes_test.cpp).
      "phys_drag_slow", "phys_drag_fast", "phys_pull_fast", "phys_lift_middle", "phys_fold_u", "phys_lift_away",
      "phys_push_distractor", "phys_drag_occluder"};
  const auto names = Scene::names();
  CHECK(std::set<std::string>(names.begin(), names.end()) == std::set<std::string>(expected.begin(), expected.end()));
  for (const auto& name : names) {
    const Scene scene = Scene::make(name);
    CHECK(scene.name() == name);
    CHECK_FALSE(scene.description().empty());
    CHECK(scene.background_frames() == 10);
    if (name.rfind("shape_", 0) == 0)
      CHECK(scene.frame_count() == 40);
    else if (name.rfind("phys_", 0) == 0)
      CHECK((scene.frame_count() >= 150 && scene.frame_count() <= 330));
    else
      CHECK((scene.frame_count() >= 150 && scene.frame_count() <= 300));
  }
  try {
    (void)Scene::make("no_such_scene");
    FAIL("expected std::invalid_argument");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("no_such_scene") && Catch::Contains("arm_over"));
  }
}

TEST_CASE("frames are deterministic and independent of rendering order", "[synth]") {
  const Scene a = Scene::make("arm_over");
  const Scene b = Scene::make("arm_over");
  const SceneFrame first = a.render(120);
  (void)b.render(3);
  (void)b.render(200);
  const SceneFrame again = b.render(120);
  CHECK(same_image(first.frame.bgr, again.frame.bgr));
  CHECK(same_image(first.frame.depth_mm, again.frame.depth_mm));
  CHECK(first.truth.nodes == again.truth.nodes);
  CHECK(first.truth.node_occluded == again.truth.node_occluded);
  CHECK(first.frame.utime == 1'000'000'000LL + 4'000'000LL);  // t = 1000 s + 120/30 s
  CHECK(first.frame.sequence == 120);
  CHECK(a.render(1).frame.utime == 1'000'033'333LL);
  CHECK(a.render(2).frame.utime == 1'000'066'667LL);
  CHECK(first.frame.is_valid());
  CHECK(first.frame.bgr.type() == CV_8UC3);
  CHECK(first.frame.depth_mm.type() == CV_16UC1);
}

TEST_CASE("different seeds differ only by noise", "[synth]") {
  SceneOptions o1, o2;
  o1.seed = 1;
  o2.seed = 2;
  const SceneFrame f1 = Scene::make("static", o1).render(40);
  const SceneFrame f2 = Scene::make("static", o2).render(40);
  const SceneFrame clean = Scene::make("static", clean_options()).render(40);
  CHECK(f1.truth.nodes == f2.truth.nodes);
  CHECK_FALSE(same_image(f1.frame.depth_mm, f2.frame.depth_mm));
  CHECK_FALSE(same_image(f1.frame.bgr, f2.frame.bgr));
  // Noise is small: valid depths stay within 6 sigma (1.5 mm · z²) of the clean depth, colour
  // within the ±5-level noise band, and few pixels are invalid.
  int invalid = 0, outliers = 0;
  const int pixels = static_cast<int>(clean.frame.depth_mm.total());
  for (int v = 0; v < clean.frame.depth_mm.rows; ++v)
    for (int u = 0; u < clean.frame.depth_mm.cols; ++u) {
      const int d = f1.frame.depth_mm.at<uint16_t>(v, u);
      const int c = clean.frame.depth_mm.at<uint16_t>(v, u);
      if (d == 0) {
        ++invalid;
        continue;
      }
      const double z = c * 1e-3;
      if (std::abs(d - c) > 6 * 1.5 * z * z + 1) ++outliers;
    }
  CHECK(outliers == 0);
  CHECK(invalid < pixels / 100);
  CHECK(invalid > 0);  // dropouts exist
  cv::Mat noisy_color, clean_color;
  f1.frame.bgr.convertTo(noisy_color, CV_32F);
  clean.frame.bgr.convertTo(clean_color, CV_32F);
  cv::Scalar mean, stddev;
  const cv::Mat color_diff = noisy_color - clean_color;
  cv::meanStdDev(color_diff.reshape(1), mean, stddev);
  CHECK(std::abs(mean[0]) < 0.1);
  CHECK(stddev[0] > 1.5);  // colour noise sigma ≈ 2 grey levels
  CHECK(stddev[0] < 2.5);
  // Without noise the seed changes nothing.
  SceneOptions c2 = clean_options();
  c2.seed = 99;
  const SceneFrame clean2 = Scene::make("static", c2).render(40);
  CHECK(same_image(clean.frame.depth_mm, clean2.frame.depth_mm));
  CHECK(same_image(clean.frame.bgr, clean2.frame.bgr));
}

TEST_CASE("background frames show only the empty table", "[synth]") {
  for (const auto& name : Scene::names()) {
    const Scene scene = Scene::make(name, clean_options());
    const Eigen::Isometry3d& pose = scene.camera_to_world();
    const auto& k = scene.intrinsics();
    for (int i = 0; i < scene.background_frames(); i += 9) {
      INFO(name << " frame " << i);
      const SceneFrame f = scene.render(i);
      CHECK_FALSE(f.truth.rope_present);
      int off_table = 0;
      for (int v = 0; v < k.height; v += 4)
        for (int u = 0; u < k.width; u += 4) {
          const Eigen::Vector3d ray = k.back_project(u, v, 1.0);
          const Eigen::Vector3d dir = pose.linear() * ray;
          const double table_z_mm = -pose.translation().z() / dir.z() * 1000.0;
          if (std::abs(f.frame.depth_mm.at<uint16_t>(v, u) - table_z_mm) > 0.6) ++off_table;
        }
      if (name == "distractor_static") {
        // The red prop is there from the start, small and not rope-like.
        CHECK(red_pixels(f.frame.bgr) > 50);
        CHECK(red_pixels(f.frame.bgr) < 3000);
        CHECK(off_table > 0);
        CHECK(off_table < 200);
      } else {
        CHECK(red_pixels(f.frame.bgr) == 0);
        CHECK(off_table == 0);  // no occluder, no rope: every pixel is the table
      }
    }
    // The first rope frame does show red.
    CHECK(red_pixels(scene.render(scene.background_frames()).frame.bgr) > 500);
  }
}

TEST_CASE("rope depth at projected truth nodes matches the geometry", "[synth]") {
  const Scene clean_scene = Scene::make("static", clean_options());
  const Scene noisy_scene = Scene::make("static");
  const SceneFrame clean = clean_scene.render(30);
  const SceneFrame noisy = noisy_scene.render(30);
  const auto& k = clean_scene.intrinsics();
  REQUIRE(clean.truth.rope_present);
  int checked = 0, noisy_valid = 0;
  for (int i = 0; i < clean.truth.nodes.rows(); ++i) {
    const Eigen::Vector3d node = clean.truth.nodes.row(i).transpose();
    const Eigen::Vector2d px = k.project(node);
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    REQUIRE(u >= 0);
    REQUIRE(v >= 0);
    REQUIRE(u < k.width);
    REQUIRE(v < k.height);
    const double depth_m = clean.frame.depth_mm.at<uint16_t>(v, u) * 1e-3;
    INFO("node " << i << " z " << node.z() << " depth " << depth_m);
    // The ray through the node's pixel meets the tube's front surface between the centreline
    // depth minus the radius (ray ⟂ rope) and minus radius / sin(ray-rope angle ≥ 30°).
    CHECK(depth_m <= node.z() - 0.003);
    CHECK(depth_m >= node.z() - 0.0125);
    // And it is red there.
    const cv::Vec3b c = clean.frame.bgr.at<cv::Vec3b>(v, u);
    CHECK(c[2] > 2 * c[1]);
    CHECK(c[2] > 2 * c[0]);
    const int d = noisy.frame.depth_mm.at<uint16_t>(v, u);
    if (d != 0) {
      ++noisy_valid;
      CHECK(std::abs(d * 1e-3 - depth_m) <= 6 * 1.5e-3 * depth_m * depth_m + 1e-3);
    }
    ++checked;
  }
  CHECK(checked == 50);
  CHECK(noisy_valid >= 45);  // the rope's centre pixels are mostly valid under noise
}

TEST_CASE("ground truth: 1 m, uniform spacing, in view, on the table, no self-intersection", "[synth]") {
  for (const auto& name : Scene::names()) {
    // The physics scenes' truth is the simulated rope's material points: its chords are checked
    // against its arc length in physics_scenes_test.cpp (it stretches by up to 1 % and a hand can
    // crumple its last centimetres). phys_lift_away's truth is present exactly while all of the
    // rope is inside the image.
    const bool physics = name.rfind("phys_", 0) == 0;
    const double margin_px = name == "phys_lift_away" ? 0.0 : 20.0;
    SceneOptions o;
    o.depth_noise = false;
    o.color_noise = false;
    const Scene scene = Scene::make(name, o);
    const auto& k = scene.intrinsics();
    int present = 0;
    for (int i = 0; i < scene.frame_count(); i += 7) {
      const SceneFrame f = scene.render(i);
      if (!f.truth.rope_present) continue;
      ++present;
      INFO(name << " frame " << i);
      const Eigen::MatrixX3d& n = f.truth.nodes;
      REQUIRE(n.rows() == 50);
      REQUIRE(f.truth.node_occluded.size() == 50);
      double length = 0, min_seg = 1e9, max_seg = 0;
      for (int j = 0; j + 1 < 50; ++j) {
        const double seg = (n.row(j + 1) - n.row(j)).norm();
        length += seg;
        min_seg = std::min(min_seg, seg);
        max_seg = std::max(max_seg, seg);
      }
      if (!physics) {
        CHECK(length == Approx(1.0).margin(0.001));
        CHECK(max_seg <= 1.0 / 49 + 1e-9);  // chords never exceed the arc
        CHECK(min_seg >= 1.0 / 49 - 0.0003);  // and are uniform
      } else {
        CHECK(length <= 1.01);
        CHECK(length >= 0.99);
      }
      double min_far = 1e9;
      for (int a = 0; a < 50; ++a) {
        const Eigen::Vector3d p = n.row(a).transpose();
        const Eigen::Vector2d px = k.project(p);
        CHECK(px.x() >= margin_px);
        CHECK(px.x() <= k.width - 1 - margin_px);
        CHECK(px.y() >= margin_px);
        CHECK(px.y() <= k.height - 1 - margin_px);
        CHECK(world_z(scene, p) >= 0.005 - 1e-9);  // resting on the table or lifted
        for (int b = a + 4; b < 50; ++b) min_far = std::min(min_far, (n.row(a) - n.row(b)).norm());
      }
      CHECK(min_far >= 0.04);  // parts ≥ 8 cm apart along the rope stay ≥ 4 cm apart
      CHECK((f.truth.occluded_fraction >= 0.0 && f.truth.occluded_fraction <= 1.0));
    }
    CHECK(present > 0);
  }
}

TEST_CASE("occlusion truth: arm_over, static, tip_occluded, occluder_moveout", "[synth]") {
  const SceneOptions o = clean_options();
  const Scene still = Scene::make("static", o);
  for (int i = 10; i < still.frame_count(); i += 10) {
    const SceneFrame f = still.render(i);
    CHECK(f.truth.occluded_fraction == 0.0);
    for (bool hidden : f.truth.node_occluded) CHECK_FALSE(hidden);
  }
  const Scene arm = Scene::make("arm_over", o);
  // Arm fully in over t = 3..5 s (frames 100..160), absent before t = 1.5 s.
  for (int i = 100; i <= 160; i += 10) {
    const SceneFrame f = arm.render(i);
    CHECK(f.truth.occluded_fraction > 0.3);
    int hidden = 0;
    for (bool h : f.truth.node_occluded) hidden += h;
    CHECK(hidden >= 15);
  }
  CHECK(arm.render(40).truth.occluded_fraction == 0.0);
  CHECK(arm.render(arm.frame_count() - 1).truth.occluded_fraction == 0.0);

  const Scene tip = Scene::make("tip_occluded", o);
  for (int i = 30; i < 200; i += 17) {
    const SceneFrame f = tip.render(i);
    INFO("tip_occluded frame " << i);
    CHECK(f.truth.occluded_fraction > 0.15);
    CHECK(f.truth.occluded_fraction < 0.32);
    for (int j = 42; j < 50; ++j) CHECK(f.truth.node_occluded[j]);
    for (int j = 0; j < 35; ++j) CHECK_FALSE(f.truth.node_occluded[j]);
  }
  const Scene moveout = Scene::make("occluder_moveout", o);
  CHECK(moveout.render(30).truth.occluded_fraction > 0.2);
  CHECK(moveout.render(moveout.frame_count() - 1).truth.occluded_fraction == 0.0);
}

TEST_CASE("occluders render as non-red, non-green boxes over the rope", "[synth]") {
  const Scene arm = Scene::make("arm_over", clean_options());
  const SceneFrame with_arm = arm.render(130);
  const SceneFrame without = arm.render(40);
  CHECK(red_pixels(with_arm.frame.bgr) < 0.75 * red_pixels(without.frame.bgr));
  // Pixels whose depth rose by > 10 cm are the arm: neither red nor table green.
  cv::Mat hsv;
  cv::cvtColor(with_arm.frame.bgr, hsv, cv::COLOR_BGR2HSV);
  int arm_pixels = 0;
  for (int v = 0; v < hsv.rows; ++v)
    for (int u = 0; u < hsv.cols; ++u) {
      if (without.frame.depth_mm.at<uint16_t>(v, u) - with_arm.frame.depth_mm.at<uint16_t>(v, u) < 100) continue;
      ++arm_pixels;
      const int hue = hsv.at<cv::Vec3b>(v, u)[0];  // OpenCV hue 0..180
      CHECK(hue > 15);
      CHECK(hue < 170);
      CHECK(std::abs(hue - 60) > 20);
    }
  CHECK(arm_pixels > 5000);
}

TEST_CASE("scripted events: hand lift, leave and return, distractor, slow motion", "[synth]") {
  const SceneOptions o = clean_options();
  const Scene hand = Scene::make("hand_move", o);
  {
    const SceneFrame f = hand.render(10 + 4 * 30);  // t = 4 s: lifted and moving
    double max_lift = 0;
    for (int j = 0; j < 50; ++j) max_lift = std::max(max_lift, world_z(hand, f.truth.nodes.row(j).transpose()));
    CHECK(max_lift > 0.04);
    CHECK(f.truth.node_occluded[24]);
    CHECK(f.truth.node_occluded[25]);
    CHECK_FALSE(f.truth.node_occluded[0]);
    CHECK_FALSE(f.truth.node_occluded[49]);
    CHECK(world_z(hand, f.truth.nodes.row(0).transpose()) == Approx(0.005).margin(1e-9));
    CHECK(world_z(hand, f.truth.nodes.row(49).transpose()) == Approx(0.005).margin(1e-9));
    const SceneFrame before = hand.render(10);
    const double moved = (f.truth.nodes.row(25) - before.truth.nodes.row(25)).norm();
    CHECK(moved > 0.07);
  }
  const Scene leave = Scene::make("leave_return", o);
  CHECK(leave.render(95).truth.rope_present);
  CHECK_FALSE(leave.render(100).truth.rope_present);
  CHECK_FALSE(leave.render(129).truth.rope_present);
  CHECK(red_pixels(leave.render(115).frame.bgr) == 0);
  CHECK(leave.render(130).truth.rope_present);
  const double shape_change = (leave.render(95).truth.nodes - leave.render(140).truth.nodes).rowwise().norm().mean();
  CHECK(shape_change > 0.05);

  const Scene later = Scene::make("distractor_later", o);
  const int red_before = red_pixels(later.render(95).frame.bgr);
  const int red_after = red_pixels(later.render(115).frame.bgr);
  CHECK(red_after > red_before + 100);
  CHECK(later.render(115).truth.occluded_fraction == 0.0);

  const Scene slow = Scene::make("slow_motion", o);
  double max_speed = 0;
  Eigen::MatrixX3d previous = slow.render(10).truth.nodes;
  for (int i = 13; i < slow.frame_count(); i += 3) {
    const Eigen::MatrixX3d nodes = slow.render(i).truth.nodes;
    max_speed = std::max(max_speed, (nodes - previous).rowwise().norm().maxCoeff() * 30.0 / 3.0);
    previous = nodes;
  }
  CHECK(max_speed > 0.005);
  CHECK(max_speed <= 0.05);
}

TEST_CASE("write_tum writes files that read back bit-exact", "[synth]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ROPETRACK_BINARY_DIR) / "synth_test_tum";
  fs::remove_all(dir);
  SceneOptions o;
  o.frames = 13;
  const Scene scene = Scene::make("arm_over", o);
  REQUIRE(scene.frame_count() == 13);
  ropetrack::synthetic::write_tum(scene, dir.string());

  std::ifstream rgb_list(dir / "rgb.txt"), depth_list(dir / "depth.txt");
  REQUIRE(rgb_list);
  REQUIRE(depth_list);
  std::string line;
  int index = 0;
  while (std::getline(rgb_list, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double stamp;
    std::string file;
    fields >> stamp >> file;
    const SceneFrame f = scene.render(index);
    CHECK(std::llround(stamp * 1e6) == f.frame.utime);
    CHECK(same_image(cv::imread((dir / file).string(), cv::IMREAD_UNCHANGED), f.frame.bgr));
    std::string depth_line;
    do {
      REQUIRE(std::getline(depth_list, depth_line));
    } while (depth_line.empty() || depth_line[0] == '#');
    std::istringstream depth_fields(depth_line);
    double depth_stamp;
    std::string depth_file;
    depth_fields >> depth_stamp >> depth_file;
    CHECK(depth_stamp == stamp);
    const cv::Mat depth = cv::imread((dir / depth_file).string(), cv::IMREAD_UNCHANGED);
    CHECK(depth.type() == CV_16UC1);
    CHECK(same_image(depth, f.frame.depth_mm));
    ++index;
  }
  CHECK(index == 13);

  const auto track = ropetrack::formats::read_track_file((dir / "groundtruth.txt").string());
  REQUIRE(track.size() == 3);  // frames 10, 11, 12 have the rope
  for (int j = 0; j < 3; ++j) {
    const SceneFrame f = scene.render(10 + j);
    CHECK(std::llround(track[j].timestamp * 1e6) == f.frame.utime);  // µs-exact text stamps
    CHECK(track[j].nodes == f.truth.nodes);
  }
  std::ifstream occlusion(dir / "groundtruth_occlusion.txt");
  int occlusion_lines = 0;
  while (std::getline(occlusion, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double stamp, fraction;
    fields >> stamp >> fraction;
    int bits = 0, bit;
    while (fields >> bit) ++bits;
    CHECK(bits == 50);
    ++occlusion_lines;
  }
  CHECK(occlusion_lines == 3);
  std::ifstream yaml(dir / "camera.yaml");
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  for (const char* key :
       {"image_width: 640", "image_height: 480", "camera_name:", "camera_matrix:", "distortion_model: plumb_bob",
        "distortion_coefficients:", "rectification_matrix:", "projection_matrix:", "depth_scale: 1000",
        "data: [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]"})
    CHECK_THAT(text, Catch::Contains(key));

  // I/O errors name the path: a regular file where the folder should be.
  const fs::path blocker = dir / "not_a_dir";
  std::ofstream(blocker) << "x";
  try {
    ropetrack::synthetic::write_tum(scene, (blocker / "sub").string());
    FAIL("expected std::runtime_error");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("not_a_dir"));
  }
  fs::remove_all(dir);
}

#ifdef NDEBUG
namespace {
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
}  // namespace

TEST_CASE("write_tum writes grippers.txt for a scene with hands, and none without", "[synth][grippers]") {
  // Issue 24: the grippers of the truth, one line per gripper per frame, read back by the parser.
  namespace fs = std::filesystem;
  const fs::path dir = written_scene("family:drag:2", 60, "synth_test_grippers");
  SceneOptions o;
  o.frames = 60;
  const Scene scene = Scene::make("family:drag:2", o);
  std::ifstream in(dir / "grippers.txt");
  REQUIRE(in);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto samples = ropetrack::formats::parse_gripper_file(text, "grippers.txt");
  size_t expected = 0, closed = 0;
  for (int i = 0; i < scene.frame_count(); ++i) expected += scene.truth(i).grippers.size();
  REQUIRE(expected > 0);
  CHECK(samples.size() == expected);
  size_t k = 0;
  for (int i = 0; i < scene.frame_count() && k < samples.size(); ++i) {
    const SceneFrame f = scene.render(i);
    for (const auto& g : f.truth.grippers) {
      INFO("frame " << i << " gripper " << g.id);
      CHECK(samples[k].utime == f.frame.utime);
      CHECK(samples[k].state.id == g.id);
      CHECK(samples[k].state.closed == g.closed);
      CHECK((samples[k].state.position - g.position).norm() < 1e-6);  // written to the µm
      closed += g.closed;
      ++k;
    }
  }
  CHECK(closed > 0);
  CHECK_FALSE(fs::exists(written_scene("static", 12, "synth_test_no_grippers") / "grippers.txt"));
}

TEST_CASE("rendering is fast", "[synth]") {
  // CPU time of this thread, so a loaded shared machine does not make the check flaky.
  const Scene scene = Scene::make("arm_over");
  (void)scene.render(120);
  const double t0 = thread_cpu_ms();
  for (int i = 100; i < 130; ++i) (void)scene.render(i);
  const double ms = (thread_cpu_ms() - t0) / 30;
  WARN("render CPU ms per frame (arm_over, arm in view): " << ms);
  CHECK(ms < 15.0);  // target ≤ 10 ms
}
#endif

TEST_CASE("other image sizes scale the intrinsics and still show the rope", "[synth]") {
  SceneOptions o;
  o.width = 320;
  o.height = 240;
  const Scene scene = Scene::make("static", o);
  CHECK(scene.intrinsics().fx == Approx(262.5));
  CHECK(scene.intrinsics().cx == Approx(159.5));
  const SceneFrame f = scene.render(20);
  CHECK(f.frame.is_valid());
  CHECK(f.frame.bgr.cols == 320);
  CHECK(f.frame.depth_mm.rows == 240);
  CHECK(red_pixels(f.frame.bgr) > 100);
  // Same world, so the same truth as at 640 x 480.
  CHECK(f.truth.nodes.isApprox(Scene::make("static").render(20).truth.nodes));
}
