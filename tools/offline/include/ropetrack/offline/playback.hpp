#pragma once
// Offline playback: any source through the tracker, as fast as possible (or paced), writing an LCM
// log of the daemon's channels and/or a text track. Deterministic: the log's event times are the
// frames' utimes and the latency fields are zero, so two runs give identical files.
#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"

namespace ropetrack::offline {

struct PlaybackOptions {
  std::string out_log;  ///< LCM log of PREFIX_ROPE_STATE and PREFIX_CLOUD
  std::string out_track;  ///< text track of the rope state
  std::string channel_prefix = "ROPETRACK";
  std::string frame_name = "camera_optical";
  bool progress = false;  ///< a progress line on stderr
  int max_frames = 0;  ///< 0 = all
  int event_warnings = 10;  ///< source events (a skipped file, ...) printed to stderr, one line each; then counted only
  driver::SourceOptions source;
};

struct PlaybackSummary {
  int frames = 0;
  std::array<int, 5> status_counts{};  ///< indexed by tracker::TrackingStatus
  std::map<std::string, std::vector<double>> stage_ms;
  std::vector<std::string> stage_order;
  int64_t states_written = 0;  ///< rope states written to --out-log / --out-track
  int interrupted = 0;  ///< the signal that stopped the run (outputs kept), or 0
  /// lcmlog: sources: jumps in the frames' sequence numbers (frames lost before the log was
  /// written, e.g. by lcm-logger over multicast). The first gap: after `first_gap_after` came
  /// `first_gap_next`.
  int64_t sequence_gaps = 0;
  int64_t sequence_missing = 0;  ///< frames missing in all gaps (forward jumps only)
  int64_t first_gap_after = 0;
  int64_t first_gap_next = 0;
  int64_t source_events = 0;  ///< events the source reported (skipped files, size changes, ...)
  /// The events counted by what happened (SourceEvent::what), in the order first seen.
  std::vector<std::pair<std::string, int64_t>> event_counts;
  tracker::TrackCounters tracker_counters;  ///< of the last result
  /// The last colour hint (no rope colour in view), until a state follows it.
  std::optional<tracker::ColourHint> colour_hint;
  perception::SegmentationOptions segmentation;  ///< the run's, which the hint's text names

  /// Counts one tracker result: its status and every stage's time.
  void add(const tracker::TrackResult& result);
};

using ResultCallback = std::function<void(const RgbdFrame&, const tracker::TrackResult&)>;

/// Throws SourceError / std::runtime_error (naming the path) at the edges; refuses (before opening
/// anything) an output that is an input or the other output (output_files.hpp). The outputs are
/// written to temporaries and renamed into place at the end; at an interrupt (interrupt_signal(),
/// polled once per frame) the run stops after the current frame, keeps what it wrote and sets
/// `interrupted`.
PlaybackSummary run_playback(const std::string& source_uri, const tracker::TrackerConfig& config,
                             const PlaybackOptions& options, const ResultCallback& on_result = {});

/// The summary as printed by `ropetrack play` (frames, statuses, source events, per-stage median / p99).
std::string format_summary(const PlaybackSummary& summary);
/// Why a run tracked no frame, for `frames: 0` ("every pair was skipped: 2 x depth image is 8-bit
/// ...", or "the source gave no frame").
std::string no_frames_reason(const PlaybackSummary& summary);

/// The progress line (without the leading carriage return): "URI: done/total frames (P %), R fps,
/// ETA m:ss, STATUS" when the total is known (> 0), else "URI: done frames, R fps, STATUS".
std::string format_progress(const std::string& source_uri, int64_t done, int64_t total, double elapsed_s,
                            const std::string& status);

/// One warning line about the gaps in the frame sequence numbers, or "" when there were none.
std::string format_sequence_gaps(const std::string& source_uri, const PlaybackSummary& summary);

}  // namespace ropetrack::offline
