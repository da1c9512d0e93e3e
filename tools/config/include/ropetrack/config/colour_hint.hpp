#pragma once
// The text of a colour hint (tracker::ColourHint): what the camera sees, and the
// perception.segmentation keys that would take it for the rope. Composed here, at the edge, for
// `play`, ropetrackd's STATUS= line and its log.
#include <string>

#include "ropetrack/estimator/perception/segmentation.hpp"
#include "ropetrack/estimator/tracker/track_result.hpp"

namespace ropetrack::config {

/// One line: "no rope colour in view for 3.2 s: 0 of 2161 foreground pixels match
/// perception.segmentation (hue 170..10, saturation >= 120, value 50..255); the foreground's hues:
/// 114..123 100 %; for the largest set perception.segmentation hue_min: 116, hue_max: 124
/// (OpenCV hue, 0..179; `ropetrack config --defaults` explains the keys)".
std::string colour_hint_text(const tracker::ColourHint& hint, const perception::SegmentationOptions& current);

}  // namespace ropetrack::config
