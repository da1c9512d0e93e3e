#include "ropetrack/tools/playback.hpp"

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include "ropetrack/driver/text_track.hpp"
#include "ropetrack/tools/lcm_publisher.hpp"
#include "ropetrack/tools/timing.hpp"

namespace ropetrack::tools {
namespace {

template <class Msg>
void write_event(lcm::LogFile& log, const std::string& channel, int64_t utime, const Msg& msg, int64_t& eventnum,
                 const std::string& path) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent e;
  e.eventnum = eventnum++;
  e.timestamp = utime;
  e.channel = channel;
  e.datalen = static_cast<int32_t>(buf.size());
  e.data = buf.data();
  if (log.writeEvent(&e) != 0) throw std::runtime_error(path + ": write failed (disk full?)");
}

}  // namespace

PlaybackSummary run_playback(const std::string& source_uri, const TrackerConfig& config, const PlaybackOptions& options,
                             const ResultCallback& on_result) {
  auto source = open_source(source_uri, options.source);
  Tracker tracker(config);
  std::unique_ptr<lcm::LogFile> log;
  if (!options.out_log.empty()) {
    log = std::make_unique<lcm::LogFile>(options.out_log, "w");
    if (!log->good()) throw std::runtime_error(options.out_log + ": cannot open for writing");
  }
  std::ofstream track;
  if (!options.out_track.empty()) {
    track.open(options.out_track);
    if (!track) throw std::runtime_error(options.out_track + ": cannot open for writing");
    track << "# ropetrack track: timestamp[s] then x y z per node (camera optical frame, m); source " << source_uri << "\n";
  }
  const auto channels = ChannelNames::with_prefix(options.channel_prefix);
  PlaybackSummary summary;
  int64_t eventnum = 0;
  RgbdFrame frame;
  const bool tty = options.progress && isatty(STDERR_FILENO);
  while (options.max_frames == 0 || summary.frames < options.max_frames) {
    const SourceStatus s = source->read(frame);
    if (s == SourceStatus::kEndOfStream) break;
    if (s != SourceStatus::kFrame) continue;
    const TrackResult r = tracker.step(frame);
    summary.add(r);
    if (r.has_state) {
      if (track.is_open()) {
        write_track_line(track, utime_to_seconds(r.utime), r.nodes);
        if (!track) throw std::runtime_error(options.out_track + ": write failed (disk full?)");
      }
      if (log) write_event(*log, channels.rope_state, r.utime, make_rope_state_msg(r, options.frame_name, r.utime, 0.0f), eventnum, options.out_log);
    }
    if (log && r.cloud.size() > 0) write_event(*log, channels.cloud, r.utime, make_point_cloud_msg(r, options.frame_name), eventnum, options.out_log);
    if (on_result) on_result(frame, r);
    if (tty && summary.frames % 10 == 0) {
      std::fprintf(stderr, "\r%s: %d frames, %s   ", source_uri.c_str(), summary.frames, to_string(r.status));
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  return summary;
}

void PlaybackSummary::add(const TrackResult& result) {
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
    if (s.status_counts[static_cast<size_t>(i)]) out << " " << to_string(static_cast<TrackingStatus>(i)) << "=" << s.status_counts[static_cast<size_t>(i)];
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
