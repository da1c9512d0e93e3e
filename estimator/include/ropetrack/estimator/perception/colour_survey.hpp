#pragma once
// What colours the camera sees where something is in front of the background, for a user whose
// rope is not the colour the segmentation looks for (docs/design.md, "A rope of another colour").
#include <vector>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/perception/segmentation.hpp"

namespace ropetrack::perception {

/// A hue the foreground has much of: OpenCV hues (0..179) from `hue_min` to `hue_max`, wrapping
/// through 0 when hue_min > hue_max, and its share of the foreground's coloured pixels.
struct HueShare {
  int hue_min = 0;
  int hue_max = 0;
  double share = 0;
  /// A segmentation range around this window (see ColourSurvey::proposed) and the share of the
  /// coloured foreground it takes.
  SegmentationOptions proposed;
  double proposed_share = 0;
};

/// The colours of one frame's foreground.
struct ColourSurvey {
  long foreground_pixels = 0;  ///< pixels that differ from the background (the raw foreground)
  long rope_colour_pixels = 0;  ///< of them, in perception.segmentation's HSV range
  long coloured_pixels = 0;  ///< of them, saturated and bright enough to have a hue (S ≥ 60, V ≥ 50)
  /// Up to three windows of 10 hues holding most of the coloured pixels, the largest first (each
  /// at least 5 % of them; none overlap).
  std::vector<HueShare> dominant_hues;
  /// A segmentation range around the largest hue window: the 2nd to 98th percentile of the hues
  /// within 10 of it, widened by 3, and saturation_min lowered to its 5th percentile of
  /// saturation less 10 if that is below the current one (value bounds kept). Valid only when
  /// dominant_hues is not empty.
  SegmentationOptions proposed;  ///< dominant_hues.front().proposed
  double proposed_share = 0;  ///< the share of the coloured foreground it takes
};

/// The counts a survey is made of, added up over one frame or many (`ropetrack tune-colour`).
class ColourHistogram {
 public:
  /// `bgr` CV_8UC3, `foreground` and `rope_mask` CV_8UC1 (non-zero = foreground / rope colour), all
  /// one size (anything else adds nothing). One HSV conversion of the frame.
  void add(const cv::Mat& bgr, const cv::Mat& foreground, const cv::Mat& rope_mask);
  /// The survey of what was added; `current` is the segmentation in use (its value bounds and
  /// depth window are kept in the proposal).
  ColourSurvey survey(const SegmentationOptions& current) const;

 private:
  void propose(HueShare& window, const SegmentationOptions& current) const;
  long foreground_ = 0, rope_ = 0, coloured_ = 0;
  std::vector<long> hue_ = std::vector<long>(180, 0);
  std::vector<long> saturation_ = std::vector<long>(180 * 256, 0);  // [hue][saturation]
};

/// One frame's survey (ColourHistogram::add then survey). Call it when the answer is wanted, not
/// every frame.
ColourSurvey survey_colours(const cv::Mat& bgr, const cv::Mat& foreground, const cv::Mat& rope_mask,
                            const SegmentationOptions& current);

}  // namespace ropetrack::perception
