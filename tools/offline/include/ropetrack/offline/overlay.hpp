#pragma once
// Draws a tracking result over the colour image: observed cloud points (cyan), recovered points
// (yellow), the rope's nodes and polyline (white, unseen nodes magenta), and the status text.
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/perception/downsample.hpp"

namespace ropetrack::tools {

struct OverlayInput {
  Eigen::MatrixX3d nodes;              ///< camera frame
  std::vector<uint8_t> node_visible;
  perception::LabeledCloud cloud;
  std::string status;
};

cv::Mat draw_overlay(const RgbdFrame& frame, const OverlayInput& input);

}  // namespace ropetrack::tools
