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

namespace {
std::vector<uint8_t> encode_grippers(const ropetrack::gripper_state_t& msg) {
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}
}  // namespace

TEST_CASE("gripper_state_t: round trip, and every malformed message refused by field", "[lcm][grippers]") {
  // Issue 24: the robot's grippers on PREFIX_GRIPPERS, from anyone on the bus.
  GripperState a, b;
  a.id = 0;
  a.position = Eigen::Vector3d(0.1, -0.2, 1.0);
  b.id = 3;
  b.closed = true;
  b.position = Eigen::Vector3d(-0.1, 0.0, 0.9);
  b.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  const auto bytes = encode_grippers(wire::to_lcm(1234, "camera_optical", {a, b}));
  ropetrack::gripper_state_t msg;
  std::string error;
  REQUIRE(wire::safe_decode(bytes.data(), bytes.size(), msg, &error));
  std::vector<GripperSample> samples;
  REQUIRE(wire::from_lcm(msg, samples, &error));
  REQUIRE(samples.size() == 2);
  CHECK(samples[0].utime == 1234);
  CHECK(samples[1].state.id == 3);
  CHECK(samples[1].state.closed);
  CHECK(samples[1].state.position.isApprox(b.position));
  CHECK(samples[1].state.orientation.isApprox(b.orientation));
  CHECK(wire::ChannelNames::with_prefix("CAM2").grippers == "CAM2_GRIPPERS");

  // Bytes: truncated anywhere, a count larger than the message.
  for (size_t cut = 0; cut < bytes.size(); cut += 7) {
    INFO("cut at " << cut);
    CHECK_FALSE(wire::safe_decode(bytes.data(), cut, msg, &error));
  }
  std::vector<uint8_t> huge = bytes;
  const size_t count_at = 8 + 8 + 4 + std::string("camera_optical").size() + 1;  // hash, utime, string
  huge[count_at] = 0x7f;
  CHECK_FALSE(wire::safe_decode(huge.data(), huge.size(), msg, &error));
  CHECK_THAT(error, Catch::Contains("num_grippers"));

  // Values: each fault named.
  const auto refused = [&](ropetrack::gripper_state_t m, const std::string& expected) {
    INFO(expected);
    CHECK_FALSE(wire::from_lcm(m, samples, &error));
    CHECK_THAT(error, Catch::Contains(expected));
  };
  auto m = wire::to_lcm(1, "camera_optical", {a, b});
  auto twice = m;
  twice.id[1] = 0;
  refused(twice, "gripper 1: id 0 given twice");
  auto negative = m;
  negative.id[0] = -4;
  refused(negative, "gripper 0: negative id -4");
  auto nan = m;
  nan.position[1][2] = std::nan("");
  refused(nan, "gripper 1: a value is not finite");
  auto skew = m;
  skew.orientation[0] = {0, 0, 0, 2};
  refused(skew, "gripper 0: the orientation is not a unit quaternion");
  auto counts = m;
  counts.num_grippers = 3;
  refused(counts, "num_grippers 3 disagrees with the arrays");
  std::vector<GripperState> many(wire::kMaxGrippersPerMessage + 1, a);
  for (size_t i = 0; i < many.size(); ++i) many[i].id = static_cast<int>(i);
  refused(wire::to_lcm(1, "camera_optical", many), "is more than 16");
}

