#pragma once
// RgbdFrame <-> ropetrack.rgbd_frame_t (colour as bot_core PIXEL_FORMAT_RGB, depth as
// PIXEL_FORMAT_LE_GRAY16 in mm). Decoding checks every size against the payload: messages come
// from the network and from files we did not write.
//
// Safe decoding: lcm-gen 1.3's generated decode() resizes each std::vector to the message's own
// size field before it checks the buffer, and decodes a string of length 0 as assign(p, -1); a
// 20-byte message can ask for gigabytes or crash. safe_decode() first walks the wire format with
// every length checked against the bytes left (arrays: 0 <= n <= bytes left, strings: 1 <= n <=
// bytes left, nested counts bounded the same way; at most 1024 strings or structs in one array),
// and only then calls the generated decode, which must end where the walk did. So no decode
// allocates more than the buffer can hold. The walk follows tables generated from the same .lcm
// files as the types (wire_layout.hpp), never a hand-written layout. Every place the product
// decodes a message goes through safe_decode (or decode_rgbd_frame, which uses it).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bot_core/image_t.hpp"
#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/grippers.hpp"
#include "ropetrack/estimator/tracker/track_result.hpp"
#include "ropetrack/gripper_state_t.hpp"
#include "ropetrack/point_cloud_t.hpp"
#include "ropetrack/rgbd_frame_t.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/tracker_status_t.hpp"
#include "ropetrack/wire/frame_compression.hpp"

namespace ropetrack::wire {

/// PREFIX_ROPE_STATE, PREFIX_CLOUD, PREFIX_STATUS, PREFIX_FRAME (one prefix per camera).
struct ChannelNames {
  std::string rope_state, cloud, status, frame;
  std::string grippers;  ///< PREFIX_GRIPPERS: the robot's grippers, read by the daemon
  static ChannelNames with_prefix(const std::string& prefix);
};
/// LCM's limit on a channel name (lcm.h: LCM_MAX_CHANNEL_NAME_LENGTH), for checking prefixes.
inline constexpr size_t kMaxChannelNameLength = 63;

/// The published state of one frame. Nodes are zero rows when the result has no state.
ropetrack::rope_state_t make_rope_state_msg(const tracker::TrackResult& result, const std::string& frame_name,
                                            int64_t publish_utime, float latency_ms);
ropetrack::point_cloud_t make_point_cloud_msg(const tracker::TrackResult& result, const std::string& frame_name);

/// A rope_state_t as values (what export and view read back).
struct RopeStateValues {
  int64_t utime = 0;
  int64_t sequence = 0;
  tracker::TrackingStatus status = tracker::TrackingStatus::kCapturingBackground;
  Eigen::MatrixX3d nodes;
  Eigen::MatrixX3d velocities;
  std::vector<bool> visible;
};
/// False (with `error` naming the field) when the counts disagree with the arrays or the status
/// is not one of TrackingStatus.
bool from_lcm(const ropetrack::rope_state_t& msg, RopeStateValues& values, std::string* error);

/// The frame with its images as `encoding` says (wire/frame_compression.hpp; raw by default).
ropetrack::rgbd_frame_t to_lcm(const RgbdFrame& frame, const FrameEncoding& encoding = {});
/// False (with `error` naming the field and the fault) for a malformed message.
bool from_lcm(const ropetrack::rgbd_frame_t& msg, RgbdFrame& frame, std::string* error);

/// Decodes raw bytes (an LCM message body) into a frame: fingerprint, truncation and size checks.
bool decode_rgbd_frame(const void* data, size_t size, RgbdFrame& frame, std::string* error);

/// Bounded decoding of one LCM message body (fingerprint first): false, with `error` naming the
/// type, the field and the fault, for a wrong fingerprint, a truncated message or a size field
/// larger than the bytes left (or negative). Never allocates more than `size` bytes of payload.
bool safe_decode(const void* data, size_t size, bot_core::image_t& msg, std::string* error);
bool safe_decode(const void* data, size_t size, ropetrack::rgbd_frame_t& msg, std::string* error);
bool safe_decode(const void* data, size_t size, ropetrack::rope_state_t& msg, std::string* error);
bool safe_decode(const void* data, size_t size, ropetrack::point_cloud_t& msg, std::string* error);
bool safe_decode(const void* data, size_t size, ropetrack::tracker_status_t& msg, std::string* error);
bool safe_decode(const void* data, size_t size, ropetrack::gripper_state_t& msg, std::string* error);

/// The gripper channel beside a frame channel: PREFIX_FRAME -> PREFIX_GRIPPERS (any other name
/// gets "_GRIPPERS" appended). Where `record` and `play --out-log` write the frames' grippers and
/// `lcmlog:` reads them.
std::string grippers_channel_for(const std::string& frame_channel);
/// At most this many grippers in one gripper_state_t (a robot has one or two).
inline constexpr int32_t kMaxGrippersPerMessage = 16;
/// The grippers of a message as samples at its utime, in the message's frame (the caller maps a
/// robot frame into the camera frame). False, with `error` naming the field, for counts that
/// disagree with the arrays, more than kMaxGrippersPerMessage grippers, a negative id, an id
/// given twice, a non-finite value or a quaternion not of unit length (within 1e-3).
bool from_lcm(const ropetrack::gripper_state_t& msg, std::vector<GripperSample>& samples, std::string* error);
ropetrack::gripper_state_t to_lcm(int64_t utime, const std::string& frame_name,
                                  const std::vector<GripperState>& grippers);

}  // namespace ropetrack::wire
