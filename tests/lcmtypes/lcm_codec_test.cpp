#include <catch2/catch.hpp>

#include <vector>

#include "ropetrack/wire/codec.hpp"
#include "ropetrack/synthetic/scene.hpp"

using namespace ropetrack;

TEST_CASE("rgbd_frame_t round trip is exact", "[driver][lcm]") {
  const auto scene = synthetic::Scene::make("static");
  const RgbdFrame in = scene.render(15).frame;
  const auto msg = wire::to_lcm(in);
  CHECK(msg.depth.pixelformat == +bot_core::image_t::PIXEL_FORMAT_LE_GRAY16);
  CHECK(msg.color.pixelformat == +bot_core::image_t::PIXEL_FORMAT_RGB);
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  RgbdFrame out;
  std::string error;
  REQUIRE(wire::decode_rgbd_frame(buf.data(), buf.size(), out, &error));
  CHECK(out.utime == in.utime);
  CHECK(out.sequence == in.sequence);
  CHECK(cv::countNonZero(out.depth_mm != in.depth_mm) == 0);
  cv::Mat diff;
  cv::absdiff(out.bgr, in.bgr, diff);
  CHECK(cv::countNonZero(diff.reshape(1)) == 0);
  CHECK(out.intrinsics.cx == in.intrinsics.cx);

  SECTION("truncated") {
    CHECK_FALSE(wire::decode_rgbd_frame(buf.data(), buf.size() / 2, out, &error));
    CHECK(error.find("does not decode") != std::string::npos);
  }
  SECTION("wrong fingerprint") {
    buf[0] ^= 0xff;
    CHECK_FALSE(wire::decode_rgbd_frame(buf.data(), buf.size(), out, &error));
  }
}

TEST_CASE("malformed rgbd_frame_t fields are refused with the field's name", "[driver][lcm]") {
  const auto scene = synthetic::Scene::make("static");
  const auto good = wire::to_lcm(scene.render(0).frame);
  RgbdFrame out;
  std::string error;
  auto bad = good;
  bad.depth.pixelformat = bot_core::image_t::PIXEL_FORMAT_GRAY;
  CHECK_FALSE(wire::from_lcm(bad, out, &error));
  CHECK(error.find("rgbd_frame_t.depth: unsupported pixelformat") == 0);
  bad = good;
  bad.color.size = 10;
  CHECK_FALSE(wire::from_lcm(bad, out, &error));
  CHECK(error.find("rgbd_frame_t.color: size field") == 0);
  bad = good;
  bad.depth.width = -5;
  CHECK_FALSE(wire::from_lcm(bad, out, &error));
  CHECK(error.find("rgbd_frame_t.depth") == 0);
  bad = good;
  bad.camera.fx = std::nan("");
  CHECK_FALSE(wire::from_lcm(bad, out, &error));
  CHECK(error.find("rgbd_frame_t.camera") == 0);
  bad = good;
  bad.depth.row_stride = 2;
  CHECK_FALSE(wire::from_lcm(bad, out, &error));
  bad = good;
  bad.camera.width = 320;
  CHECK_FALSE(wire::from_lcm(bad, out, &error));
}
