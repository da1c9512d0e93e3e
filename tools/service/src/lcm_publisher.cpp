#include "ropetrack/service/lcm_publisher.hpp"

#include "ropetrack/driver/device_clock.hpp"

#include <pthread.h>
#include <sys/stat.h>
#include <time.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

#include "ropetrack/wire/codec.hpp"
#include "ropetrack/config/daemon_options.hpp"
#include "ropetrack/service/logging.hpp"

namespace ropetrack::service {
using ropetrack::config::kDefaultLcmUrl;
using ropetrack::config::LogLevel;
using ropetrack::driver::host_clock_us;

namespace {

// Per-frame publish failures must not flood the journal.
RateLimitedLog g_publish_log(std::chrono::seconds(10));

}  // namespace

int64_t host_utime() { return host_clock_us(); }

ropetrack::tracker_status_t make_status_msg(const StatusSnapshot& status) {
  ropetrack::tracker_status_t msg;
  msg.utime = status.utime;
  msg.source_uri = status.source_uri;
  msg.device_state = static_cast<int8_t>(status.device);
  msg.tracking_status = static_cast<int8_t>(status.tracking);
  msg.frame_rate_hz = static_cast<float>(status.frame_rate_hz);
  msg.frames_received = status.frames_received;
  msg.frames_tracked = status.frames_tracked;
  msg.frames_dropped = status.frames_dropped;
  msg.publish_failures = status.publish_failures;
  msg.num_stages = static_cast<int32_t>(status.stages.size());
  for (const auto& stage : status.stages) {
    msg.stage_names.push_back(stage.name);
    msg.stage_median_ms.push_back(static_cast<float>(stage.median_ms));
    msg.stage_p99_ms.push_back(static_cast<float>(stage.p99_ms));
  }
  msg.table_valid = status.table.valid ? 1 : 0;
  for (int i = 0; i < 4; ++i) msg.table_plane[i] = status.table.valid ? status.table.plane[i] : 0.0;
  const Eigen::Matrix4d transform = status.table.camera_to_world.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) msg.camera_to_world[r][c] = transform(r, c);
  }
  using tracker::TrackEvent;
  const tracker::TrackCounters& counts = status.tracker_counters;
  msg.simulation_restarts = counts.count(TrackEvent::kSimulationRestarted);
  msg.contradictions = counts.count(TrackEvent::kStateContradicted);
  msg.initializations = counts.initializations;
  msg.grippers_seen = status.grippers_seen;
  msg.gripper_messages = status.gripper_messages;
  msg.gripper_messages_dropped = status.gripper_messages_dropped;
  msg.gripper_attachments = counts.count(TrackEvent::kGripperAttached);
  msg.colour_hint = status.colour_hint ? 1 : 0;
  msg.colour_hint_seconds = status.colour_hint ? static_cast<float>(status.colour_hint->seconds) : 0.0f;
  msg.foreground_pixels = status.colour_hint ? status.colour_hint->survey.foreground_pixels : 0;
  msg.rope_colour_pixels = status.colour_hint ? status.colour_hint->survey.rope_colour_pixels : 0;
  msg.num_hue_windows = 0;
  if (status.colour_hint) {
    for (const perception::HueShare& w : status.colour_hint->survey.dominant_hues) {
      msg.hue_window_min.push_back(static_cast<int16_t>(w.hue_min));
      msg.hue_window_max.push_back(static_cast<int16_t>(w.hue_max));
      msg.hue_window_share.push_back(static_cast<float>(w.share));
      msg.proposed_hue_min.push_back(static_cast<int16_t>(w.proposed.hue_min));
      msg.proposed_hue_max.push_back(static_cast<int16_t>(w.proposed.hue_max));
      msg.proposed_saturation_min.push_back(static_cast<int16_t>(w.proposed.saturation_min));
      ++msg.num_hue_windows;
    }
  }
  msg.num_event_kinds = tracker::kNumTrackEvents;
  for (int e = 0; e < tracker::kNumTrackEvents; ++e) {
    msg.event_names.push_back(tracker::event_name(static_cast<TrackEvent>(e)));
    msg.event_counts.push_back(counts.events[static_cast<size_t>(e)]);
  }
  const tracker::EndSlide& end = status.end_slide;
  msg.end_slide_m = static_cast<float>(end.slide);
  msg.end_overhang_first_m = static_cast<float>(end.overhang_first);
  msg.end_overhang_last_m = static_cast<float>(end.overhang_last);
  msg.first_end_seen = end.first_seen ? 1 : 0;
  msg.last_end_seen = end.last_seen ? 1 : 0;
  msg.ends_held = end.held ? 1 : 0;
  return msg;
}

