#pragma once
// `ropetrack view --mask`: the colour image, the HSV mask of perception.segmentation and the
// foreground mask side by side, to see why a rope is or is not found (docs/design.md, "A rope of
// another colour").
#include <string>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/perception/front_end.hpp"
#include "ropetrack/estimator/perception/segmentation.hpp"

namespace ropetrack::tools {

class MaskView {
 public:
  explicit MaskView(const perception::PerceptionOptions& options);
  /// Takes `frame` into the front end (the first frames are its background) and draws three
  /// panels of the frame's size side by side: the image; the HSV mask (white: rope colour with
  /// depth in the window, grey: rope colour without), not gated by the foreground; the raw
  /// foreground (what differs from the background), or a note while the background is captured.
  cv::Mat draw(const RgbdFrame& frame);

 private:
  perception::PerceptionOptions options_;
  perception::PerceptionFrontEnd front_;
  perception::ColorSegmenter segmenter_;
};

}  // namespace ropetrack::tools
