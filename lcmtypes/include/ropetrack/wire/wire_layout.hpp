#pragma once
// The wire layout of an LCM struct, as tables generated from the .lcm files at build time
// (lcmtypes/wire_layout_gen.py writes ropetrack/wire/wire_layouts.hpp). safe_decode walks a
// message with them before the generated decode runs (codec.hpp says why), so the walk and the
// generated code come from the same definitions: a field added to a .lcm file is walked too.
#include <cstdint>

namespace ropetrack::wire::layout {

enum class Kind : uint8_t { kInt8, kInt16, kInt32, kInt64, kFloat, kDouble, kBoolean, kByte, kString, kStruct };

/// One array dimension: a fixed size (`field` < 0), or the value of an earlier integer field of
/// the same struct (its index in `Struct::fields`).
struct Dim {
  int32_t fixed;
  int16_t field;
};

struct Struct;

struct Field {
  const char* name;
  Kind kind;
  const Struct* nested;  ///< for Kind::kStruct
  uint8_t num_dims;  ///< 0: a scalar
  Dim dims[4];
};

struct Struct {
  const char* name;  ///< e.g. "rgbd_frame_t", for messages
  const Field* fields;
  uint16_t num_fields;
  int64_t fingerprint;  ///< as lcm-gen computes it (its getHash()); checked by a test
};

/// Bytes on the wire of one element of a primitive kind (0 for strings and structs).
constexpr int primitive_bytes(Kind kind) {
  switch (kind) {
    case Kind::kInt8:
    case Kind::kBoolean:
    case Kind::kByte: return 1;
    case Kind::kInt16: return 2;
    case Kind::kInt32:
    case Kind::kFloat: return 4;
    case Kind::kInt64:
    case Kind::kDouble: return 8;
    case Kind::kString:
    case Kind::kStruct: return 0;
  }
  return 0;
}

}  // namespace ropetrack::wire::layout
