// safe_decode's walk comes from the .lcm files (lcmtypes/wire_layout_gen.py): every type's table
// has lcm-gen's fingerprint, and for every message type, messages made from the table alone
// (random counts and contents, fixed seeds) decode with safe_decode and encode back to the same
// bytes; every cut of them is refused, never crashes.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "ropetrack/wire/codec.hpp"
#include "ropetrack/wire/wire_layouts.hpp"

using namespace ropetrack;
namespace layout = ropetrack::wire::layout;

namespace {

void put_be(std::vector<uint8_t>& out, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

// One struct's wire bytes from its table: counts 0..3, strings of 0..6 printable bytes, finite
// floating-point values, booleans 0 or 1.
void emit(const layout::Struct& s, std::mt19937& rng, std::vector<uint8_t>& out) {
  std::vector<int64_t> values(s.num_fields, 0);
  std::vector<bool> is_size(s.num_fields, false);
  for (uint16_t i = 0; i < s.num_fields; ++i)
    for (uint8_t d = 0; d < s.fields[i].num_dims; ++d)
      if (s.fields[i].dims[d].field >= 0) is_size[static_cast<size_t>(s.fields[i].dims[d].field)] = true;
  std::uniform_int_distribution<int> byte(0, 255), small(0, 3), printable(33, 126);
  for (uint16_t i = 0; i < s.num_fields; ++i) {
    const layout::Field& f = s.fields[i];
    int64_t count = 1;
    for (uint8_t d = 0; d < f.num_dims; ++d)
      count *= f.dims[d].field < 0 ? f.dims[d].fixed : values[static_cast<size_t>(f.dims[d].field)];
    for (int64_t k = 0; k < count; ++k) {
      switch (f.kind) {
        case layout::Kind::kString: {
          const int n = small(rng) * 2;
          put_be(out, static_cast<uint64_t>(n + 1), 4);
          for (int c = 0; c < n; ++c) out.push_back(static_cast<uint8_t>(printable(rng)));
          out.push_back(0);
          break;
        }
        case layout::Kind::kStruct: emit(*f.nested, rng, out); break;
        case layout::Kind::kBoolean: out.push_back(static_cast<uint8_t>(byte(rng) & 1)); break;
        case layout::Kind::kFloat: {
          const float v = static_cast<float>(byte(rng) - 128) / 7.0f;
          uint32_t bits;
          std::memcpy(&bits, &v, 4);
          put_be(out, bits, 4);
          break;
        }
        case layout::Kind::kDouble: {
          const double v = static_cast<double>(byte(rng) - 128) / 7.0;
          uint64_t bits;
          std::memcpy(&bits, &v, 8);
          put_be(out, bits, 8);
          break;
        }
        default: {
          const int bytes = layout::primitive_bytes(f.kind);
          const int64_t v = f.num_dims == 0 && is_size[i] ? small(rng) : byte(rng) - 128;
          if (f.num_dims == 0) values[i] = v;
          put_be(out, static_cast<uint64_t>(v), bytes);
        }
      }
    }
  }
}

template <class Msg>
void every_message_round_trips() {
  const layout::Struct& s = layout::LayoutOf<Msg>::value;
  INFO(s.name);
  CHECK(s.fingerprint == Msg::getHash());
  for (unsigned seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    std::vector<uint8_t> bytes;
    put_be(bytes, static_cast<uint64_t>(Msg::getHash()), 8);
    emit(s, rng, bytes);
    INFO("seed " << seed << ", " << bytes.size() << " bytes");
    Msg msg;
    std::string error;
    REQUIRE(wire::safe_decode(bytes.data(), bytes.size(), msg, &error));
    // safe_decode(encode(x)) == x, compared as the bytes the generated encoder writes.
    std::vector<uint8_t> again(static_cast<size_t>(msg.getEncodedSize()));
    REQUIRE(msg.encode(again.data(), 0, static_cast<int>(again.size())) == static_cast<int>(again.size()));
    CHECK(again == bytes);
    Msg back;
    REQUIRE(wire::safe_decode(again.data(), again.size(), back, &error));
    std::vector<uint8_t> third(static_cast<size_t>(back.getEncodedSize()));
    back.encode(third.data(), 0, static_cast<int>(third.size()));
    CHECK(third == bytes);
    // Every cut is refused with the type's name.
    for (size_t cut = 0; cut < bytes.size(); ++cut) {
      Msg partial;
      error.clear();
      CHECK_FALSE(wire::safe_decode(bytes.data(), cut, partial, &error));
      CHECK(error.find(s.name) == 0);
    }
  }
}

}  // namespace

TEST_CASE("wire layouts: each table has lcm-gen's fingerprint", "[lcmtypes][wire]") {
  CHECK(layout::LayoutOf<bot_core::image_metadata_t>::value.fingerprint == bot_core::image_metadata_t::getHash());
  CHECK(layout::LayoutOf<ropetrack::camera_info_t>::value.fingerprint == ropetrack::camera_info_t::getHash());
}

TEST_CASE("wire layouts: every message type made from its table round-trips through safe_decode", "[lcmtypes][wire]") {
  every_message_round_trips<bot_core::image_t>();
  every_message_round_trips<ropetrack::rgbd_frame_t>();
  every_message_round_trips<ropetrack::rope_state_t>();
  every_message_round_trips<ropetrack::point_cloud_t>();
  every_message_round_trips<ropetrack::tracker_status_t>();
  every_message_round_trips<ropetrack::gripper_state_t>();
}

TEST_CASE("wire layouts: more strings or structs in one array than a message may hold are refused",
          "[lcmtypes][wire]") {
  bot_core::image_t img{};
  img.width = img.height = 1;
  img.nmetadata = 1025;
  img.metadata.resize(1025);
  for (auto& m : img.metadata) m.key.push_back('k');  // (GCC 12 -Wrestrict misfires on = "k" here)
  std::vector<uint8_t> bytes(static_cast<size_t>(img.getEncodedSize()));
  img.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  bot_core::image_t out;
  std::string error;
  CHECK_FALSE(wire::safe_decode(bytes.data(), bytes.size(), out, &error));
  CHECK(error == "image_t does not decode: nmetadata: 1025 strings or structs, more than the 1024 a message may hold");
  img.nmetadata = 1024;
  img.metadata.resize(1024);
  bytes.resize(static_cast<size_t>(img.getEncodedSize()));
  img.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  CHECK(wire::safe_decode(bytes.data(), bytes.size(), out, &error));
}
