#include "ropetrack/offline/overlay.hpp"

#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace ropetrack::offline {
namespace {

namespace c = overlay_colors;
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kWhite(255, 255, 255);

bool to_pixel(const CameraIntrinsics& k, const Eigen::Vector3d& p, cv::Point& out) {
  if (!(p.z() > 1e-3) || !p.allFinite()) return false;
  const Eigen::Vector2d uv = k.project(p);
  if (!uv.allFinite() || std::abs(uv.x()) > 1e5 || std::abs(uv.y()) > 1e5) return false;
  out = cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  return true;
}

/// Text with a dark outline, readable on any background.
void label(cv::Mat& img, const std::string& text, cv::Point at, double scale, const cv::Scalar& color = kWhite) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

void first_marker(cv::Mat& img, cv::Point px) {
  cv::circle(img, px, 6, kBlack, cv::FILLED, cv::LINE_AA);
  cv::circle(img, px, 5, c::kFirst, cv::FILLED, cv::LINE_AA);
}
void last_marker(cv::Mat& img, cv::Point px) {
  cv::rectangle(img, px - cv::Point(6, 6), px + cv::Point(6, 6), kBlack, cv::FILLED);
  cv::rectangle(img, px - cv::Point(5, 5), px + cv::Point(5, 5), c::kLast, cv::FILLED);
}

/// The legend, bottom left on a dark box.
void legend(cv::Mat& img) {
  const int row = 16, width = 150, rows = 7;
  const cv::Point origin(6, img.rows - 6 - rows * row - 6);
  if (origin.y < 40 || img.cols < width + 12) return;  // too small an image for it
  cv::Mat box = img(cv::Rect(origin.x, origin.y, width, rows * row + 6));
  box *= 0.35;
  int y = origin.y + row - 2;
  const int x = origin.x + 10, tx = origin.x + 24;
  auto text = [&](const char* s) {
    cv::putText(img, s, cv::Point(tx, y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, kWhite, 1, cv::LINE_AA);
    y += row;
  };
  cv::circle(img, cv::Point(x, y), 2, c::kObserved, cv::FILLED);
  text("observed points");
  cv::circle(img, cv::Point(x, y), 2, c::kRecovered, cv::FILLED);
  text("recovered points");
  cv::circle(img, cv::Point(x, y), 3, c::kNode, 2, cv::LINE_AA);
  text("node (seen)");
  cv::circle(img, cv::Point(x, y), 3, c::kUnseen, 2, cv::LINE_AA);
  text("node (unseen)");
  first_marker(img, cv::Point(x, y));
  text("node 0");
  last_marker(img, cv::Point(x, y));
  text("last node");
  cv::circle(img, cv::Point(x, y), 5, c::kGripper, 2, cv::LINE_AA);
  text("gripper (filled: closed)");
}

// A gripper: a ring (filled when closed) with its id; a closed one within kHoldDistance of a node
// is joined to that node (the tracker's own attachment is in its TrackResult, not in the message).
void draw_grippers(cv::Mat& img, const RgbdFrame& frame, const Eigen::MatrixX3d& nodes) {
  constexpr double kHoldDistance = 0.03;  // m, the tracker's tracking.grasp.attach_distance default
  cv::Point at, node_px;
  for (const GripperState& g : frame.grippers) {
    if (!to_pixel(frame.intrinsics, g.position, at)) continue;
    if (g.closed && nodes.rows() > 0) {
      Eigen::Index nearest = 0;
      const double d2 = (nodes.rowwise() - g.position.transpose()).rowwise().squaredNorm().minCoeff(&nearest);
      if (d2 <= kHoldDistance * kHoldDistance && to_pixel(frame.intrinsics, nodes.row(nearest).transpose(), node_px)) {
        cv::line(img, at, node_px, c::kGripper, 2, cv::LINE_AA);
        cv::circle(img, node_px, 6, c::kGripper, 2, cv::LINE_AA);
      }
    }
    cv::circle(img, at, 9, kBlack, 3, cv::LINE_AA);
    cv::circle(img, at, 8, c::kGripper, g.closed ? cv::FILLED : 2, cv::LINE_AA);
    std::string name = "G";
    name += std::to_string(g.id);
    label(img, name, at + cv::Point(11, 4), 0.45, c::kGripper);
  }
}

}  // namespace

cv::Mat draw_overlay(const RgbdFrame& frame, const OverlayInput& in) {
  cv::Mat img = frame.bgr.clone();
  const auto& k = frame.intrinsics;
  cv::Point px;
  for (int i = 0; i < in.cloud.size(); ++i) {
    if (!to_pixel(k, in.cloud.points.row(i).transpose(), px)) continue;
    const bool recovered =
        static_cast<size_t>(i) < in.cloud.recovered.size() && in.cloud.recovered[static_cast<size_t>(i)];
    cv::circle(img, px, 1, recovered ? c::kRecovered : c::kObserved, cv::FILLED);
  }
  // The polyline (dark under orange), then the nodes, then the two ends on top.
  std::vector<std::pair<Eigen::Index, cv::Point>> pixels;
  for (Eigen::Index i = 0; i < in.nodes.rows(); ++i) {
    if (to_pixel(k, in.nodes.row(i).transpose(), px)) pixels.emplace_back(i, px);
  }
  for (size_t j = 1; j < pixels.size(); ++j) {
    if (pixels[j].first != pixels[j - 1].first + 1) continue;  // a node behind the camera breaks the line
    cv::line(img, pixels[j - 1].second, pixels[j].second, kBlack, 3, cv::LINE_AA);
    cv::line(img, pixels[j - 1].second, pixels[j].second, c::kNode, 1, cv::LINE_AA);
  }
  for (const auto& [i, p] : pixels) {
    const bool visible = static_cast<size_t>(i) >= in.node_visible.size() || in.node_visible[static_cast<size_t>(i)];
    cv::circle(img, p, 4, kBlack, 1, cv::LINE_AA);
    cv::circle(img, p, 3, visible ? c::kNode : c::kUnseen, 2, cv::LINE_AA);
  }
  if (!pixels.empty() && in.nodes.rows() > 1) {
    if (pixels.front().first == 0) {
      first_marker(img, pixels.front().second);
      label(img, "0", pixels.front().second + cv::Point(8, -8), 0.45, c::kFirst);
    }
    if (pixels.back().first == in.nodes.rows() - 1) {
      last_marker(img, pixels.back().second);
      label(img, std::to_string(in.nodes.rows() - 1), pixels.back().second + cv::Point(8, -8), 0.45, c::kLast);
    }
  }
  draw_grippers(img, frame, in.nodes);
  // The status line wraps at ", " to the image's width (a 640 px image cut it mid-word).
  int status_lines = 0;
  {
    std::string line, rest = in.status;
    const int max_width = img.cols - 20;
    while (!rest.empty()) {
      size_t cut = rest.size();
      for (;;) {
        int base = 0;
        if (cv::getTextSize(rest.substr(0, cut), cv::FONT_HERSHEY_SIMPLEX, 0.7, 1, &base).width <= max_width) break;
        const size_t comma = rest.rfind(", ", cut - 1);
        if (comma == std::string::npos || comma == 0) break;  // one long word: drawn as it is
        cut = comma;
      }
      label(img, rest.substr(0, cut), cv::Point(10, 24 + 24 * status_lines++), 0.7);
      rest = cut < rest.size() ? rest.substr(std::min(rest.size(), cut + 2)) : std::string();
    }
  }
  std::string when;
  if (in.frame >= 0) when = "frame " + std::to_string(in.frame);
  if (std::isfinite(in.time)) {
    char t[48];
    std::snprintf(t, sizeof t, "t = %.3f s", in.time);
    when += (when.empty() ? "" : "   ") + std::string(t);
  }
  if (!when.empty()) label(img, when, cv::Point(10, 22 + 24 * std::max(1, status_lines)), 0.5);
  legend(img);
  return img;
}

}  // namespace ropetrack::offline
