// Algorithm 1 on hand-built images: the four parts of the paper's Fig. 4.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include <opencv2/imgproc.hpp>

#include "ropetrack/estimator/perception/foreground_mask.hpp"
#include "ropetrack/estimator/perception/recovery.hpp"

using namespace ropetrack;

namespace {
cv::Mat rope_row(int x0, int x1) {
  cv::Mat m = cv::Mat::zeros(20, 40, CV_8UC1);
  m(cv::Rect(x0, 10, x1 - x0, 1)).setTo(255);
  return m;
}
}  // namespace

TEST_CASE("Fig. 4: moved-away part dropped, occluded part kept, new part added", "[perception][recovery]") {
  perception::CloudRecovery recovery(perception::RecoveryOptions{});
  cv::Mat depth(20, 40, CV_16UC1, cv::Scalar(900));
  cv::Mat no_fg = cv::Mat::zeros(20, 40, CV_8UC1);

  // t-1: rope seen over x in [0, 30): parts 1 (0-10), 2 (10-20), 3 (20-30).
  auto c0 = recovery.update(rope_row(0, 30), depth, no_fg);
  CHECK(c0.observed == 30);

  // t: part 1 seen; part 2 under an occluder (foreground); part 3 not seen and no occluder
  // (it moved away); part 4 (30-35) newly seen.
  cv::Mat seen = rope_row(0, 10);
  seen(cv::Rect(30, 10, 5, 1)).setTo(255);
  cv::Mat fg = cv::Mat::zeros(20, 40, CV_8UC1);
  fg(cv::Rect(10, 0, 10, 20)).setTo(255);
  cv::Mat depth_t = depth.clone();
  depth_t(cv::Rect(10, 0, 10, 20)).setTo(400);  // the occluder is nearer
  const auto c1 = recovery.update(seen, depth_t, fg);
  CHECK(c1.observed == 15);
  CHECK(c1.recovered == 10);
  CHECK(c1.discarded == 10);

  const cv::Mat& labels = recovery.labels();
  for (int x = 0; x < 10; ++x) CHECK(labels.at<uint8_t>(10, x) == perception::kPixelObserved);
  for (int x = 10; x < 20; ++x) {
    CHECK(labels.at<uint8_t>(10, x) == perception::kPixelRecovered);
    CHECK(recovery.depth_mm().at<uint16_t>(10, x) == 900);  // the rope's depth, not the occluder's
  }
  for (int x = 20; x < 30; ++x) CHECK(labels.at<uint8_t>(10, x) == perception::kPixelNone);
  for (int x = 30; x < 35; ++x) CHECK(labels.at<uint8_t>(10, x) == perception::kPixelObserved);

  // t+1: the occluder stays; recovered points stay recovered (history of the *recovered* cloud).
  const auto c2 = recovery.update(seen, depth_t, fg);
  CHECK(c2.recovered == 10);
  // t+2: the occluder leaves and the part is not there: dropped.
  const auto c3 = recovery.update(seen, depth, no_fg);
  CHECK(c3.recovered == 0);
  CHECK(c3.discarded == 10);
}

TEST_CASE("recovery disabled keeps only the observed cloud, and max age drops old points", "[perception][recovery]") {
  cv::Mat depth(20, 40, CV_16UC1, cv::Scalar(900));
  cv::Mat fg(20, 40, CV_8UC1, cv::Scalar(255));
  cv::Mat nothing = cv::Mat::zeros(20, 40, CV_8UC1);
  {
    perception::RecoveryOptions o;
    o.enabled = false;
    perception::CloudRecovery r(o);
    r.update(rope_row(0, 30), depth, fg);
    CHECK(r.update(nothing, depth, fg).recovered == 0);
  }
  {
    perception::RecoveryOptions o;
    o.max_age_frames = 2;
    perception::CloudRecovery r(o);
    r.update(rope_row(0, 30), depth, fg);
    CHECK(r.update(nothing, depth, fg).recovered == 30);
    CHECK(r.update(nothing, depth, fg).recovered == 30);
    CHECK(r.update(nothing, depth, fg).recovered == 0);
  }
}