namespace {

std::vector<uint8_t> encode_frame(const ropetrack::rgbd_frame_t& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

bool same_images(const RgbdFrame& a, const RgbdFrame& b) {
  cv::Mat diff;
  cv::absdiff(a.bgr, b.bgr, diff);
  return a.bgr.size() == b.bgr.size() && cv::countNonZero(diff.reshape(1)) == 0 &&
         cv::countNonZero(a.depth_mm != b.depth_mm) == 0;
}

}  // namespace

TEST_CASE("rgbd_frame_t lossless compression decodes bit for bit, and is smaller", "[lcm][compression]") {
  const auto scene = synthetic::Scene::make("arm_over");
  wire::FrameEncoding lossless;
  lossless.compression = wire::FrameCompression::kLossless;
  for (int i : {0, 15, 40}) {  // the empty table, the rope, the arm over it
    const RgbdFrame in = scene.render(i).frame;
    const auto raw = encode_frame(wire::to_lcm(in));
    const auto msg = wire::to_lcm(in, lossless);
    std::string codec;
    CHECK(wire::image_compression(msg.color, codec));
    CHECK(codec == wire::kDeltaZstd);
    CHECK(wire::image_compression(msg.depth, codec));
    const auto buf = encode_frame(msg);
    INFO("frame " << i << ": raw " << raw.size() << " bytes, lossless " << buf.size());
    CHECK(buf.size() < raw.size() / 2);
    RgbdFrame out;
    std::string error;
    REQUIRE(wire::decode_rgbd_frame(buf.data(), buf.size(), out, &error));
    CHECK(same_images(in, out));
  }
  // Extremes of the filter: random samples (no prediction helps) and wrap-around residuals.
  RgbdFrame noise = scene.render(15).frame;
  cv::randu(noise.bgr, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::randu(noise.depth_mm, cv::Scalar(0), cv::Scalar(65536));
  const auto buf = encode_frame(wire::to_lcm(noise, lossless));
  RgbdFrame out;
  std::string error;
  REQUIRE(wire::decode_rgbd_frame(buf.data(), buf.size(), out, &error));
  CHECK(same_images(noise, out));
}

TEST_CASE("rgbd_frame_t jpeg compression: colour close, depth exact", "[lcm][compression]") {
  const RgbdFrame in = synthetic::Scene::make("static").render(15).frame;
  wire::FrameEncoding jpeg;
  jpeg.compression = wire::FrameCompression::kJpeg;
  jpeg.jpeg_quality = 90;
  const auto msg = wire::to_lcm(in, jpeg);
  CHECK(msg.color.pixelformat == +bot_core::image_t::PIXEL_FORMAT_MJPEG);
  const auto buf = encode_frame(msg);
  CHECK(buf.size() < encode_frame(wire::to_lcm(in)).size() / 5);
  RgbdFrame out;
  std::string error;
  REQUIRE(wire::decode_rgbd_frame(buf.data(), buf.size(), out, &error));
  CHECK(cv::countNonZero(out.depth_mm != in.depth_mm) == 0);
  CHECK(cv::norm(out.bgr, in.bgr, cv::NORM_L1) / static_cast<double>(in.bgr.total() * 3) <
        3.0);  // mean error, grey levels
}

TEST_CASE("a compressed rgbd_frame_t that lies about its data is refused by field, never decoded past",
          "[lcm][compression]") {
  const RgbdFrame in = synthetic::Scene::make("static").render(15).frame;
  wire::FrameEncoding lossless;
  lossless.compression = wire::FrameCompression::kLossless;
  const auto good = wire::to_lcm(in, lossless);
  auto refused = [](ropetrack::rgbd_frame_t msg) {
    const auto buf = encode_frame(msg);
    RgbdFrame out;
    std::string error;
    const bool ok = wire::decode_rgbd_frame(buf.data(), buf.size(), out, &error);
    return ok ? std::string("decoded") : error;
  };
  auto m = good;
  m.depth.data.resize(m.depth.data.size() / 2);  // truncated zstd frame
  m.depth.size = static_cast<int32_t>(m.depth.data.size());
  CHECK(refused(m).find("rgbd_frame_t.depth: compressed data is corrupt") != std::string::npos);
  m = good;
  m.color.height /= 2;  // the frame decodes to more than row_stride x height
  CHECK(refused(m).find("rgbd_frame_t.color: compressed data decodes to") != std::string::npos);
  m = good;
  m.color.data = {1, 2, 3, 4, 5, 6, 7, 8};
  m.color.size = 8;
  CHECK(refused(m).find("rgbd_frame_t.color: compressed data is not a zstd frame") != std::string::npos);
  m = good;
  m.depth.metadata[0].value = {'p', 'n', 'g'};
  m.depth.metadata[0].n = 3;
  CHECK(refused(m).find("rgbd_frame_t.depth: unknown compression 'png'") != std::string::npos);
  m = good;
  m.color.row_stride += 3;
  CHECK(refused(m).find("row_stride of a compressed image") != std::string::npos);
  CHECK(refused(good) == "decoded");
}

TEST_CASE("frame compression names", "[lcm][compression]") {
  wire::FrameCompression c{};
  for (const char* name : {"none", "lossless", "jpeg"}) {
    REQUIRE(wire::parse_frame_compression(name, c));
    CHECK(std::string(wire::to_string(c)) == name);
  }
  CHECK_FALSE(wire::parse_frame_compression("zip", c));
}
