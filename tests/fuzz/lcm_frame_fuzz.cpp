// Fuzz target: LCM decoding of the message types the product reads (ropetrack.rgbd_frame_t,
// bot_core.image_t; rope_state_t and point_cloud_t which `ropetrack view/export` read back) and
// the codec that turns an rgbd_frame_t into an RgbdFrame.
// Contract: the safe decoders return false with an error naming the type, never crash, never
// allocate beyond the message (the fuzz script runs this with a small -malloc_limit_mb); a frame
// that decodes is a valid RgbdFrame that encodes and decodes back to the same images.
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_util.hpp"
#include "ropetrack/wire/codec.hpp"

using namespace ropetrack;

namespace {

template <class Msg>
void decode_one(const uint8_t* data, size_t size, const char* type) {
  Msg msg;
  std::string error;
  if (!wire::safe_decode(data, size, msg, &error) && !fuzz::names_input(error, type)) {
    fuzz::violation(std::string("error does not name ") + type + ": " + error);
  }
}

void decode_frame(const uint8_t* data, size_t size) {
  RgbdFrame frame;
  std::string error;
  if (!wire::decode_rgbd_frame(data, size, frame, &error)) {
    if (!fuzz::names_input(error, "rgbd_frame_t")) fuzz::violation("error does not name rgbd_frame_t: " + error);
    return;
  }
  if (!frame.is_valid(&error)) fuzz::violation("a decoded frame is invalid: " + error);
  // Round trip: what we decode we can publish again, and it reads back the same.
  const rgbd_frame_t msg = wire::to_lcm(frame);
  std::vector<uint8_t> buffer(static_cast<size_t>(msg.getEncodedSize()));
  if (msg.encode(buffer.data(), 0, static_cast<int>(buffer.size())) < 0) fuzz::violation("re-encoding failed");
  RgbdFrame again;
  if (!wire::decode_rgbd_frame(buffer.data(), buffer.size(), again, &error))
    fuzz::violation("round trip failed: " + error);
  if (cv::norm(again.bgr, frame.bgr, cv::NORM_INF) != 0 ||
      cv::norm(again.depth_mm, frame.depth_mm, cv::NORM_INF) != 0) {
    fuzz::violation("round trip changed the images");
  }
}

void with_hash(int64_t hash, const uint8_t* body, size_t size, std::vector<uint8_t>& out) {
  out.resize(8 + size);
  for (int i = 0; i < 8; ++i)
    out[static_cast<size_t>(i)] = static_cast<uint8_t>(static_cast<uint64_t>(hash) >> (56 - 8 * i));
  if (size) std::memcpy(out.data() + 8, body, size);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) {
    decode_frame(data, 0);
    return 0;
  }
  // The first byte picks a type whose fingerprint is put in front of the rest, so that mutations
  // reach the fields instead of dying at the fingerprint; 4 and up: the bytes as they are.
  const uint8_t mode = data[0] % 6;
  const uint8_t* body = data + 1;
  const size_t body_size = size - 1;
  std::vector<uint8_t> message;
  switch (mode) {
    case 0:
      with_hash(rgbd_frame_t::getHash(), body, body_size, message);
      decode_frame(message.data(), message.size());
      break;
    case 1:
      with_hash(bot_core::image_t::getHash(), body, body_size, message);
      decode_one<bot_core::image_t>(message.data(), message.size(), "image_t");
      break;
    case 2:
      with_hash(rope_state_t::getHash(), body, body_size, message);
      decode_one<rope_state_t>(message.data(), message.size(), "rope_state_t");
      break;
    case 3:
      with_hash(point_cloud_t::getHash(), body, body_size, message);
      decode_one<point_cloud_t>(message.data(), message.size(), "point_cloud_t");
      break;
    default:
      decode_frame(body, body_size);
      decode_one<bot_core::image_t>(body, body_size, "image_t");
      decode_one<rope_state_t>(body, body_size, "rope_state_t");
      decode_one<point_cloud_t>(body, body_size, "point_cloud_t");
  }
  return 0;
}
