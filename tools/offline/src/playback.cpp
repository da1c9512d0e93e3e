#include "ropetrack/offline/playback.hpp"

#include "ropetrack/config/colour_hint.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/wire/lcm_log.hpp"
#include "ropetrack/estimator/statistics.hpp"
#include "ropetrack/offline/output_files.hpp"
#include "ropetrack/offline/progress_line.hpp"

namespace ropetrack::offline {
using ropetrack::config::colour_hint_text;
using ropetrack::driver::FrameSource;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceEvent;
using ropetrack::driver::SourceStatus;
using ropetrack::driver::SourceUri;
using ropetrack::formats::utime_to_seconds;
using ropetrack::formats::write_track_line;

namespace {

template <class Msg>
void write_event(wire::LcmLogWriter& log, const std::string& channel, int64_t utime, const Msg& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  std::string error;
  if (!log.write(channel, utime, buf.data(), buf.size(), &error)) throw std::runtime_error(error);
}

// Counts the source's events and prints the first `limit` of them, one line each.
void drain_events(FrameSource& source, const std::string& uri, int limit, PlaybackSummary& summary,
                  ProgressLine& progress) {
  for (SourceEvent& e : source.take_events()) {
    if (summary.source_events <= limit) progress.clear();
    if (summary.source_events < limit) {
      std::fprintf(stderr, "warning: %s: %s\n", uri.c_str(), e.text().c_str());
    } else if (summary.source_events == limit) {
      std::fprintf(stderr, "warning: %s: more source events are counted in the summary, not printed\n", uri.c_str());
    }
    ++summary.source_events;
    auto it = std::find_if(summary.event_counts.begin(), summary.event_counts.end(),
                           [&](const auto& c) { return c.first == e.what; });
    if (it == summary.event_counts.end())
      summary.event_counts.emplace_back(std::move(e.what), 1);
    else
      ++it->second;
  }
}

}  // namespace

PlaybackSummary run_playback(const std::string& source_uri, const tracker::TrackerConfig& config,
                             const PlaybackOptions& options, const ResultCallback& on_result) {
  std::vector<OutputPath> outputs;
  if (!options.out_log.empty()) outputs.push_back({options.out_log, "--out-log"});
  if (!options.out_track.empty()) outputs.push_back({options.out_track, "--out-track"});
  check_outputs(source_inputs(source_uri), outputs);
  auto source = open_source(source_uri, options.source);
  tracker::Tracker tracker(config);
  // Both outputs go to temporaries beside their destinations, renamed into place at the end (also
  // after an interrupt); a failure or a kill leaves the destinations as they were.
  std::unique_ptr<AtomicOutput> log_file, track_file;
  std::unique_ptr<wire::LcmLogWriter> log;
  if (!options.out_log.empty()) {
    log_file = std::make_unique<AtomicOutput>(options.out_log);
    log = log_file->open_log();
  }
  std::ostream* track = nullptr;
  if (!options.out_track.empty()) {
    track_file = std::make_unique<AtomicOutput>(options.out_track);
    track = &track_file->open_text();
    *track << "# ropetrack track: timestamp[s] then x y z per node (camera optical frame, m); source " << source_uri
           << "\n";
  }
  const auto channels = wire::ChannelNames::with_prefix(options.channel_prefix);
  PlaybackSummary summary;
  summary.segmentation = config.perception.segmentation;
  RgbdFrame frame;
  ProgressLine progress(options.progress);
  const bool check_sequence = SourceUri::parse(source_uri).scheme == "lcmlog";
  const auto started = std::chrono::steady_clock::now();
  int64_t total = progress.on() ? source->length() : -1;
  if (options.max_frames > 0 && (total < 0 || total > options.max_frames)) total = options.max_frames;
  bool have_sequence = false;
  int64_t last_sequence = 0;
  std::string last_status;
  while (options.max_frames == 0 || summary.frames < options.max_frames) {
    if ((summary.interrupted = interrupt_signal()) != 0) break;
    const SourceStatus s = source->read(frame);
    drain_events(*source, source_uri, options.event_warnings, summary, progress);
    if (s == SourceStatus::kEndOfStream) break;
    if (s != SourceStatus::kFrame) continue;
    if (check_sequence) {
      if (have_sequence && frame.sequence != last_sequence + 1) {
        if (summary.sequence_gaps++ == 0) {
          summary.first_gap_after = last_sequence;
          summary.first_gap_next = frame.sequence;
        }
        if (frame.sequence > last_sequence) summary.sequence_missing += frame.sequence - last_sequence - 1;
      }
      have_sequence = true;
      last_sequence = frame.sequence;
    }
    const tracker::TrackResult r = tracker.step(frame);
    summary.add(r);
    if (r.colour_hint &&
        std::find(r.events.begin(), r.events.end(), tracker::TrackEvent::kNoRopeColour) != r.events.end()) {
      progress.clear();
      std::fprintf(stderr, "warning: %s: frame %lld: %s\n", source_uri.c_str(), static_cast<long long>(frame.sequence),
                   colour_hint_text(*r.colour_hint, config.perception.segmentation).c_str());
    }
    // The frame's grippers go into the log before its state, as a robot's messages would.
    if (log && !frame.grippers.empty())
      write_event(*log, channels.grippers, frame.utime, wire::to_lcm(frame.utime, "camera_optical", frame.grippers));
    if (r.has_state) {
      if (track) {
        write_track_line(*track, utime_to_seconds(r.utime), r.nodes);
        if (!*track) throw std::runtime_error(track_file->error());
      }
      if (log)
        write_event(*log, channels.rope_state, r.utime,
                    wire::make_rope_state_msg(r, options.frame_name, r.utime, 0.0f));
      ++summary.states_written;
    }
    if (log && r.cloud.size() > 0)
      write_event(*log, channels.cloud, r.utime, wire::make_point_cloud_msg(r, options.frame_name));
    if (on_result) on_result(frame, r);
    if (progress.on()) {
      last_status = to_string(r.status);
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      progress.update(format_progress(source_uri, summary.frames, total, elapsed, last_status));
    }
  }
  if (!summary.interrupted) summary.interrupted = interrupt_signal();
  if (progress.on() && summary.frames > 0) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    progress.update(format_progress(source_uri, summary.frames, total, elapsed, last_status), true);
  }
  progress.finish();
  if (log) {
    std::string error;
    if (!log->close(&error)) throw std::runtime_error(error);
    log_file->commit();
  }
  if (track_file) track_file->commit();
  return summary;
}

