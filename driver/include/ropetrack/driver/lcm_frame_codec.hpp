#pragma once
// RgbdFrame <-> ropetrack.rgbd_frame_t (colour as bot_core PIXEL_FORMAT_RGB, depth as
// PIXEL_FORMAT_LE_GRAY16 in mm). Decoding checks every size against the payload: messages come
// from the network and from files we did not write.
#include <string>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/rgbd_frame_t.hpp"

namespace ropetrack {

ropetrack::rgbd_frame_t to_lcm(const RgbdFrame& frame);
/// False (with `error` naming the field and the fault) for a malformed message.
bool from_lcm(const ropetrack::rgbd_frame_t& msg, RgbdFrame& frame, std::string* error);

/// Decodes raw bytes (an LCM message body) into a frame: fingerprint, truncation and size checks.
bool decode_rgbd_frame(const void* data, size_t size, RgbdFrame& frame, std::string* error);

}  // namespace ropetrack
