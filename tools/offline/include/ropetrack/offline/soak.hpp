#pragma once
// Soak run: synthetic frames through one Tracker for many frames, resident memory sampled, to show
// that the tracker loop does not grow (the criterion: growth < 1 MB after warm-up over >= 100,000 frames).
// Used by `ropetrack soak` and by tests/reliability/soak.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ropetrack/estimator/tracker/tracker_config.hpp"

namespace ropetrack::offline {

struct SoakOptions {
  /// Empty: every synthetic scene in turn, each from its frame 0 (its empty-table frames are the
  /// rope taken away: the tracker loses it and re-initialises). A scene name: that scene once
  /// from frame 0, then its rope-present frames back and forth (ping-pong), so the rope's motion
  /// stays continuous and the tracker never sees a jump.
  std::string scene;
  int64_t frames = 100000;  ///< frames through tracker::Tracker::step
  int64_t sample_every = 1000;  ///< resident memory sampled every this many frames (and at the end)
  int64_t warmup = 3000;  ///< growth is measured from the first sample at or after this frame
  int width = 640;  ///< synthetic image size, pixels
  int height = 480;
};

/// Process memory at one moment.
struct MemorySample {
  int64_t frame = 0;  ///< frames stepped so far
  int64_t rss_kb = 0;  ///< VmRSS of /proc/self/status, kB (1024 bytes)
  int64_t heap_in_use_bytes = 0;  ///< glibc mallinfo2: uordblks + hblkhd (0 when unavailable, e.g. under ASan)
};

struct SoakResult {
  int64_t frames = 0;
  std::array<int64_t, 5> status_counts{};  ///< indexed by tracker::TrackingStatus
  std::vector<MemorySample> samples;
  MemorySample baseline;  ///< the first sample at or after the warm-up
  MemorySample end;  ///< the last sample (after the last frame)
  int64_t max_rss_growth_kb = 0;  ///< max over samples after the baseline of rss - baseline rss
  int64_t max_heap_growth_bytes = 0;  ///< the same for the heap in use
};

/// VmRSS of this process in kB; -1 if /proc/self/status cannot be read.
int64_t resident_set_kb();
MemorySample sample_memory(int64_t frame);

/// Runs the soak. `on_sample` (optional) is called with every sample as it is taken. Throws
/// std::invalid_argument for bad options (unknown scene, non-positive counts).
SoakResult run_soak(const SoakOptions& options, const tracker::TrackerConfig& config,
                    const std::function<void(const MemorySample&)>& on_sample = {});

}  // namespace ropetrack::offline
