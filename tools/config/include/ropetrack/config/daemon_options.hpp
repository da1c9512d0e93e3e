#pragma once
// The `daemon:` section of the config file: what ropetrackd reads from, where it publishes, and
// how it queues. Visit protocol of ropetrack/estimator/params.hpp (one loader, one range check).
#include <string>

#include "ropetrack/estimator/params.hpp"

namespace ropetrack::tools {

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
  bool publish_cloud = true;
  double status_period_s = 1.0;
  int queue_depth = 2;
  int publish_queue_depth = 8;
  bool realtime = false;
  int read_timeout_ms = 1000;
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

  template <class V>
  void visit(V& v) {
    v("source", source, "frame source URI: openni[:URI-or-serial], freenect[:INDEX-or-SERIAL], oni:PATH, lcmlog:PATH, tum:DIR, synthetic:SCENE");
    v("lcm_url", lcm_url, "LCM provider URL; empty: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0 (host only)");
    v("channel_prefix", channel_prefix, "channel prefix, one per camera: PREFIX_ROPE_STATE, PREFIX_CLOUD, PREFIX_STATUS, PREFIX_FRAME");
    v("frame_name", frame_name, "frame_name written into rope_state_t and point_cloud_t");
    v("publish_frames", publish_frames, "publish every raw frame on PREFIX_FRAME (for lcm-logger recordings; ~1.5 MB/frame)", false, true);
    v("publish_cloud", publish_cloud, "publish the recovered cloud on PREFIX_CLOUD every frame", false, true);
    v("status_period", status_period_s, "period of PREFIX_STATUS and of the systemd STATUS= line, s", 0.05, 60.0);
    v("queue_depth", queue_depth, "frames buffered between capture and tracking (live sources drop the oldest)", 1, 2);
    v("publish_queue_depth", publish_queue_depth, "results buffered for the LCM thread (drops the oldest when full)", 1, 1000);
    v("realtime", realtime, "offline sources: pace frames by their timestamps instead of as fast as possible", false, true);
    v("read_timeout_ms", read_timeout_ms, "live sources: a read without a frame for this long counts as a timeout, ms", 50, 60000);
    v("reopen_interval", reopen_interval_s, "retry period for a camera that is absent or busy at start, s", 0.05, 600.0);
    v("camera_width", camera_width, "openni: requested video mode width, pixels", 160, 4096);
    v("camera_height", camera_height, "openni: requested video mode height, pixels", 120, 4096);
    v("camera_fps", camera_fps, "openni: requested frame rate, Hz", 1, 120);
    v("camera_info", camera_info, "openni, oni:, freenect: ROS camera_info YAML of the colour stream (intrinsics), of its image size; empty: openni/oni: from the field of view, freenect from the device's registration data");
    v("log_level", log_level, "error, warning, info or debug");
    v("record_dir", record_dir, "record every published message (state, cloud, status, frames if publish_frames) to DIR/ropetrack-<UTC time>.lcmlog; an absolute path of an existing directory; empty: off");
    v("record_max_mb", record_max_mb, "start a new recording file before one would exceed this size, MB", 1, 1048576);
    v("record_queue_mb", record_queue_mb, "recording: messages waiting for the disk beyond this are dropped and counted, MB", 1, 4096);
  }

  /// Range checks plus: a non-empty source, a channel prefix of [A-Za-z0-9_], a known log level,
  /// a record_dir (if set) that is an absolute path of an existing directory.
  bool check_fields(std::string* error) const;
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

}  // namespace ropetrack::tools
