#pragma once
// The `daemon:` section of the config file: what ropetrackd reads from, where it publishes, and
// how it queues. Visit protocol of ropetrack/estimator/params.hpp (one loader, one range check).
#include <string>

#include <Eigen/Geometry>

#include "ropetrack/estimator/params.hpp"

namespace ropetrack::config {

/// The LCM URL used when neither the config, --lcm-url nor LCM_DEFAULT_URL name one: LCM's usual
/// multicast group with ttl=0, so traffic never leaves the host unless asked for.
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

/// "" for a usable channel prefix (letters, digits and '_'; short enough for LCM's 63-character
/// channel names); otherwise the fault, to follow the key's name (": must not be empty", " = 'a.b':
/// only letters, ..."). The daemon's `channel_prefix` and `view`'s `--channel-prefix` (a regular
/// expression to LCM's subscribe, so it must hold no pattern characters).
std::string channel_prefix_problem(const std::string& channel_prefix);

struct DaemonOptions {
  std::string source = "openni";
  /// Empty: the LCM_DEFAULT_URL environment variable if set, else kDefaultLcmUrl.
  std::string lcm_url;
  std::string channel_prefix = "ROPETRACK";
  std::string frame_name = "camera_optical";
  bool publish_frames = false;
  /// PREFIX_FRAME's images (and so a recording's): none, lossless or jpeg (wire::FrameCompression).
  std::string frame_compression = "none";
  int frame_jpeg_quality = 90;
  bool publish_cloud = true;
  double status_period_s = 1.0;
  int queue_depth = 2;
  int publish_queue_depth = 8;
  bool realtime = false;
  int read_timeout_ms = 1000;
  /// No frame tracked for this long (or the camera lost): the published tracking status is LOST.
  int stale_after_ms = 1000;
  double reopen_interval_s = 1.0;
  int camera_width = 640;
  int camera_height = 480;
  int camera_fps = 30;
  /// Empty: the source's own intrinsics.
  std::string camera_info;
  std::string log_level = "info";
  /// Empty: no recording by the daemon itself.
  std::string record_dir;
  int record_max_mb = 1024;
  int record_queue_mb = 64;
  /// The robot's grippers (PREFIX_GRIPPERS, docs/design.md "Grippers"): messages in this frame
  /// are mapped into the camera's by camera_from_robot; empty: only camera_optical messages.
  std::string robot_frame;
  /// Subscribe to PREFIX_GRIPPERS. Off by default: a subscription opens a receive socket (with
  /// udpm, bound to the LCM port on every interface), which the daemon otherwise never has.
  bool grippers = false;
  /// "tx ty tz qx qy qz qw" (m, unit quaternion) or 16 numbers of a row-major 4x4 rigid matrix:
  /// a point in robot_frame times this is the point in the camera optical frame.
  std::string camera_from_robot;
  int gripper_max_age_ms = 100;

  template <class V>
  void visit(V& v) {
    v("source", source,
      "frame source URI: openni[:URI-or-serial], freenect[:INDEX-or-SERIAL], oni:PATH, lcmlog:PATH, tum:DIR, "
      "synthetic:SCENE");
    v("lcm_url", lcm_url,
      "LCM provider URL; empty: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0 (host only)");
    v("channel_prefix", channel_prefix,
      "channel prefix, one per camera: PREFIX_ROPE_STATE, PREFIX_CLOUD, PREFIX_STATUS, PREFIX_FRAME");
    v("frame_name", frame_name, "frame_name written into rope_state_t and point_cloud_t");
    v("publish_frames", publish_frames,
      "publish every raw frame on PREFIX_FRAME (for lcm-logger recordings; ~1.5 MB/frame)", false, true);
    v("frame_compression", frame_compression,
      "with publish_frames: none (raw, about 46 MB/s at 640x480x30 Hz), lossless (zstd, decoded bit for bit) or jpeg "
      "(colour JPEG at frame_jpeg_quality, depth lossless)");
    v("frame_jpeg_quality", frame_jpeg_quality, "frame_compression jpeg: the colour's JPEG quality", 1, 100);
    v("publish_cloud", publish_cloud, "publish the recovered cloud on PREFIX_CLOUD every frame", false, true);
    v("status_period", status_period_s, "period of PREFIX_STATUS and of the systemd STATUS= line, s", 0.05, 60.0);
    v("queue_depth", queue_depth, "frames buffered between capture and tracking (live sources drop the oldest)", 1, 2);
    v("publish_queue_depth", publish_queue_depth, "results buffered for the LCM thread (drops the oldest when full)", 1,
      1000);
    v("realtime", realtime, "offline sources: pace frames by their timestamps instead of as fast as possible", false,
      true);
    v("read_timeout_ms", read_timeout_ms, "live sources: a read without a frame for this long counts as a timeout, ms",
      50, 60000);
    v("stale_after_ms", stale_after_ms,
      "no frame tracked for this long, or the camera lost or reconnecting: PREFIX_STATUS and STATUS= say LOST, not the "
      "last frame's status (the state is stale), ms",
      100, 600000);
    v("reopen_interval", reopen_interval_s, "retry period for a camera that is absent or busy at start, s", 0.05,
      600.0);
    v("camera_width", camera_width, "openni: requested video mode width, pixels", 160, 4096);
    v("camera_height", camera_height, "openni: requested video mode height, pixels", 120, 4096);
    v("camera_fps", camera_fps, "openni: requested frame rate, Hz", 1, 120);
    v("camera_info", camera_info,
      "openni, oni:, freenect: ROS camera_info YAML of the colour stream (intrinsics), of its image size; empty: "
      "openni/oni: from the field of view, freenect from the device's registration data");
    v("log_level", log_level, "error, warning, info or debug");
    v("record_dir", record_dir,
      "record every published message (state, cloud, status, frames if publish_frames) to DIR/ropetrack-<UTC "
      "time>.lcmlog; an absolute path of an existing directory; empty: off");
    v("record_max_mb", record_max_mb, "start a new recording file before one would exceed this size, MB", 1, 1048576);
    v("record_queue_mb", record_queue_mb,
      "recording: messages waiting for the disk beyond this are dropped and counted, MB", 1, 4096);
    v("grippers", grippers,
      "subscribe to the robot's gripper states on PREFIX_GRIPPERS (opens an LCM receive socket); a tum: folder's "
      "grippers.txt is read either way",
      false, true);
    v("robot_frame", robot_frame,
      "frame_name of the gripper messages (PREFIX_GRIPPERS) that camera_from_robot maps into the camera frame; empty: "
      "only camera_optical messages are used");
    v("camera_from_robot", camera_from_robot,
      "the hand-eye calibration: \"tx ty tz qx qy qz qw\" (m) or 16 numbers of a row-major 4x4 matrix taking "
      "robot_frame points to the camera optical frame");
    v("gripper_max_age_ms", gripper_max_age_ms,
      "a gripper state farther than this from a frame's capture time is not used for it (absent), ms", 1, 10000);
  }

  /// Range checks plus: a non-empty source, a channel prefix of [A-Za-z0-9_], a known log level,
  /// a record_dir (if set) that is an absolute path of an existing directory.
  /// robot_frame and camera_from_robot go together; camera_from_robot parses (parse_rigid_transform).
  bool check_fields(std::string* error) const;
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// "tx ty tz qx qy qz qw" or 16 numbers of a row-major 4x4 rigid matrix (rotation orthonormal to
/// 1e-3, last row 0 0 0 1); false with `error` saying what is wrong.
bool parse_rigid_transform(const std::string& text, Eigen::Isometry3d& out, std::string* error);

}  // namespace ropetrack::config
