#include <catch2/catch.hpp>

#include "ropetrack/estimator/perception/front_end.hpp"

using namespace ropetrack;

namespace {
RgbdFrame table_frame(int w = 64, int h = 48) {
  RgbdFrame f;
  f.intrinsics.width = w;
  f.intrinsics.height = h;
  f.intrinsics.cx = w / 2.0;
  f.intrinsics.cy = h / 2.0;
  f.intrinsics.fx = f.intrinsics.fy = 60;
  f.bgr = cv::Mat(h, w, CV_8UC3, cv::Scalar(40, 160, 40));
  f.depth_mm = cv::Mat(h, w, CV_16UC1, cv::Scalar(1000));
  return f;
}
}  // namespace

TEST_CASE("front end: background capture then clouds, and bad frames give statuses", "[perception][front_end]") {
  perception::PerceptionOptions o;
  o.background.frames = 2;
  perception::PerceptionFrontEnd fe(o);
  CHECK(fe.process(table_frame()).status == perception::FrontEndStatus::kCapturingBackground);
  CHECK(fe.process(table_frame()).status == perception::FrontEndStatus::kCapturingBackground);
  REQUIRE(fe.background_ready());

  RgbdFrame f = table_frame();
  f.bgr(cv::Rect(10, 20, 30, 2)).setTo(cv::Scalar(30, 30, 200));
  f.depth_mm(cv::Rect(10, 20, 30, 2)).setTo(990);
  auto r = fe.process(f);
  REQUIRE(r.status == perception::FrontEndStatus::kOk);
  CHECK(r.counts.observed == 60);
  CHECK(r.cloud.size() > 0);

  SECTION("empty images") {
    RgbdFrame bad = table_frame();
    bad.bgr.release();
    auto s = fe.process(bad);
    CHECK(s.status == perception::FrontEndStatus::kBadFrame);
    CHECK(s.message.find("empty") != std::string::npos);
  }
  SECTION("mismatched colour and depth") {
    RgbdFrame bad = table_frame();
    bad.depth_mm = cv::Mat(10, 10, CV_16UC1, cv::Scalar(1000));
    CHECK(fe.process(bad).status == perception::FrontEndStatus::kBadFrame);
  }
  SECTION("another size than the background") {
    CHECK(fe.process(table_frame(80, 60)).status == perception::FrontEndStatus::kSizeMismatch);
  }
  SECTION("all-invalid depth") {
    RgbdFrame bad = table_frame();
    bad.depth_mm.setTo(0);
    CHECK(fe.process(bad).status == perception::FrontEndStatus::kNoValidDepth);
  }
  SECTION("NaN intrinsics") {
    RgbdFrame bad = table_frame();
    bad.intrinsics.fx = std::nan("");
    CHECK(fe.process(bad).status == perception::FrontEndStatus::kBadFrame);
  }
  SECTION("wrong image type") {
    RgbdFrame bad = table_frame();
    bad.depth_mm.convertTo(bad.depth_mm, CV_32F);
    CHECK(fe.process(bad).status == perception::FrontEndStatus::kBadFrame);
  }
}
