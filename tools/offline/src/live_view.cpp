#include "ropetrack/offline/live_view.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/tracker_status_t.hpp"

namespace ropetrack::offline {

void set_overlay_state(const wire::RopeStateValues& s, OverlayInput& in) {
  in.nodes = s.nodes;
  in.node_visible.assign(s.visible.begin(), s.visible.end());
  in.status = to_string(s.status);
}

void set_overlay_cloud(const ropetrack::point_cloud_t& c, OverlayInput& in) {
  in.cloud.points.resize(c.num_points, 3);
  in.cloud.recovered.resize(static_cast<size_t>(c.num_points));
  for (int i = 0; i < c.num_points; ++i) {
    const auto u = static_cast<size_t>(i);
    for (int k = 0; k < 3; ++k) in.cloud.points(i, k) = c.points[u][static_cast<size_t>(k)];
    in.cloud.recovered[u] = c.source[u] == ropetrack::point_cloud_t::SOURCE_RECOVERED;
  }
}

namespace {
const char* device_name(int8_t state) {
  using S = ropetrack::tracker_status_t;
  switch (state) {
    case S::DEVICE_STREAMING: return "streaming";
    case S::DEVICE_LOST: return "camera lost";
    case S::DEVICE_RECONNECTING: return "reconnecting";
    case S::DEVICE_END_OF_STREAM: return "end of stream";
    case S::DEVICE_STARTING: return "starting";
    default: return "device state ?";
  }
}
}  // namespace

bool LiveRenderer::malformed(const std::string& error) {
  ++counters_.malformed;
  last_error_ = error;
  return false;
}

bool LiveRenderer::on_rope_state(const void* data, size_t size) {
  ropetrack::rope_state_t msg;
  wire::RopeStateValues s;
  std::string error;
  if (!wire::safe_decode(data, size, msg, &error) || !wire::from_lcm(msg, s, &error)) return malformed(error);
  ++counters_.states;
  const int64_t cloud_utime = cloud_utime_;
  set_overlay_state(s, in_);
  if (cloud_utime != s.utime) in_.cloud = {};  // the cloud belongs to another frame
  in_.frame = s.sequence;
  state_utime_ = s.utime;
  return true;
}

bool LiveRenderer::on_cloud(const void* data, size_t size) {
  ropetrack::point_cloud_t msg;
  std::string error;
  if (!wire::safe_decode(data, size, msg, &error)) return malformed(error);
  ++counters_.clouds;
  set_overlay_cloud(msg, in_);
  cloud_utime_ = msg.utime;
  return true;
}

bool LiveRenderer::on_status(const void* data, size_t size) {
  ropetrack::tracker_status_t msg;
  std::string error;
  if (!wire::safe_decode(data, size, msg, &error)) return malformed(error);
  ++counters_.statuses;
  char text[96];
  std::snprintf(text, sizeof text, "camera %s, %.1f fps tracked, %lld dropped", device_name(msg.device_state),
                static_cast<double>(msg.frame_rate_hz), static_cast<long long>(msg.frames_dropped));
  device_ = text;
  return true;
}

bool LiveRenderer::on_frame(const void* data, size_t size) {
  RgbdFrame frame;
  std::string error;
  if (!wire::decode_rgbd_frame(data, size, frame, &error)) return malformed(error);
  ++counters_.frames;
  intrinsics_ = frame.intrinsics;
  if (mask_view_) {
    mask_panels_.push_back(mask_view_->draw_masks(frame));
    if (mask_panels_.size() > kFramesKept) mask_panels_.pop_front();
  }
  frames_.push_back(std::move(frame));
  if (frames_.size() > kFramesKept) frames_.pop_front();
  return true;
}

void LiveRenderer::draw_masks(const perception::PerceptionOptions& options) {
  mask_view_ = std::make_unique<MaskView>(options);
  mask_panels_.clear();
  frames_.clear();  // each kept frame has its panels
}

bool LiveRenderer::on_grippers(const void* data, size_t size) {
  ropetrack::gripper_state_t msg;
  std::vector<GripperSample> samples;
  std::string error;
  if (!wire::safe_decode(data, size, msg, &error) || !wire::from_lcm(msg, samples, &error)) return malformed(error);
  if (msg.frame_name != "camera_optical")
    return malformed("gripper_state_t in frame " + printable(msg.frame_name) + ", not camera_optical");
  ++counters_.grippers;
  grippers_.clear();
  for (const GripperSample& s : samples) grippers_.push_back(s.state);
  return true;
}

cv::Mat LiveRenderer::render(double stale_s) const {
  RgbdFrame canvas;
  // A state is drawn over its own frame, never over whichever came last (a daemon that publishes
  // frames slower than states would put most overlays on an old image).
  const RgbdFrame* match = nullptr;
  size_t match_index = 0;  // in frames_ (a deque: not contiguous, so kept, not computed)
  for (size_t i = 0; i < frames_.size(); ++i) {
    const RgbdFrame& f = frames_[i];
    const int64_t off = std::abs(f.utime - state_utime_);
    if (state_utime_ >= 0 && off <= kFrameMatchUs && (!match || off < std::abs(match->utime - state_utime_))) {
      match = &f;
      match_index = i;
    }
  }
  if (match) {
    canvas = *match;  // shares the images
  } else {
    canvas.intrinsics = intrinsics_;
    canvas.bgr = cv::Mat(intrinsics_.height, intrinsics_.width, CV_8UC3, cv::Scalar(40, 40, 40));
  }
  canvas.grippers = grippers_;
  const RgbdFrame* frame = &canvas;
  OverlayInput in = in_;
  if (counters_.states == 0) in.status = "waiting for a rope state";
  if (!device_.empty()) in.status += " (" + device_ + ")";
  if (!match && !frames_.empty() && counters_.states > 0) in.status += ", no camera image for this state";
  if (stale_s > 0) {
    char text[64];
    std::snprintf(text, sizeof text, ", STALE: no rope state for %.1f s", stale_s);
    in.status += text;
  }
  if (counters_.malformed > 0) in.status += ", " + std::to_string(counters_.malformed) + " malformed";
  cv::Mat overlay = draw_overlay(*frame, in);
  if (!mask_view_) return overlay;
  // The mask panels of the state's own frame beside it; a note where there is none.
  cv::Mat panels;
  if (match) {
    panels = mask_panels_[match_index];
  } else if (frames_.empty()) {
    panels = MaskView::note_panels(cv::Size(intrinsics_.width, intrinsics_.height), "no camera frame received",
                                   "the masks need PREFIX_FRAME: daemon.publish_frames: true");
  } else {
    panels =
        MaskView::note_panels(cv::Size(intrinsics_.width, intrinsics_.height), "no camera frame of this state's time");
  }
  // The overlay may be taller than its frame (a wrapped status line): pad the panels to it.
  if (panels.rows < overlay.rows)
    cv::copyMakeBorder(panels, panels, 0, overlay.rows - panels.rows, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  if (overlay.rows < panels.rows)
    cv::copyMakeBorder(overlay, overlay, 0, panels.rows - overlay.rows, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  cv::Mat out;
  cv::hconcat(overlay, panels, out);
  return out;
}

std::vector<uint8_t> encode_jpeg(const cv::Mat& bgr, int quality) {
  std::vector<uint8_t> jpeg;
  if (!cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw std::runtime_error("OpenCV cannot encode a JPEG");
  }
  return jpeg;
}

// Static functions with a context, not LCM's member-function subscribe: with LCM 1.3.1 that
// template's callback fails UBSan's vptr check on every message (a minimal program with memq://
// reproduces it), while subscribeFunction is clean.
struct LiveSubscriber::Handler {
  LiveSubscriber* self;
  static void state(const lcm::ReceiveBuffer* b, const std::string&, Handler* h) {
    if (h->self->renderer_.on_rope_state(b->data, b->data_size)) h->self->new_state_ = true;
  }
  static void cloud(const lcm::ReceiveBuffer* b, const std::string&, Handler* h) {
    h->self->renderer_.on_cloud(b->data, b->data_size);
  }
  static void status(const lcm::ReceiveBuffer* b, const std::string&, Handler* h) {
    h->self->renderer_.on_status(b->data, b->data_size);
  }
  static void frame(const lcm::ReceiveBuffer* b, const std::string&, Handler* h) {
    h->self->renderer_.on_frame(b->data, b->data_size);
  }
  static void grippers(const lcm::ReceiveBuffer* b, const std::string&, Handler* h) {
    h->self->renderer_.on_grippers(b->data, b->data_size);
  }
};

LiveSubscriber::LiveSubscriber(lcm::LCM& lcm, const std::string& prefix, const perception::PerceptionOptions* masks)
    : lcm_(lcm), handler_(std::make_unique<Handler>(Handler{this})) {
  if (!lcm_.good()) throw std::runtime_error("LCM is not usable (bad --lcm-url?)");
  if (masks) renderer_.draw_masks(*masks);
  const auto ch = wire::ChannelNames::with_prefix(prefix);
  Handler* h = handler_.get();
  subscriptions_ = {
      lcm_.subscribeFunction(ch.rope_state, &Handler::state, h), lcm_.subscribeFunction(ch.cloud, &Handler::cloud, h),
      lcm_.subscribeFunction(ch.status, &Handler::status, h), lcm_.subscribeFunction(ch.frame, &Handler::frame, h),
      lcm_.subscribeFunction(ch.grippers, &Handler::grippers, h)};
  for (lcm::Subscription* s : subscriptions_) {
    if (!s) throw std::runtime_error("cannot subscribe to the " + prefix + "_* channels");
  }
}

LiveSubscriber::~LiveSubscriber() {
  for (lcm::Subscription* s : subscriptions_) lcm_.unsubscribe(s);
}

std::optional<cv::Mat> LiveSubscriber::poll(int timeout_ms) {
  new_state_ = false;
  int handled = lcm_.handleTimeout(timeout_ms);
  // Then what is already queued, up to the next rope state (bounded, so that a fast bus cannot
  // keep it here): each state is drawn once, with the frame and cloud sent before it.
  for (int i = 0; handled > 0 && !new_state_ && i < 64; ++i) handled = lcm_.handleTimeout(0);
  const auto now = std::chrono::steady_clock::now();
  if (new_state_) {
    last_state_ = now;
    return renderer_.render();  // a failure, if any, comes again on the next call
  }
  if (handled < 0) throw std::runtime_error("LCM stopped receiving (the provider failed, or a file:// log ended)");
  // Nothing new: a viewer must not keep showing the last state as if it were now.
  const double quiet_s = std::chrono::duration<double>(now - last_state_).count();
  if (quiet_s >= kStaleAfterS && now - last_stale_render_ >= std::chrono::seconds(1)) {
    last_stale_render_ = now;
    return renderer_.render(quiet_s);
  }
  return std::nullopt;
}

}  // namespace ropetrack::offline
