#pragma once
// `ropetrack view --live`: the overlay of a running daemon's messages. LiveRenderer keeps the last
// decoded message of each channel and draws the overlay when a rope state arrives (the daemon
// publishes a frame's PREFIX_FRAME and PREFIX_CLOUD before its PREFIX_ROPE_STATE). LiveSubscriber
// feeds it from an lcm::LCM. A malformed message is counted and skipped.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <chrono>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/offline/mask_view.hpp"
#include "ropetrack/offline/overlay.hpp"
#include "ropetrack/point_cloud_t.hpp"
#include "ropetrack/wire/codec.hpp"

namespace ropetrack::offline {

/// The overlay input of a decoded rope state (nodes, visibility, status name).
void set_overlay_state(const wire::RopeStateValues& state, OverlayInput& in);
/// The overlay cloud of a decoded point_cloud_t (observed / recovered per point).
void set_overlay_cloud(const ropetrack::point_cloud_t& msg, OverlayInput& in);

class LiveRenderer {
 public:
  struct Counters {
    int64_t states = 0, clouds = 0, statuses = 0, frames = 0, malformed = 0, grippers = 0;
  };
  /// Each takes an LCM message body; false (counted in `malformed`, `last_error` says why) when
  /// it does not decode. on_rope_state returns true when it decoded, and a new image is due.
  bool on_rope_state(const void* data, size_t size);
  bool on_cloud(const void* data, size_t size);
  bool on_status(const void* data, size_t size);
  bool on_frame(const void* data, size_t size);
  /// PREFIX_GRIPPERS: the last message's grippers are drawn (camera_optical only: the view has no
  /// hand-eye calibration; others are counted as malformed for it).
  bool on_grippers(const void* data, size_t size);
  /// `view --live --mask`: every camera frame also goes through a MaskView of `options` (the
  /// viewer's own background model, from the first frames it receives), and render() puts its
  /// HSV mask and foreground panels beside the overlay.
  void draw_masks(const perception::PerceptionOptions& options);

  /// The overlay of the last rope state over the camera frame of the same utime (within
  /// kFrameMatchUs), or over a dark canvas of the camera's size (the last frame's intrinsics, else
  /// 640x480) when none was received; the status line says when frames come but none matches.
  /// `stale_s` > 0: no rope state came for that long, said in the image.
  cv::Mat render(double stale_s = 0) const;
  /// How far a frame's utime may be from a state's to be its image, µs (the daemon stamps both
  /// with the capture time, so they are equal).
  static constexpr int64_t kFrameMatchUs = 1000;
  /// Frames kept to match states against (the daemon publishes each frame before its state).
  static constexpr size_t kFramesKept = 8;
  const Counters& counters() const { return counters_; }
  const std::string& last_error() const { return last_error_; }

 private:
  bool malformed(const std::string& error);
  OverlayInput in_;
  int64_t cloud_utime_ = -1;  // utime of the cloud in in_
  int64_t state_utime_ = -1;  // utime of the state in in_
  std::deque<RgbdFrame> frames_;  // the last kFramesKept frames, oldest first
  std::unique_ptr<MaskView> mask_view_;  // with draw_masks()
  std::deque<cv::Mat> mask_panels_;  // the mask panels of frames_, one each
  std::vector<GripperState> grippers_;  // of the last gripper message
  CameraIntrinsics intrinsics_;  // of the last frame (default 640x480 until one arrives)
  std::string device_;  // from the last status message, e.g. "STREAMING 29.9 Hz"
  Counters counters_;
  std::string last_error_;
};

/// JPEG bytes of an image (cv::imencode); throws if OpenCV cannot encode it.
std::vector<uint8_t> encode_jpeg(const cv::Mat& bgr, int quality = 80);

/// Subscribes a LiveRenderer to PREFIX_ROPE_STATE, PREFIX_CLOUD, PREFIX_STATUS and PREFIX_FRAME.
class LiveSubscriber {
 public:
  /// `masks`: draw the mask panels too (LiveRenderer::draw_masks).
  LiveSubscriber(lcm::LCM& lcm, const std::string& prefix, const perception::PerceptionOptions* masks = nullptr);
  ~LiveSubscriber();
  LiveSubscriber(const LiveSubscriber&) = delete;
  LiveSubscriber& operator=(const LiveSubscriber&) = delete;
  /// Handles the messages that arrive within `timeout_ms` and those queued after them, up to the
  /// next rope state; the new overlay when one arrived, else nothing, except once a second after
  /// kStaleAfterS without a state: the last overlay marked stale. Throws when LCM fails.
  static constexpr double kStaleAfterS = 1.0;
  std::optional<cv::Mat> poll(int timeout_ms);
  const LiveRenderer& renderer() const { return renderer_; }

 private:
  struct Handler;
  lcm::LCM& lcm_;
  LiveRenderer renderer_;
  std::unique_ptr<Handler> handler_;
  std::vector<lcm::Subscription*> subscriptions_;
  bool new_state_ = false;
  std::chrono::steady_clock::time_point last_state_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_stale_render_{};
};

}  // namespace ropetrack::offline