void PlaybackSummary::add(const tracker::TrackResult& result) {
  ++frames;
  ++status_counts[static_cast<size_t>(result.status)];
  tracker_counters = result.counters;
  if (result.colour_hint)
    colour_hint = result.colour_hint;
  else if (result.has_state)
    colour_hint.reset();
  for (const auto& t : result.timings) {
    if (!stage_ms.count(t.name)) stage_order.push_back(t.name);
    stage_ms[t.name].push_back(t.ms);
  }
}

std::string format_progress(const std::string& source_uri, int64_t done, int64_t total, double elapsed_s,
                            const std::string& status) {
  const double fps = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0.0;
  char text[160];
  if (total > 0) {
    const int64_t left = std::max<int64_t>(0, total - done);
    const int64_t eta_s = fps > 0 ? static_cast<int64_t>(std::llround(static_cast<double>(left) / fps)) : 0;
    std::snprintf(text, sizeof text, ": %lld/%lld frames (%.0f %%), %.1f fps, ETA %lld:%02lld, ",
                  static_cast<long long>(done), static_cast<long long>(total),
                  100.0 * static_cast<double>(done) / static_cast<double>(total), fps,
                  static_cast<long long>(eta_s / 60), static_cast<long long>(eta_s % 60));
  } else {
    std::snprintf(text, sizeof text, ": %lld frames, %.1f fps, ", static_cast<long long>(done), fps);
  }
  return source_uri + text + status;
}

std::string format_sequence_gaps(const std::string& source_uri, const PlaybackSummary& s) {
  if (s.sequence_gaps == 0) return {};
  std::ostringstream out;
  out << "warning: " << source_uri << ": " << s.sequence_gaps << (s.sequence_gaps == 1 ? " gap" : " gaps")
      << " in the frame sequence numbers (" << s.sequence_missing << " frames missing), the first after frame "
      << s.first_gap_after << " (next " << s.first_gap_next << "): ";
  if (s.source_events > 0) {
    // Frames the source skipped (a message that does not decode, a corrupt region) leave gaps too.
    out << "frames the source skipped as unreadable (its " << s.source_events
        << " source events) leave gaps, and any others are frames the log lacks\n";
    return out.str();
  }
  out << "the log lacks frames the source made (dropped by a live camera or the daemon's queue, or lost by "
         "lcm-logger over multicast: daemon.record_dir records without loss)\n";
  return out.str();
}

std::string format_summary(const PlaybackSummary& s) {
  std::ostringstream out;
  out << "frames: " << s.frames << "\nstatus:";
  for (int i = 0; i < 5; ++i) {
    if (s.status_counts[static_cast<size_t>(i)])
      out << " " << to_string(static_cast<tracker::TrackingStatus>(i)) << "="
          << s.status_counts[static_cast<size_t>(i)];
  }
  const tracker::TrackCounters& c = s.tracker_counters;
  using tracker::TrackEvent;
  const int64_t restarts = c.count(TrackEvent::kSimulationRestarted);
  const int64_t contradicted = c.count(TrackEvent::kStateContradicted);
  if (c.initializations > 1 || restarts || contradicted)
    out << "\ntracker: " << c.initializations << " initialisations, " << restarts << " simulation restarts, "
        << contradicted << " contradicted frames";
  // The other events, by name (the counts tracker_status_t carries as event_names/event_counts).
  std::string others;
  for (int e = 0; e < tracker::kNumTrackEvents; ++e) {
    const auto event = static_cast<TrackEvent>(e);
    if (event == TrackEvent::kSimulationRestarted || event == TrackEvent::kStateContradicted || c.count(event) == 0)
      continue;
    others += ' ';
    others += tracker::event_name(event);
    others += '=';
    others += std::to_string(c.count(event));
  }
  if (!others.empty()) out << "\ntracker events:" << others;
  if (s.colour_hint) out << "\nwarning: " << colour_hint_text(*s.colour_hint, s.segmentation);
  if (s.source_events) {
    out << "\nsource events: " << s.source_events;
    for (const auto& [what, count] : s.event_counts) out << "\n  " << count << " x " << what;
  }
  out << "\n\n| stage | median ms | p99 ms |\n|---|---:|---:|\n";
  char line[128];
  for (const auto& name : s.stage_order) {
    const auto& v = s.stage_ms.at(name);
    std::snprintf(line, sizeof line, "| %s | %.3f | %.3f |\n", name.c_str(), percentile(v, 0.5), percentile(v, 0.99));
    out << line;
  }
  return out.str();
}

std::string no_frames_reason(const PlaybackSummary& s) {
  if (s.event_counts.empty()) return "the source gave no frame";
  std::string out = "no frame was read; the source reported ";
  for (size_t i = 0; i < s.event_counts.size(); ++i) {
    out += (i ? "; " : "") + std::to_string(s.event_counts[i].second) + " x " + s.event_counts[i].first;
  }
  return out;
}

}  // namespace ropetrack::offline
