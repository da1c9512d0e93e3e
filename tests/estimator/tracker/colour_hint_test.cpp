// A rope of a colour the segmentation does not take: the tracker says what it sees, and the range
// it proposes tracks the rope (docs/design.md, "A rope of another colour").
#include <catch2/catch.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "ropetrack/estimator/perception/colour_survey.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"

namespace ropetrack {
namespace {

// The scene's red rope made blue: red and blue swapped in every frame, background included.
RgbdFrame blue(synthetic::SceneFrame f) {
  cv::Mat swapped;
  const int from_to[] = {0, 2, 1, 1, 2, 0};
  swapped.create(f.frame.bgr.size(), f.frame.bgr.type());
  cv::mixChannels(&f.frame.bgr, 1, &swapped, 1, from_to, 3);
  f.frame.bgr = swapped;
  return f.frame;
}

bool has_event(const tracker::TrackResult& r, tracker::TrackEvent e) {
  for (tracker::TrackEvent x : r.events)
    if (x == e) return true;
  return false;
}

TEST_CASE("a blue rope: the tracker says which colours it sees, and the proposed range tracks it",
          "[tracker][colour]") {
  const auto scene = synthetic::Scene::make("static");
  tracker::TrackerConfig config;
  tracker::Tracker tracker(config);
  std::optional<tracker::ColourHint> hint;
  int events = 0, first_hint_frame = -1;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const tracker::TrackResult r = tracker.step(blue(scene.render(i)));
    REQUIRE(r.status != tracker::TrackingStatus::kTracking);  // red is looked for: never found
    events += has_event(r, tracker::TrackEvent::kNoRopeColour);
    if (r.colour_hint && first_hint_frame < 0) first_hint_frame = i;
    if (r.colour_hint) hint = r.colour_hint;
  }
  REQUIRE(hint);
  CHECK(events == 1);  // once, when it starts; the hint then stays on every frame
  // After 3 s of frames (30 Hz) past the background, not before.
  CHECK(first_hint_frame >= scene.background_frames() + 89);
  const perception::ColourSurvey& s = hint->survey;
  INFO("foreground " << s.foreground_pixels << ", rope colour " << s.rope_colour_pixels << ", coloured "
                     << s.coloured_pixels);
  CHECK(s.foreground_pixels > 500);
  CHECK(s.rope_colour_pixels < s.foreground_pixels / 100);
  REQUIRE(!s.dominant_hues.empty());
  // Blue is OpenCV hue 120: the largest window holds it, and it is most of the coloured pixels.
  CHECK(s.dominant_hues.front().hue_min <= 120);
  CHECK(s.dominant_hues.front().hue_max >= 112);
  CHECK(s.dominant_hues.front().share > 0.5);
  CHECK(s.proposed.hue_min < s.proposed.hue_max);  // no wrap through red
  CHECK(s.proposed.hue_min >= 95);
  CHECK(s.proposed.hue_max <= 145);

  // With the proposal the same blue rope is tracked, and the hint is gone.
  tracker::TrackerConfig proposed = config;
  proposed.perception.segmentation = s.proposed;
  tracker::Tracker retuned(proposed);
  int tracking = 0, hinted = 0;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const tracker::TrackResult r = retuned.step(blue(scene.render(i)));
    tracking += r.status == tracker::TrackingStatus::kTracking || r.status == tracker::TrackingStatus::kOccluded;
    hinted += r.colour_hint.has_value();
  }
  CHECK(tracking > scene.frame_count() / 2);
  CHECK(hinted == 0);
}

TEST_CASE("a rope in view, of the colour looked for, gives no colour hint", "[tracker][colour]") {
  const auto scene = synthetic::Scene::make("static");
  tracker::Tracker tracker{tracker::TrackerConfig{}};
  int hinted = 0;
  for (int i = 0; i < scene.frame_count(); ++i) hinted += tracker.step(scene.render(i).frame).colour_hint.has_value();
  CHECK(hinted == 0);
}

TEST_CASE("colour survey: shares, windows and a proposal that wraps through red", "[perception][colour]") {
  // 100 pixels of hue 175..179 and 0..4 (red, wrapping), 40 of hue 60 (green), 10 grey ones.
  cv::Mat hsv(1, 150, CV_8UC3);
  for (int x = 0; x < 100; ++x) hsv.at<cv::Vec3b>(0, x) = {static_cast<uint8_t>((175 + x % 10) % 180), 200, 200};
  for (int x = 100; x < 140; ++x) hsv.at<cv::Vec3b>(0, x) = {60, 200, 200};
  for (int x = 140; x < 150; ++x) hsv.at<cv::Vec3b>(0, x) = {0, 0, 128};
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Mat foreground(1, 150, CV_8UC1, cv::Scalar(255)), none(1, 150, CV_8UC1, cv::Scalar(0));
  perception::SegmentationOptions current;
  current.hue_min = 100;
  current.hue_max = 130;
  const perception::ColourSurvey s = perception::survey_colours(bgr, foreground, none, current);
  CHECK(s.foreground_pixels == 150);
  CHECK(s.rope_colour_pixels == 0);
  CHECK(s.coloured_pixels == 140);
  REQUIRE(s.dominant_hues.size() == 2);
  CHECK(s.dominant_hues[0].share == Approx(100.0 / 140).epsilon(0.05));
  CHECK(s.dominant_hues[1].share == Approx(40.0 / 140).epsilon(0.05));
  // The proposal wraps: hue_min > hue_max, around 0.
  CHECK(s.proposed.hue_min > s.proposed.hue_max);
  CHECK(s.proposed.hue_min >= 165);
  CHECK(s.proposed.hue_max <= 15);
  // Mismatched sizes: nothing surveyed, no throw.
  CHECK(perception::survey_colours(bgr, cv::Mat(2, 2, CV_8UC1), none, current).foreground_pixels == 0);
}

}  // namespace
}  // namespace ropetrack
