// Every generated type round-trips, and bot_core.image_t's fingerprint equals libbot2's, computed
// here from libbot2's field list with lcm-gen's hash (independently of the generated code).
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "bot_core/image_t.hpp"
#include "ropetrack/camera_info_t.hpp"
#include "ropetrack/point_cloud_t.hpp"
#include "ropetrack/rgbd_frame_t.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/tracker_status_t.hpp"

namespace {

// lcm-gen's member hash (lcmgen.c: hash_update / hash_string_update / lcm_struct_hash).
int64_t hash_update(int64_t v, char c) { return ((v << 8) ^ (v >> 55)) + c; }
int64_t hash_string(int64_t v, const std::string& s) {
  v = hash_update(v, static_cast<char>(s.size()));
  for (char c : s) v = hash_update(v, c);
  return v;
}
struct Member {
  std::string name;
  std::string primitive_type;  // empty for a nested struct
  std::vector<std::string> dims;  // variable-size dimension names (mode LCM_VAR = 1)
};
int64_t struct_hash(const std::vector<Member>& members) {
  int64_t v = 0x12345678;
  for (const auto& m : members) {
    v = hash_string(v, m.name);
    if (!m.primitive_type.empty()) v = hash_string(v, m.primitive_type);
    v = hash_update(v, static_cast<char>(m.dims.size()));
    for (const auto& d : m.dims) {
      v = hash_update(v, 1);  // LCM_VAR
      v = hash_string(v, d);
    }
  }
  return v;
}
uint64_t rotl1(uint64_t h) { return (h << 1) | (h >> 63); }

template <class T>
T round_trip(const T& in) {
  std::vector<uint8_t> buf(static_cast<size_t>(in.getEncodedSize()));
  REQUIRE(in.encode(buf.data(), 0, static_cast<int>(buf.size())) == static_cast<int>(buf.size()));
  T out;
  REQUIRE(out.decode(buf.data(), 0, static_cast<int>(buf.size())) == static_cast<int>(buf.size()));
  // A truncated buffer must be refused.
  T truncated;
  CHECK(truncated.decode(buf.data(), 0, static_cast<int>(buf.size()) - 1) < 0);
  return out;
}

}  // namespace

TEST_CASE("bot_core.image_t fingerprint equals libbot2's", "[lcmtypes]") {
  // libbot2 lcmtypes/bot_core_image_metadata_t.lcm and bot_core_image_t.lcm field lists.
  const int64_t metadata_base = struct_hash({{"key", "string", {}}, {"n", "int32_t", {}}, {"value", "byte", {"n"}}});
  const int64_t image_base = struct_hash({{"utime", "int64_t", {}},
                                          {"width", "int32_t", {}},
                                          {"height", "int32_t", {}},
                                          {"row_stride", "int32_t", {}},
                                          {"pixelformat", "int32_t", {}},
                                          {"size", "int32_t", {}},
                                          {"data", "byte", {"size"}},
                                          {"nmetadata", "int32_t", {}},
                                          {"metadata", "", {"nmetadata"}}});
  const uint64_t metadata_fp = rotl1(static_cast<uint64_t>(metadata_base));
  const uint64_t image_fp = rotl1(static_cast<uint64_t>(image_base) + metadata_fp);
  CHECK(static_cast<uint64_t>(bot_core::image_metadata_t::getHash()) == metadata_fp);
  CHECK(static_cast<uint64_t>(bot_core::image_t::getHash()) == image_fp);
  CHECK(+bot_core::image_t::PIXEL_FORMAT_LE_GRAY16 == 909199180);
  CHECK(+bot_core::image_t::PIXEL_FORMAT_RGB == 859981650);
  CHECK(+bot_core::image_t::PIXEL_FORMAT_MJPEG == 1196444237);
}

