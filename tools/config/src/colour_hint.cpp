#include "ropetrack/config/colour_hint.hpp"

#include <cmath>

namespace ropetrack::config {

std::string colour_hint_text(const tracker::ColourHint& hint, const perception::SegmentationOptions& current) {
  const perception::ColourSurvey& s = hint.survey;
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f", hint.seconds);
  std::string text = "no rope colour in view for ";
  text += seconds;
  text += " s: ";
  text += std::to_string(s.rope_colour_pixels) + " of " + std::to_string(s.foreground_pixels);
  text += " foreground pixels match perception.segmentation (hue " + std::to_string(current.hue_min) + ".." +
          std::to_string(current.hue_max) + ", saturation >= " + std::to_string(current.saturation_min) + ", value " +
          std::to_string(current.value_min) + ".." + std::to_string(current.value_max) + ")";
  if (s.foreground_pixels == 0) {
    text += "; nothing differs from the background: is the rope in view?";
    return text;
  }
  if (s.dominant_hues.empty()) {
    text += "; the foreground has no strong colour (";
    text += std::to_string(s.coloured_pixels) +
            " saturated pixels): a grey, black or white rope cannot be "
            "told apart by colour";
    return text;
  }
  text += "; the foreground's hues:";
  for (const perception::HueShare& h : s.dominant_hues) {
    text += " ";
    text += std::to_string(h.hue_min) + ".." + std::to_string(h.hue_max) + " ";
    text += std::to_string(static_cast<int>(std::lround(100.0 * h.share))) + " %";
  }
  const perception::SegmentationOptions& p = s.proposed;
  text += "; if the largest is the rope, set perception.segmentation hue_min: " + std::to_string(p.hue_min) +
          ", hue_max: " + std::to_string(p.hue_max);
  if (p.saturation_min != current.saturation_min) text += ", saturation_min: " + std::to_string(p.saturation_min);
  text += " (OpenCV hue 0..179; `ropetrack config --defaults` explains the keys)";
  return text;
}

}  // namespace ropetrack::config
