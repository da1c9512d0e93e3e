#pragma once
// Draws a tracking result over the colour image: observed cloud points (cyan), recovered points
// (yellow), the rope's polyline and nodes (orange, unseen nodes magenta; both contrast with the
// cyan points), node 0 (a white disc labelled 0) and the last node (a red square labelled with its
// index), the robot's grippers of the frame (RgbdFrame::grippers: a green ring, filled when
// closed, joined to the node it holds when a closed one is within 3 cm of a node), the status, the
// frame number and time, and a legend of these colours.
#include <cmath>
#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/perception/downsample.hpp"

namespace ropetrack::offline {

struct OverlayInput {
  Eigen::MatrixX3d nodes;  ///< camera frame
  std::vector<uint8_t> node_visible;
  perception::LabeledCloud cloud;
  std::string status;
  int64_t frame = -1;  ///< frame number shown (< 0: none)
  double time = std::nan("");  ///< time shown, s (NaN: none)
};

/// The colours (BGR), for the legend and for tests.
namespace overlay_colors {
inline const cv::Scalar kObserved(255, 255, 0);  // cyan
inline const cv::Scalar kRecovered(0, 255, 255);  // yellow
inline const cv::Scalar kNode(0, 140, 255);  // orange
inline const cv::Scalar kUnseen(255, 0, 255);  // magenta
inline const cv::Scalar kFirst(255, 255, 255);  // white: node 0
inline const cv::Scalar kLast(0, 0, 230);  // red: the last node
inline const cv::Scalar kGripper(80, 220, 60);  // green: a gripper
}  // namespace overlay_colors

cv::Mat draw_overlay(const RgbdFrame& frame, const OverlayInput& input);

}  // namespace ropetrack::offline
