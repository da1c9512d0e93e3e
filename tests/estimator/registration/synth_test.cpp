// Registration on rendered synthetic scenes: red pixels → back-projected cloud → 5 mm voxels.
#include <catch2/catch.hpp>

#include <map>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "curves.hpp"
#include "ropetrack/estimator/registration/registration.hpp"
#include "ropetrack/synthetic/scene.hpp"

using namespace ropetrack;
using namespace ropetrack::registration;
using namespace ropetrack::registration::test;

namespace {

// Red rope pixels (HSV: hue near 0/180, saturated), back-projected, averaged per 5 mm voxel.
Eigen::MatrixX3d rope_cloud(const RgbdFrame& frame, double voxel = 0.005) {
  cv::Mat hsv;
  cv::cvtColor(frame.bgr, hsv, cv::COLOR_BGR2HSV);
  std::map<std::tuple<int, int, int>, std::pair<Eigen::Vector3d, int>> voxels;
  for (int v = 0; v < hsv.rows; ++v) {
    for (int u = 0; u < hsv.cols; ++u) {
      const cv::Vec3b p = hsv.at<cv::Vec3b>(v, u);
      const bool red = (p[0] <= 10 || p[0] >= 170) && p[1] >= 120 && p[2] >= 40;
      const uint16_t depth = frame.depth_mm.at<uint16_t>(v, u);
      if (!red || depth == 0) continue;
      const Eigen::Vector3d q = frame.intrinsics.back_project(u, v, depth * 1e-3);
      const auto key =
          std::make_tuple(static_cast<int>(std::floor(q.x() / voxel)), static_cast<int>(std::floor(q.y() / voxel)),
                          static_cast<int>(std::floor(q.z() / voxel)));
      auto [it, inserted] = voxels.try_emplace(key, Eigen::Vector3d::Zero(), 0);
      auto& cell = it->second;
      cell.first += q;
      ++cell.second;
    }
  }
  Eigen::MatrixX3d cloud(static_cast<Eigen::Index>(voxels.size()), 3);
  Eigen::Index i = 0;
  for (const auto& [key, cell] : voxels) cloud.row(i++) = (cell.first / cell.second).transpose();
  return cloud;
}

}  // namespace

TEST_CASE("Initialisation on the synthetic shape scenes", "[registration][init][synth]") {
  for (const char* name : {"shape_straight", "shape_u", "shape_s", "shape_spiral"}) {
    const synthetic::Scene scene = synthetic::Scene::make(name);
    const synthetic::SceneFrame f = scene.render(scene.background_frames() + 1);
    REQUIRE(f.truth.rope_present);
    const Eigen::MatrixX3d cloud = rope_cloud(f.frame);
    const InitResult r = initialize_rope(cloud, 50);
    INFO(name << ": " << cloud.rows() << " points, bbox " << cloud.colwise().minCoeff() << " .. "
              << cloud.colwise().maxCoeff());
    REQUIRE(r.status == RegistrationStatus::kOk);
    const double error = mean_node_error_any_direction(r.nodes, f.truth.nodes);
    INFO(name << ": " << cloud.rows() << " points, mean node error " << error * 1e3 << " mm, L " << r.length);
    CHECK(error < 0.01);
    CHECK(std::abs(r.length - 1.0) < 0.05);
  }
}

TEST_CASE("Frame-to-frame tracking of slow_motion", "[registration][spr][synth]") {
  const synthetic::Scene scene = synthetic::Scene::make("slow_motion");
  RopeRegistration registration{RegistrationOptions{}};
  const int first = scene.background_frames();
  Eigen::MatrixX3d state = scene.render(first).truth.nodes;
  double worst = 0, sum = 0;
  int frames = 0, iterations = 0;
  for (int i = first + 1; i < std::min(scene.frame_count(), first + 120); i += 1) {
    const synthetic::SceneFrame f = scene.render(i);
    const RegistrationResult r = registration.register_frame(rope_cloud(f.frame), state, 1.0);
    REQUIRE(r.status == RegistrationStatus::kOk);
    state = r.nodes;
    const double error = mean_node_error(state, f.truth.nodes);
    worst = std::max(worst, error);
    sum += error;
    iterations += r.spr.iterations;
    ++frames;
  }
  INFO("mean node error: worst frame " << worst * 1e3 << " mm, average " << sum / frames * 1e3
                                       << " mm; iterations/frame " << static_cast<double>(iterations) / frames);
  CHECK(sum / frames < 0.005);
  CHECK(worst < 0.01);
}

TEST_CASE("tip_occluded: SPR keeps the structure while the tip is hidden", "[registration][spr][synth]") {
  const synthetic::Scene scene = synthetic::Scene::make("tip_occluded");
  RopeRegistration registration{RegistrationOptions{}};
  const int first = scene.background_frames();
  Eigen::MatrixX3d state = scene.render(first).truth.nodes;
  double worst_raw = 0, worst_final = 0, worst_error = 0;
  for (int i = first + 1; i < std::min(scene.frame_count(), first + 90); ++i) {
    const synthetic::SceneFrame f = scene.render(i);
    const RegistrationResult r = registration.register_frame(rope_cloud(f.frame), state, 1.0);
    REQUIRE(r.status == RegistrationStatus::kOk);
    worst_raw = std::max(worst_raw, (segment_lengths(r.spr_nodes).array() * 49 - 1).abs().maxCoeff());
    worst_final = std::max(worst_final, (segment_lengths(r.nodes).array() - 1.0 / 49).abs().maxCoeff());
    worst_error = std::max(worst_error, mean_node_error(r.nodes, f.truth.nodes));
    state = r.nodes;
  }
  INFO("raw segment error " << worst_raw * 100 << " %, final " << worst_final * 1e3 << " mm, worst mean node error "
                            << worst_error * 1e3 << " mm");
  CHECK(worst_raw < 0.05);
  CHECK(worst_final < 1e-4);
  CHECK(worst_error < 0.01);
}
