#pragma once
// `ropetrack view --mask`: the colour image, the HSV mask of perception.segmentation and the
// foreground mask side by side, to see why a rope is or is not found (docs/design.md, "A rope of
// another colour"). `view --live --mask` puts the two mask panels beside the live overlay.
#include <string>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/perception/front_end.hpp"
#include "ropetrack/estimator/perception/segmentation.hpp"

namespace ropetrack::offline {

class MaskView {
 public:
  explicit MaskView(const perception::PerceptionOptions& options);
  /// Takes `frame` into the front end (the first frames are its background) and draws three
  /// panels of the frame's size side by side: the image; the HSV mask (white: rope colour with
  /// depth in the window, grey: rope colour without), not gated by the foreground; the raw
  /// foreground (what differs from the background), or a note while the background is captured.
  cv::Mat draw(const RgbdFrame& frame);
  /// The same without the image: the HSV mask and the foreground panels (2 x the frame's width),
  /// for `view --live --mask`, which puts them beside the overlay.
  cv::Mat draw_masks(const RgbdFrame& frame);
  /// Two dark panels of `frame_size` each, with one or two lines of text (no frame to draw).
  static cv::Mat note_panels(cv::Size frame_size, const std::string& line1, const std::string& line2 = "");

 private:
  perception::PerceptionOptions options_;
  perception::PerceptionFrontEnd front_;
  perception::ColorSegmenter segmenter_;
};

}  // namespace ropetrack::offline