TEST_CASE("every type encodes and decodes", "[lcmtypes]") {
  SECTION("image_t with metadata") {
    bot_core::image_t img{};  // {}: lcm-gen types leave scalars uninitialised (nmetadata!)
    img.utime = 42;
    img.width = 2;
    img.height = 1;
    img.row_stride = 6;
    img.pixelformat = bot_core::image_t::PIXEL_FORMAT_RGB;
    img.size = 6;
    img.data = {1, 2, 3, 4, 5, 6};
    img.nmetadata = 1;
    img.metadata.resize(1);
    img.metadata[0].key = "exposure";
    img.metadata[0].n = 2;
    img.metadata[0].value = {7, 8};
    const auto out = round_trip(img);
    CHECK(out.data == img.data);
    CHECK(out.metadata[0].key == "exposure");
    CHECK(out.metadata[0].value == img.metadata[0].value);
  }
  SECTION("rope_state_t") {
    ropetrack::rope_state_t s{};
    s.utime = 1000;
    s.publish_utime = 1005;
    s.sequence = 3;
    s.frame_name = "camera_optical";
    s.status = ropetrack::rope_state_t::STATUS_OCCLUDED;
    s.rope_length = 1.0;
    s.num_nodes = 3;
    s.positions = {{0, 0, 1}, {0.1, 0, 1}, {0.2, 0, 1}};
    s.velocities = {{0, 0, 0}, {0, 0, 0}, {0, 0.5, 0}};
    s.registered_positions = s.positions;
    s.visible = {true, false, true};
    s.latency_ms = 2.5f;
    const auto out = round_trip(s);
    CHECK(out.positions == s.positions);
    CHECK(out.visible == s.visible);
    CHECK(out.status == +ropetrack::rope_state_t::STATUS_OCCLUDED);  // + : no ODR-use of the constant
  }
  SECTION("point_cloud_t") {
    ropetrack::point_cloud_t c{};
    c.utime = 1;
    c.frame_name = "camera_optical";
    c.num_points = 2;
    c.points = {{0.f, 0.f, 1.f}, {0.1f, 0.f, 1.f}};
    c.source = {ropetrack::point_cloud_t::SOURCE_OBSERVED, ropetrack::point_cloud_t::SOURCE_RECOVERED};
    const auto out = round_trip(c);
    CHECK(out.points == c.points);
    CHECK(out.source == c.source);
  }
  SECTION("tracker_status_t") {
    ropetrack::tracker_status_t t{};
    t.utime = 9;
    t.source_uri = "openni";
    t.device_state = ropetrack::tracker_status_t::DEVICE_LOST;
    t.num_stages = 2;
    t.stage_names = {"segmentation", "spr"};
    t.stage_median_ms = {0.2f, 1.1f};
    t.stage_p99_ms = {0.3f, 1.9f};
    t.table_valid = true;
    const auto out = round_trip(t);
    CHECK(out.stage_names == t.stage_names);
    CHECK(out.device_state == +ropetrack::tracker_status_t::DEVICE_LOST);
  }
  SECTION("rgbd_frame_t with camera_info_t") {
    ropetrack::rgbd_frame_t
        f{};  // color.nmetadata and depth.nmetadata were garbage: encode read metadata[] past its end
    f.utime = 5;
    f.sequence = 6;
    f.camera.width = 1;
    f.camera.height = 1;
    f.camera.fx = 525;
    f.camera.distortion[0] = 0.1;
    f.color.width = 1;
    f.color.height = 1;
    f.color.size = 3;
    f.color.row_stride = 3;
    f.color.data = {1, 2, 3};
    f.depth.width = 1;
    f.depth.height = 1;
    f.depth.size = 2;
    f.depth.row_stride = 2;
    f.depth.data = {0xe8, 0x03};
    const auto out = round_trip(f);
    CHECK(out.camera.fx == 525);
    CHECK(out.camera.distortion[0] == 0.1);
    CHECK(out.depth.data == f.depth.data);
  }
}