TEST_CASE("background model and eroded foreground mask", "[perception][mask]") {
  perception::BackgroundOptions o;
  o.frames = 3;
  o.erosion_px = 1;
  perception::BackgroundModel bg(o);
  cv::Mat table(30, 30, CV_8UC3, cv::Scalar(40, 160, 40));
  cv::Mat depth(30, 30, CV_16UC1, cv::Scalar(1000));
  CHECK(bg.add(table, depth) == perception::BackgroundStatus::kCapturing);
  CHECK(bg.add(table, depth) == perception::BackgroundStatus::kCapturing);
  CHECK(bg.add(table, depth) == perception::BackgroundStatus::kReady);
  CHECK(bg.mean_depth_mm().at<uint16_t>(5, 5) == 1000);

  // An occluder 10x10 nearer and of another colour; a 1-pixel speck of noise.
  cv::Mat frame = table.clone();
  cv::Mat d = depth.clone();
  frame(cv::Rect(10, 10, 10, 10)).setTo(cv::Scalar(120, 130, 200));
  d(cv::Rect(10, 10, 10, 10)).setTo(700);
  frame.at<cv::Vec3b>(2, 2) = {255, 255, 255};
  cv::Mat fg;
  bg.foreground(frame, d, fg);
  CHECK(fg.at<uint8_t>(15, 15) == 255);
  CHECK(fg.at<uint8_t>(10, 10) == 0);  // eroded border: false negatives over false positives
  CHECK(fg.at<uint8_t>(2, 2) == 0);  // speck removed by erosion
  CHECK(cv::countNonZero(fg) == 8 * 8);

  // Depth alone (same colour, nearer than background by more than the threshold) is foreground.
  cv::Mat d2 = depth.clone();
  d2(cv::Rect(5, 5, 6, 6)).setTo(950);
  bg.foreground(table, d2, fg);
  CHECK(fg.at<uint8_t>(7, 7) == 255);
  // Within the noise threshold it is not.
  d2(cv::Rect(5, 5, 6, 6)).setTo(995);
  bg.foreground(table, d2, fg);
  CHECK(cv::countNonZero(fg) == 0);
}

TEST_CASE("background capture refuses a change of size", "[perception][mask]") {
  perception::BackgroundOptions o;
  o.frames = 3;
  perception::BackgroundModel bg(o);
  cv::Mat a(10, 10, CV_8UC3, cv::Scalar::all(0)), da(10, 10, CV_16UC1, cv::Scalar(1000));
  cv::Mat b(12, 10, CV_8UC3, cv::Scalar::all(0)), db(12, 10, CV_16UC1, cv::Scalar(1000));
  std::string error;
  CHECK(bg.add(a, da) == perception::BackgroundStatus::kCapturing);
  CHECK(bg.add(b, db, &error) == perception::BackgroundStatus::kRejected);
  CHECK(error.find("size") != std::string::npos);
  cv::Mat bad;
  CHECK(bg.add(bad, da, &error) == perception::BackgroundStatus::kRejected);
}

TEST_CASE("the raw foreground equals the per-pixel rule on random images of any width", "[perception][mask]") {
  // The mask is computed 16 pixels at a time with saturating 16-bit arithmetic; this checks it
  // against the plain integer rule, including depths near 65535 and widths that leave a tail.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255), depth(0, 65535), small(-40, 40);
  for (const int width : {1, 15, 16, 17, 37, 64}) {
    perception::BackgroundOptions o;
    o.frames = 1;
    o.erosion_px = 0;
    o.depth_threshold_per_m2_mm = 100.0;  // thresholds up to ~0.43 m at 65 m: saturating sums
    perception::BackgroundModel bg(o);
    cv::Mat bgr0(9, width, CV_8UC3), depth0(9, width, CV_16UC1);
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < width; ++x) {
        bgr0.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(byte(rng)), uint8_t(byte(rng)), uint8_t(byte(rng)));
        depth0.at<uint16_t>(y, x) = uint16_t((x + y) % 5 == 0 ? 0 : depth(rng));
      }
    REQUIRE(bg.add(bgr0, depth0) == perception::BackgroundStatus::kReady);
    cv::Mat bgr = bgr0.clone(), d = depth0.clone();
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < width; ++x) {
        auto& c = bgr.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<uint8_t>(c[k] + small(rng));
        const int dz = (x % 3 == 0) ? depth(rng) : d.at<uint16_t>(y, x) + 20 * small(rng);
        d.at<uint16_t>(y, x) = uint16_t(std::clamp(dz, 0, 65535));
      }
    cv::Mat fg;
    bg.foreground(bgr, d, fg);
    const double per_mm2 = o.depth_threshold_per_m2_mm * 1e-6;
    int mismatches = 0, foreground = 0;
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < width; ++x) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x), b = bg.mean_bgr().at<cv::Vec3b>(y, x);
        const int dc = std::abs(c[0] - b[0]) + std::abs(c[1] - b[1]) + std::abs(c[2] - b[2]);
        const int bd = bg.mean_depth_mm().at<uint16_t>(y, x), dz = d.at<uint16_t>(y, x);
        const double z = bd;
        const int threshold = bd == 0 ? 65535 : int(std::min(65534.0, o.depth_threshold_mm + per_mm2 * z * z));
        const bool expected = dc > o.color_threshold || (dz != 0 && bd - dz > threshold);
        mismatches += (fg.at<uint8_t>(y, x) == 255) != expected;
        foreground += expected;
      }
    CHECK(mismatches == 0);
    CHECK(foreground > 0);
  }
}
