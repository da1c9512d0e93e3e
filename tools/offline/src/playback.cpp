#include "ropetrack/offline/playback.hpp"

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <unistd.h>


#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/wire/lcm_log.hpp"
#include "ropetrack/estimator/statistics.hpp"

namespace ropetrack::tools {
namespace {

template <class Msg>
void write_event(wire::LcmLogWriter& log, const std::string& channel, int64_t utime, const Msg& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  std::string error;
  if (!log.write(channel, utime, buf.data(), buf.size(), &error)) throw std::runtime_error(error);
}

}  // namespace

PlaybackSummary run_playback(const std::string& source_uri, const tracker::TrackerConfig& config, const PlaybackOptions& options,
                             const ResultCallback& on_result) {
  auto source = open_source(source_uri, options.source);
  tracker::Tracker tracker(config);
  std::unique_ptr<wire::LcmLogWriter> log;
  if (!options.out_log.empty()) {
    std::string error;
    log = wire::LcmLogWriter::create_path(options.out_log, &error);
    if (!log) throw std::runtime_error(error);
  }
  std::ofstream track;
  if (!options.out_track.empty()) {
    track.open(options.out_track);
    if (!track) throw std::runtime_error(options.out_track + ": cannot open for writing");
    track << "# ropetrack track: timestamp[s] then x y z per node (camera optical frame, m); source " << source_uri << "\n";
  }
  const auto channels = wire::ChannelNames::with_prefix(options.channel_prefix);
  PlaybackSummary summary;
  RgbdFrame frame;
  const bool tty = options.progress && isatty(STDERR_FILENO);
  while (options.max_frames == 0 || summary.frames < options.max_frames) {
    const SourceStatus s = source->read(frame);
    if (s == SourceStatus::kEndOfStream) break;
    if (s != SourceStatus::kFrame) continue;
    const tracker::TrackResult r = tracker.step(frame);
    summary.add(r);
    if (r.has_state) {
      if (track.is_open()) {
        write_track_line(track, utime_to_seconds(r.utime), r.nodes);
        if (!track) throw std::runtime_error(options.out_track + ": write failed (disk full?)");
      }
      if (log) write_event(*log, channels.rope_state, r.utime, wire::make_rope_state_msg(r, options.frame_name, r.utime, 0.0f));
    }
    if (log && r.cloud.size() > 0) write_event(*log, channels.cloud, r.utime, wire::make_point_cloud_msg(r, options.frame_name));
    if (on_result) on_result(frame, r);
    if (tty && summary.frames % 10 == 0) {
      std::fprintf(stderr, "\r%s: %d frames, %s   ", source_uri.c_str(), summary.frames, to_string(r.status));
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  if (log) {
    std::string error;
    if (!log->close(&error)) throw std::runtime_error(error);
  }
  return summary;
}

void PlaybackSummary::add(const tracker::TrackResult& result) {
  ++frames;
  ++status_counts[static_cast<size_t>(result.status)];
  for (const auto& t : result.timings) {
    if (!stage_ms.count(t.name)) stage_order.push_back(t.name);
    stage_ms[t.name].push_back(t.ms);
  }
}

std::string format_summary(const PlaybackSummary& s) {
  std::ostringstream out;
  out << "frames: " << s.frames << "\nstatus:";
  for (int i = 0; i < 5; ++i) {
    if (s.status_counts[static_cast<size_t>(i)]) out << " " << to_string(static_cast<tracker::TrackingStatus>(i)) << "=" << s.status_counts[static_cast<size_t>(i)];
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

}  // namespace ropetrack::tools