std::string resolve_lcm_url(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (const char* env = std::getenv("LCM_DEFAULT_URL"); env && *env) return env;
  return kDefaultLcmUrl;
}

LcmPublisher::LcmPublisher(const Options& options) : options_(options) {
  // A file:// log that is a FIFO (or a device): LCM's fopen would block until a reader comes,
  // with no message; it is refused by name like every other output.
  if (options_.url.rfind("file://", 0) == 0) {
    const std::string path = options_.url.substr(
        7, options_.url.find('?') == std::string::npos ? std::string::npos : options_.url.find('?') - 7);
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
      throw std::runtime_error("LCM URL '" + options_.url + "': " + path + " is " +
                               (S_ISFIFO(st.st_mode)  ? "a FIFO"
                                : S_ISDIR(st.st_mode) ? "a directory"
                                                      : "not a regular file") +
                               ": refused (a file:// log is a regular file)");
    }
  }
  lcm_ = options_.make_lcm ? options_.make_lcm(options_.url) : std::make_unique<lcm::LCM>(options_.url);
  if (!lcm_ || !lcm_->good()) throw std::runtime_error("LCM URL '" + options_.url + "': cannot initialise LCM with it");
  const bool log_url = options_.url.rfind("file://", 0) == 0;
  if (!options_.subscriptions.empty() && !log_url) {
    for (Options::Subscription& sub : options_.subscriptions) {
      lcm_->subscribeFunction(
          sub.channel,
          +[](const lcm::ReceiveBuffer* buffer, const std::string&, Options::Subscription* target) {
            target->handler(buffer->data, buffer->data_size);
          },
          &sub);
    }
    receive_thread_ = std::thread([this] { run_or_exit_on_oom("the receiving thread", [this] { receive_loop(); }); });
  }
  thread_ = std::thread([this] { run_or_exit_on_oom("the publishing thread", [this] { run(); }); });
}

void LcmPublisher::receive_loop() {
  pthread_setname_np(pthread_self(), "rt-lcm-receive");
  // handleTimeout returns at least every 100 ms, so a stop is seen within that.
  while (!stop_receiving_) {
    if (lcm_->handleTimeout(100) < 0) {
      log_warning("LCM URL '" + options_.url + "': receiving failed; subscribed channels are no longer read");
      return;
    }
  }
}

LcmPublisher::~LcmPublisher() { stop(std::chrono::milliseconds(0)); }

void LcmPublisher::enqueue(tracker::TrackResult result, const RgbdFrame* frame,
                           std::chrono::steady_clock::time_point received, bool lossless) {
  {
    std::unique_lock lock(mutex_);
    if (lossless) room_.wait(lock, [&] { return stopping_ || items_.size() < options_.queue_depth; });
    if (stopping_) return;
    if (items_.size() >= options_.queue_depth) {
      encode_item(items_.front());  // into the recording, though not onto the network
      items_.pop_front();
      ++counters_.queue_drops;
    }
    Item item{std::move(result), std::nullopt, received};
    if (frame && options_.publish_frames) item.frame = *frame;
    items_.push_back(std::move(item));
  }
  wake_.notify_one();
}

void LcmPublisher::enqueue_status(StatusSnapshot status) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    if (statuses_.size() >= 16) {
      encode_message(options_.channels.status, make_status_msg(statuses_.front()));
      statuses_.pop_front();
    }
    statuses_.push_back(std::move(status));
  }
  wake_.notify_one();
}

void LcmPublisher::stop(std::chrono::milliseconds drain_timeout) {
  {
    std::lock_guard lock(mutex_);
    if (!stopping_) {
      stopping_ = true;
      drain_deadline_ = std::chrono::steady_clock::now() + drain_timeout;
    }
  }
  wake_.notify_one();
  room_.notify_all();
  if (thread_.joinable()) thread_.join();
  stop_receiving_ = true;
  if (receive_thread_.joinable()) receive_thread_.join();
  lcm_.reset();  // closes the provider: a file:// log is complete once stop() returns
}

