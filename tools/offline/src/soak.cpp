#include "ropetrack/offline/soak.hpp"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"

namespace ropetrack::offline {

int64_t resident_set_kb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoll(line.substr(6));  // "VmRSS:  12345 kB"
  }
  return -1;
}

MemorySample sample_memory(int64_t frame) {
  MemorySample s;
  s.frame = frame;
  s.rss_kb = resident_set_kb();
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  const struct mallinfo2 info = mallinfo2();
  // Bytes handed out by malloc: in arenas plus in separate mmaps (OpenCV's image buffers).
  s.heap_in_use_bytes = static_cast<int64_t>(info.uordblks + info.hblkhd);
#endif
  return s;
}

namespace {

/// Which scene frame the soak's frame k shows.
class FramePlan {
 public:
  FramePlan(const SoakOptions& o) {
    synthetic::SceneOptions scene_options;
    scene_options.width = o.width;
    scene_options.height = o.height;
    const std::vector<std::string> names =
        o.scene.empty() ? synthetic::Scene::names() : std::vector<std::string>{o.scene};
    for (const auto& name : names) scenes_.push_back(synthetic::Scene::make(name, scene_options));
    for (const auto& s : scenes_) cycle_ += s.frame_count();
    ping_pong_ = !o.scene.empty();
  }

  synthetic::SceneFrame render(int64_t k) const {
    if (ping_pong_) return scenes_[0].render(ping_pong_index(k));
    int64_t position = k % cycle_;
    for (const auto& s : scenes_) {
      if (position < s.frame_count()) return s.render(static_cast<int>(position));
      position -= s.frame_count();
    }
    throw std::logic_error("soak: frame plan out of range");
  }

 private:
  // Frames 0..n-1 once, then back to the first rope-present frame and forward again, so that
  // consecutive frames are always neighbours in the scene's script.
  int ping_pong_index(int64_t k) const {
    const synthetic::Scene& s = scenes_[0];
    const int n = s.frame_count();
    if (k < n) return static_cast<int>(k);
    const int first = std::min(s.background_frames(), n - 1);
    const int span = n - 1 - first;
    if (span <= 0) return n - 1;
    const int64_t p = (k - n) % (2 * span);
    return static_cast<int>(p < span ? n - 2 - p : first + (p - span) + 1);
  }

  std::vector<synthetic::Scene> scenes_;
  int64_t cycle_ = 0;
  bool ping_pong_ = false;
};

}  // namespace

SoakResult run_soak(const SoakOptions& o, const tracker::TrackerConfig& config,
                    const std::function<void(const MemorySample&)>& on_sample) {
  if (o.frames <= 0 || o.sample_every <= 0 || o.warmup < 0)
    throw std::invalid_argument("soak: frames and sample-every must be positive, warm-up not negative");
  if (o.warmup >= o.frames)
    throw std::invalid_argument("soak: the warm-up (" + std::to_string(o.warmup) +
                                " frames) must be shorter than the run (" + std::to_string(o.frames) + ")");
  const FramePlan plan(o);
  tracker::Tracker tracker(config);
  SoakResult result;
  bool have_baseline = false;
  const auto take_sample = [&](int64_t frame) {
    const MemorySample s = sample_memory(frame);
    result.samples.push_back(s);
    if (!have_baseline && frame >= o.warmup) {
      result.baseline = s;
      have_baseline = true;
    } else if (have_baseline) {
      result.max_rss_growth_kb = std::max(result.max_rss_growth_kb, s.rss_kb - result.baseline.rss_kb);
      result.max_heap_growth_bytes =
          std::max(result.max_heap_growth_bytes, s.heap_in_use_bytes - result.baseline.heap_in_use_bytes);
    }
    if (on_sample) on_sample(s);
  };
  take_sample(0);
  // Timestamps and sequence numbers keep increasing across scene boundaries and turns, as from a
  // camera that never stops (the simulation steps by the utime difference).
  constexpr double kFps = 30.0;
  for (int64_t k = 0; k < o.frames; ++k) {
    synthetic::SceneFrame sf = plan.render(k);
    sf.frame.utime = 1'000'000'000LL + std::llround(static_cast<double>(k) * 1e6 / kFps);
    sf.frame.sequence = k;
    const tracker::TrackResult r = tracker.step(sf.frame);
    ++result.status_counts[static_cast<size_t>(r.status)];
    const int64_t done = k + 1;
    if (done % o.sample_every == 0 || done == o.warmup || done == o.frames) take_sample(done);
  }
  result.frames = o.frames;
  result.end = result.samples.back();
  return result;
}

}  // namespace ropetrack::offline
