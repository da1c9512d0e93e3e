#include "ropetrack/offline/overlay.hpp"

#include <opencv2/imgproc.hpp>

namespace ropetrack::tools {
namespace {
bool to_pixel(const CameraIntrinsics& k, const Eigen::Vector3d& p, cv::Point& out) {
  if (!(p.z() > 1e-3) || !p.allFinite()) return false;
  const Eigen::Vector2d uv = k.project(p);
  if (!uv.allFinite() || std::abs(uv.x()) > 1e5 || std::abs(uv.y()) > 1e5) return false;
  out = cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  return true;
}
}  // namespace

cv::Mat draw_overlay(const RgbdFrame& frame, const OverlayInput& in) {
  cv::Mat img = frame.bgr.clone();
  const auto& k = frame.intrinsics;
  cv::Point px;
  for (int i = 0; i < in.cloud.size(); ++i) {
    if (!to_pixel(k, in.cloud.points.row(i).transpose(), px)) continue;
    const bool recovered = static_cast<size_t>(i) < in.cloud.recovered.size() && in.cloud.recovered[static_cast<size_t>(i)];
    cv::circle(img, px, 1, recovered ? cv::Scalar(0, 255, 255) : cv::Scalar(255, 255, 0), cv::FILLED);
  }
  cv::Point prev;
  bool have_prev = false;
  for (Eigen::Index i = 0; i < in.nodes.rows(); ++i) {
    if (!to_pixel(k, in.nodes.row(i).transpose(), px)) {
      have_prev = false;
      continue;
    }
    if (have_prev) cv::line(img, prev, px, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    const bool visible = static_cast<size_t>(i) >= in.node_visible.size() || in.node_visible[static_cast<size_t>(i)];
    cv::circle(img, px, 3, visible ? cv::Scalar(255, 255, 255) : cv::Scalar(255, 0, 255), 1, cv::LINE_AA);
    prev = px;
    have_prev = true;
  }
  cv::putText(img, in.status, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, in.status, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return img;
}

}  // namespace ropetrack::tools
