// Uses the installed generated headers the way a client would: a rope state and a frame with its
// nested bot_core.image_t round-trip through encode/decode. Prints "consumer ok" and the
// fingerprints; exit 1 on a mismatch.
#include <cstdio>
#include <vector>

#include "ropetrack/rgbd_frame_t.hpp"
#include "ropetrack/rope_state_t.hpp"

int main() {
  ropetrack::rope_state_t state{};
  state.utime = 123;
  state.frame_name = "camera_optical";
  state.status = ropetrack::rope_state_t::STATUS_TRACKING;
  state.num_nodes = 2;
  state.positions = {{0.0, 0.1, 1.0}, {0.2, 0.1, 1.0}};
  state.velocities = {{0, 0, 0}, {0, 0, 0}};
  state.registered_positions = state.positions;
  state.visible = {1, 0};
  std::vector<char> buffer(state.getEncodedSize());
  if (state.encode(buffer.data(), 0, static_cast<int>(buffer.size())) != static_cast<int>(buffer.size())) return 1;
  ropetrack::rope_state_t back;
  if (back.decode(buffer.data(), 0, static_cast<int>(buffer.size())) != static_cast<int>(buffer.size())) return 1;
  if (back.num_nodes != 2 || back.positions[1][0] != 0.2 || back.visible[1] != 0 || back.frame_name != "camera_optical")
    return 1;

  ropetrack::rgbd_frame_t frame{};
  frame.camera.frame_name = "camera_optical";
  frame.color.pixelformat = bot_core::image_t::PIXEL_FORMAT_RGB;
  frame.color.size = 3;
  frame.color.data = {1, 2, 3};
  frame.depth.pixelformat = bot_core::image_t::PIXEL_FORMAT_LE_GRAY16;
  std::vector<char> frame_buffer(frame.getEncodedSize());
  frame.encode(frame_buffer.data(), 0, static_cast<int>(frame_buffer.size()));
  ropetrack::rgbd_frame_t frame_back;
  if (frame_back.decode(frame_buffer.data(), 0, static_cast<int>(frame_buffer.size())) < 0 ||
      frame_back.color.data[2] != 3)
    return 1;
  std::printf("consumer ok: rope_state_t %016llx rgbd_frame_t %016llx\n",
              static_cast<unsigned long long>(ropetrack::rope_state_t::getHash()),
              static_cast<unsigned long long>(ropetrack::rgbd_frame_t::getHash()));
  return 0;
}
