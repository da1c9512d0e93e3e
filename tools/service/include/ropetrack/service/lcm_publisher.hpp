#pragma once
// The status message (tracker_status_t) of ropetrackd, and a publisher that owns its own thread so that
// the network (or a slow disk under file://) never blocks or crashes tracking.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/tracker/track_result.hpp"
#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/point_cloud_t.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/tracker_status_t.hpp"

namespace lcm {
class LCM;
}

namespace ropetrack::service {

struct StageStats {
  std::string name;
  double median_ms = 0;
  double p99_ms = 0;
};

/// What ropetrackd reports on PREFIX_STATUS.
struct StatusSnapshot {
  int64_t utime = 0;  ///< host clock, µs
  std::string source_uri;
  driver::DeviceState device = driver::DeviceState::kStarting;
  /// The last frame's status, or LOST when it is stale (`stale`).
  tracker::TrackingStatus tracking = tracker::TrackingStatus::kCapturingBackground;
  /// The camera is lost or reconnecting, or no frame was tracked for daemon.stale_after_ms: the
  /// last frame's status no longer describes the rope.
  bool stale = false;
  double since_last_frame_s = 0;  ///< since the last tracked frame (0 before the first)
  double frame_rate_hz = 0;
  int64_t frames_received = 0;
  int64_t frames_tracked = 0;
  int64_t frames_dropped = 0;  ///< capture queue (tracker behind)
  int64_t publish_failures = 0;  ///< lcm publish errors + results dropped by the publish queue
  std::vector<StageStats> stages;
  perception::TablePlane table;
  tracker::TrackCounters tracker_counters;  ///< of the last tracked frame
  tracker::EndSlide end_slide;  ///< the last tracked frame's end anchoring
  int grippers_seen = 0;  ///< PREFIX_GRIPPERS (GripperInput)
  int64_t gripper_messages = 0;
  int64_t gripper_messages_dropped = 0;
  /// The last tracked frame's colour hint (no rope colour in view), when not stale.
  std::optional<tracker::ColourHint> colour_hint;
};

/// µs since the Unix epoch on the clock live frames are stamped with (host_clock_us: monotonic,
/// labelled once with the wall clock), so that every time ropetrack publishes (frame utime,
/// publish_utime, status utime, log events) is on one clock a wall-clock step does not move.
int64_t host_utime();

ropetrack::tracker_status_t make_status_msg(const StatusSnapshot& status);

/// The LCM provider URL ropetrackd uses: `configured` if not empty, else $LCM_DEFAULT_URL if set,
/// else kDefaultLcmUrl.
std::string resolve_lcm_url(const std::string& configured);

/// Receives every message the publisher makes, encoded, with its encoding time (host clock, µs),
/// before LCM sends it, and also results dropped because the LCM thread was behind (a recording
/// must not depend on the network: LCM failing, or its send blocking on a full socket buffer).
/// Called in order, from the publishing thread or from enqueue()'s caller, with the publisher's
/// lock held; must not block (Recorder::enqueue).
using PublishTap = std::function<void(const std::string& channel, int64_t utime, std::vector<uint8_t> data)>;

class LcmPublisher {
 public:
  struct Options {
    std::string url;  ///< passed to lcm::LCM as is (resolve it first)
    wire::ChannelNames channels = wire::ChannelNames::with_prefix("ROPETRACK");
    std::string frame_name = "camera_optical";
    bool publish_cloud = true;
    bool publish_frames = false;
    wire::FrameEncoding frame_encoding;  ///< how PREFIX_FRAME's images are written (raw by default)
    size_t queue_depth = 8;
    PublishTap tap;  ///< optional (ropetrackd's recording)
    /// Messages received on the same LCM (the robot's grippers): each channel's handler gets the
    /// bytes, from a receiving thread of its own. None, or a file:// URL (a log being written is
    /// not read): no receiving thread.
    struct Subscription {
      std::string channel;
      std::function<void(const void* data, size_t size)> handler;
    };
    std::vector<Subscription> subscriptions;
    /// Makes the LCM instance (a test gives a memq:// one it publishes on too); null: lcm::LCM(url).
    std::function<std::unique_ptr<lcm::LCM>(const std::string& url)> make_lcm;
  };
  struct Counters {
    int64_t results_published = 0;
    int64_t frames_published = 0;
    int64_t status_published = 0;
    int64_t queue_drops = 0;  ///< results dropped because the LCM thread was behind
    int64_t publish_failures = 0;  ///< lcm publish calls that returned an error
  };

  /// Throws std::runtime_error naming the URL if LCM cannot be initialised with it.
  explicit LcmPublisher(const Options& options);
  ~LcmPublisher();
  LcmPublisher(const LcmPublisher&) = delete;
  LcmPublisher& operator=(const LcmPublisher&) = delete;

  /// Queues a result (and its frame when publish_frames; RgbdFrame's images are shared, not
  /// copied). `received` is when the source delivered the frame: latency = publish − received.
  /// Live sources (`lossless` false): never waits, a full queue drops its oldest result (counted).
  /// Recordings (`lossless` true): waits for room, so an offline run publishes every result.
  void enqueue(tracker::TrackResult result, const RgbdFrame* frame, std::chrono::steady_clock::time_point received,
               bool lossless = false);
  /// Queues a status message (published before waiting results; at most 16 wait, oldest dropped).
  void enqueue_status(StatusSnapshot status);
  /// Publishes what is still queued (for at most `drain_timeout`), stops the thread and closes
  /// the LCM provider (a file:// log is then complete on disk).
  void stop(std::chrono::milliseconds drain_timeout = std::chrono::milliseconds(500));

  Counters counters() const;
  /// Capture-to-publish latencies (ms) of the rope states published since the last call.
  std::vector<double> take_latencies_ms();

 private:
  struct Item {
    tracker::TrackResult result;
    std::optional<RgbdFrame> frame;
    std::chrono::steady_clock::time_point received;
  };
  struct Encoded {
    std::string channel;
    std::vector<uint8_t> bytes;
  };
  void run();
  void receive_loop();
  /// Encode a message and hand the bytes to the tap (call with mutex_ held: taps stay in order).
  template <class Msg>
  Encoded encode_message(const std::string& channel, const Msg& msg);
  /// A result's messages (frame, cloud, rope state), encoded and tapped (mutex_ held).
  std::vector<Encoded> encode_item(const Item& item);
  /// Publishes encoded messages through LCM (without the lock: a full socket buffer blocks here),
  /// counts and logs failures; a result's latency is from `received` to its state's send.
  void send(const std::vector<Encoded>& messages, int64_t sequence, bool is_status,
            std::chrono::steady_clock::time_point received);

  Options options_;
  std::unique_ptr<lcm::LCM> lcm_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable room_;
  std::deque<Item> items_;
  std::deque<StatusSnapshot> statuses_;
  bool stopping_ = false;
  std::chrono::steady_clock::time_point drain_deadline_;
  Counters counters_;
  std::vector<double> latencies_ms_;
  std::thread thread_;
  std::atomic<bool> stop_receiving_{false};
  std::thread receive_thread_;
};

}  // namespace ropetrack::service
