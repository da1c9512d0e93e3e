#include "ropetrack/estimator/perception/table_plane.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

namespace ropetrack::perception {

Eigen::Isometry3d world_frame_from_plane(const Eigen::Vector4d& plane) {
  const Eigen::Vector3d n = plane.head<3>().normalized();
  const double d = plane[3] / plane.head<3>().norm();
  Eigen::Vector3d origin;
  if (std::abs(n.z()) > 1e-3 && -d / n.z() > 0) {
    origin = Eigen::Vector3d(0, 0, -d / n.z());  // optical axis ∩ plane
  } else {
    origin = -d * n;  // foot of the perpendicular
  }
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - n * n.x();
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - n * n.y();
  x.normalize();
  const Eigen::Vector3d y = n.cross(x);
  Eigen::Matrix3d world_axes_in_camera;
  world_axes_in_camera << x, y, n;
  // p_world = Rᵀ (p_cam − origin)
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
  camera_to_world.linear() = world_axes_in_camera.transpose();
  camera_to_world.translation() = -world_axes_in_camera.transpose() * origin;
  return camera_to_world;
}

TablePlane estimate_table_plane(const cv::Mat& depth_mm, const CameraIntrinsics& k, const TablePlaneOptions& o) {
  TablePlane result;
  if (depth_mm.empty() || depth_mm.type() != CV_16UC1) {
    result.message = "table plane: no background depth";
    return result;
  }
  std::vector<Eigen::Vector3d> pts;
  for (int y = 0; y < depth_mm.rows; y += o.pixel_step) {
    const uint16_t* d = depth_mm.ptr<uint16_t>(y);
    for (int x = 0; x < depth_mm.cols; x += o.pixel_step) {
      if (d[x] != 0) pts.push_back(k.back_project(x, y, d[x] * 1e-3));
    }
  }
  if (pts.size() < 3) {
    result.message = "table plane: fewer than 3 valid depth samples in the background";
    return result;
  }
  std::mt19937 rng(static_cast<uint32_t>(o.seed));
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  Eigen::Vector4d best = Eigen::Vector4d::Zero();
  size_t best_count = 0;
  for (int it = 0; it < o.iterations; ++it) {
    const auto& a = pts[pick(rng)];
    const auto& b = pts[pick(rng)];
    const auto& c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    const double d = -n.dot(a);
    size_t count = 0;
    for (const auto& p : pts) count += std::abs(n.dot(p) + d) < o.inlier_distance;
    if (count > best_count) {
      best_count = count;
      best << n, d;
    }
  }
  if (best_count < 3) {
    result.message = "table plane: no plane found in the background depth";
    return result;
  }
  // Least-squares refit: the normal is the smallest-eigenvalue eigenvector of the inliers' scatter.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<const Eigen::Vector3d*> inliers;
  for (const auto& p : pts) {
    if (std::abs(best.head<3>().dot(p) + best[3]) < o.inlier_distance) inliers.push_back(&p);
  }
  for (const auto* p : inliers) mean += *p;
  mean /= static_cast<double>(inliers.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto* p : inliers) scatter += (*p - mean) * (*p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  double d = -n.dot(mean);
  if (d < 0) {  // orient towards the camera (camera at the origin is on the positive side)
    n = -n;
    d = -d;
  }
  double ss = 0;
  for (const auto* p : inliers) ss += std::pow(n.dot(*p) + d, 2);
  result.plane << n, d;
  result.inlier_fraction = static_cast<double>(inliers.size()) / static_cast<double>(pts.size());
  result.rms_distance = std::sqrt(ss / static_cast<double>(inliers.size()));
  if (result.inlier_fraction < o.min_inlier_fraction) {
    result.message = "table plane: only " + std::to_string(static_cast<int>(100 * result.inlier_fraction)) +
                     "% of the background lies on one plane";
    return result;
  }
  result.camera_to_world = world_frame_from_plane(result.plane);
  result.valid = true;
  return result;
}

}  // namespace ropetrack::perception