LcmPublisher::Counters LcmPublisher::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

std::vector<double> LcmPublisher::take_latencies_ms() {
  std::lock_guard lock(mutex_);
  std::vector<double> out;
  out.swap(latencies_ms_);
  return out;
}

void LcmPublisher::run() {
  pthread_setname_np(pthread_self(), "rt-publish");
  for (;;) {
    std::vector<Encoded> messages;
    int64_t sequence = -1;
    bool is_status = false;
    std::chrono::steady_clock::time_point received;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !items_.empty() || !statuses_.empty(); });
      if (stopping_ && (std::chrono::steady_clock::now() >= drain_deadline_ || (items_.empty() && statuses_.empty()))) {
        for (const Item& item : items_) encode_item(item);  // recorded, not sent
        counters_.queue_drops += static_cast<int64_t>(items_.size());
        items_.clear();
        room_.notify_all();
        return;
      }
      // Encoded and handed to the tap here, under the lock, as dropped ones are in enqueue(): the
      // recording gets every result once, in order, whether LCM's send then blocks or fails.
      if (!statuses_.empty()) {
        messages.push_back(encode_message(options_.channels.status, make_status_msg(statuses_.front())));
        statuses_.pop_front();
        is_status = true;
      } else {
        sequence = items_.front().result.sequence;
        received = items_.front().received;
        messages = encode_item(items_.front());
        items_.pop_front();
        room_.notify_all();
      }
    }
    send(messages, sequence, is_status, received);
  }
}

template <class Msg>
LcmPublisher::Encoded LcmPublisher::encode_message(const std::string& channel, const Msg& msg) {
  Encoded e{channel, std::vector<uint8_t>(static_cast<size_t>(msg.getEncodedSize()))};
  msg.encode(e.bytes.data(), 0, static_cast<int>(e.bytes.size()));
  if (options_.tap) options_.tap(channel, host_utime(), e.bytes);
  return e;
}

std::vector<LcmPublisher::Encoded> LcmPublisher::encode_item(const Item& item) {
  std::vector<Encoded> out;
  // The frame first: a recording then holds every frame before the state computed from it.
  if (item.frame)
    out.push_back(encode_message(options_.channels.frame, wire::to_lcm(*item.frame, options_.frame_encoding)));
  if (options_.publish_cloud)
    out.push_back(
        encode_message(options_.channels.cloud, wire::make_point_cloud_msg(item.result, options_.frame_name)));
  const double latency_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - item.received).count();
  out.push_back(encode_message(
      options_.channels.rope_state,
      wire::make_rope_state_msg(item.result, options_.frame_name, host_utime(), static_cast<float>(latency_ms))));
  return out;
}

void LcmPublisher::send(const std::vector<Encoded>& messages, int64_t sequence, bool is_status,
                        std::chrono::steady_clock::time_point received) {
  int failures = 0, frames_sent = 0;
  bool state_sent = false;
  double latency_ms = 0;
  std::string error, failed_channel;
  for (const Encoded& m : messages) {
    errno = 0;
    const bool ok = lcm_->publish(m.channel, m.bytes.data(), static_cast<unsigned int>(m.bytes.size())) == 0;
    if (ok) {
      frames_sent += m.channel == options_.channels.frame;
      if (m.channel == options_.channels.rope_state) {
        state_sent = true;  // capture to this send returning (a blocked send counts)
        latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - received).count();
      }
      continue;
    }
    ++failures;
    if (error.empty()) {
      error = errno ? std::strerror(errno) : "error";
      failed_channel = m.channel;
    }
  }
  {
    std::lock_guard lock(mutex_);
    counters_.publish_failures += failures;
    if (is_status) {
      counters_.status_published += failures == 0;
    } else {
      counters_.frames_published += frames_sent;
      if (state_sent) {
        ++counters_.results_published;
        latencies_ms_.push_back(latency_ms);
      }
    }
  }
  if (failures > 0) {
    const std::string what = is_status ? failed_channel : failed_channel + ", frame " + std::to_string(sequence);
    g_publish_log.log(LogLevel::kWarning, "LCM publish failed on " + options_.url + " (" + what + "): " + error +
                                              "; counted, tracking goes on");
  }
}

}  // namespace ropetrack::service
