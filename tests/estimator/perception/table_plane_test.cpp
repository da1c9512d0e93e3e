#include <catch2/catch.hpp>

#include <cmath>

#include "ropetrack/estimator/perception/table_plane.hpp"

using namespace ropetrack;

TEST_CASE("table plane of a tilted view and its world frame", "[perception][table]") {
  CameraIntrinsics k;
  // Plane: a camera 0.8 m above a table, pitched 55° down. Normal in the camera frame.
  const double pitch = 55.0 * M_PI / 180.0;
  const Eigen::Vector3d n(0, -std::cos(pitch), -std::sin(pitch));  // points up, towards the camera
  const double h = 0.8;  // n·p + h = 0
  cv::Mat depth(480, 640, CV_16UC1);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double z = -h / n.dot(ray);
      depth.at<uint16_t>(v, u) = (z > 0 && z < 5) ? static_cast<uint16_t>(std::lround(z * 1000)) : 0;
    }
  }
  const perception::TablePlane t = perception::estimate_table_plane(depth, k, perception::TablePlaneOptions{});
  REQUIRE(t.valid);
  CHECK(t.plane.head<3>().dot(n) > 0.9999);
  CHECK(t.plane[3] == Approx(h).margin(0.002));
  CHECK(t.inlier_fraction > 0.95);
  // A point on the table maps to world z = 0; the camera sits at world z = h.
  const Eigen::Vector3d on_table = k.back_project(320, 300, depth.at<uint16_t>(300, 320) * 1e-3);
  CHECK(std::abs((t.camera_to_world * on_table).z()) < 0.003);
  CHECK((t.camera_to_world * Eigen::Vector3d::Zero()).z() == Approx(h).margin(0.002));
}

TEST_CASE("no table in an all-invalid background", "[perception][table]") {
  const perception::TablePlane t = perception::estimate_table_plane(
      cv::Mat::zeros(48, 64, CV_16UC1), CameraIntrinsics{}, perception::TablePlaneOptions{});
  CHECK_FALSE(t.valid);
  CHECK_FALSE(t.message.empty());
}
