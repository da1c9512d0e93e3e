#include <catch2/catch.hpp>

#include <random>

#include <opencv2/imgproc.hpp>

#include "ropetrack/estimator/perception/segmentation.hpp"

using namespace ropetrack;

TEST_CASE("red wraps around hue 0", "[perception][segmentation]") {
  perception::SegmentationOptions o;  // 170..10
  perception::ColorSegmenter seg(o);
  CHECK(seg.is_rope_color(30, 30, 200));  // pure-ish red, hue ~0
  CHECK(seg.is_rope_color(60, 20, 200));  // magenta-leaning red, hue ~175
  CHECK(seg.is_rope_color(20, 50, 200));  // orange-leaning red, hue ~5
  CHECK_FALSE(seg.is_rope_color(40, 160, 40));  // table green
  CHECK_FALSE(seg.is_rope_color(150, 150, 150));  // grey: no saturation
  CHECK_FALSE(seg.is_rope_color(5, 5, 30));  // too dark
  CHECK_FALSE(seg.is_rope_color(20, 200, 220));  // yellow
}

TEST_CASE("the lookup table agrees with the HSV rule away from thresholds", "[perception][segmentation]") {
  perception::SegmentationOptions o;
  perception::ColorSegmenter seg(o);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> c(0, 255);
  int agree = 0, total = 0;
  for (int i = 0; i < 20000; ++i) {
    const auto b = static_cast<uint8_t>(c(rng)), g = static_cast<uint8_t>(c(rng)), r = static_cast<uint8_t>(c(rng));
    ++total;
    agree += seg.is_rope_color(b, g, r) == perception::hsv_in_range(b, g, r, o);
  }
  // Cells of 8 levels: only colours within half a cell of a threshold may differ.
  CHECK(agree > 0.97 * total);
}

TEST_CASE("segment marks rope colour with valid depth, and without depth apart", "[perception][segmentation]") {
  perception::SegmentationOptions o;
  perception::ColorSegmenter seg(o);
  cv::Mat bgr(4, 4, CV_8UC3, cv::Scalar(40, 160, 40));
  cv::Mat depth(4, 4, CV_16UC1, cv::Scalar(1000));
  bgr.at<cv::Vec3b>(1, 1) = {30, 30, 200};
  bgr.at<cv::Vec3b>(2, 2) = {30, 30, 200};
  depth.at<uint16_t>(2, 2) = 0;  // invalid depth: not a rope point
  bgr.at<cv::Vec3b>(3, 3) = {30, 30, 200};
  depth.at<uint16_t>(3, 3) = 5000;  // beyond depth_max_mm
  cv::Mat mask;
  seg.segment(bgr, depth, mask);
  CHECK(mask.at<uint8_t>(1, 1) == 255);
  CHECK(mask.at<uint8_t>(2, 2) == perception::kRopeColorNoDepth);  // seen, but no depth: not a cloud point
  CHECK(mask.at<uint8_t>(3, 3) == 0);
  CHECK(cv::countNonZero(mask == 255) == 1);
}

TEST_CASE("gated segmentation equals segmentation AND the gate", "[perception][segmentation]") {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> byte(0, 255), depth(0, 3000), coin(0, 9);
  perception::ColorSegmenter seg(perception::SegmentationOptions{});
  for (const int width : {5, 8, 19, 40}) {
    cv::Mat bgr(7, width, CV_8UC3), d(7, width, CV_16UC1), gate(7, width, CV_8UC1);
    for (int y = 0; y < 7; ++y)
      for (int x = 0; x < width; ++x) {
        // Half the pixels rope-red, so both rope and not-rope pixels fall inside and outside the gate.
        bgr.at<cv::Vec3b>(y, x) = coin(rng) < 5 ? cv::Vec3b(30, 30, 200)
                                                : cv::Vec3b(uint8_t(byte(rng)), uint8_t(byte(rng)), uint8_t(byte(rng)));
        d.at<uint16_t>(y, x) = uint16_t(coin(rng) == 0 ? 0 : depth(rng));
        gate.at<uint8_t>(y, x) = (y == 3 || coin(rng) < 3) ? 255 : 0;  // row 3: a whole gated-in row
      }
    cv::Mat full, gated, expected;
    seg.segment(bgr, d, full);
    seg.segment(bgr, d, gate, gated);
    cv::bitwise_and(full, gate, expected);
    CHECK(cv::countNonZero(gated != expected) == 0);
    CHECK(cv::countNonZero(expected) > 0);
  }
}

TEST_CASE("segmentation options are validated", "[perception][segmentation]") {
  perception::SegmentationOptions o;
  std::string error;
  CHECK(o.is_valid(&error));
  o.hue_min = 200;
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("hue_min") != std::string::npos);
  o = {};
  o.depth_min_mm = 4000;
  CHECK_FALSE(o.is_valid(&error));
}
