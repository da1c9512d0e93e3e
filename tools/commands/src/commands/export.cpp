// `ropetrack export LOG --track FILE | --csv FILE [--channel NAME]`: rope states of an output log
// as a text track or CSV (one row per node per frame).
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>

#include "ropetrack/formats/input_file.hpp"
#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"
#include "command.hpp"
#include "ropetrack/offline/output_files.hpp"
#include "ropetrack/offline/progress_line.hpp"

namespace ropetrack::commands {
using ropetrack::formats::input_file_problem;
using ropetrack::formats::utime_to_seconds;
using ropetrack::formats::write_track_line;
using ropetrack::offline::AtomicOutput;
using ropetrack::offline::check_outputs;
using ropetrack::offline::interrupt_signal;
using ropetrack::offline::InterruptHandlers;
using ropetrack::offline::ProgressLine;
using ropetrack::offline::signal_name;

namespace {

int run_export(const std::string& log_path, const std::string& track_path, const std::string& csv_path,
               const std::string& channel) {
  if (track_path.empty() == csv_path.empty())
    throw std::runtime_error("give exactly one of --track FILE or --csv FILE");
  const std::string& out_path = track_path.empty() ? csv_path : track_path;
  check_outputs({{log_path, false, "log"}}, {{out_path, track_path.empty() ? "--csv" : "--track"}});
  if (const std::string problem = input_file_problem(log_path); !problem.empty())
    throw std::runtime_error(log_path + ": " + problem);
  std::ifstream file(log_path, std::ios::binary);
  if (!file) throw std::runtime_error(log_path + ": cannot open as an LCM log");
  // The bounded reader and decoder: a log is outside input (ropetrack/wire/codec.hpp says why).
  wire::LcmLogReader log(file, log_path);
  // A temporary beside out_path, renamed into place at the end: a failed run leaves no half file.
  AtomicOutput out_file(out_path);
  std::ostream& out = out_file.open_text();
  const InterruptHandlers handlers;
  if (!csv_path.empty()) {
    out << "timestamp,sequence,status,node,x,y,z,vx,vy,vz,visible\n";
    out << std::setprecision(std::numeric_limits<double>::max_digits10);
  }
  int frames = 0, bad = 0;
  wire::LcmLogEvent e;
  // The progress line: how far into the log (by bytes: the events' count is not known ahead).
  ProgressLine progress(true);
  const auto progress_text = [&](int64_t at) {
    char text[96];
    const double size = static_cast<double>(std::max<int64_t>(1, log.size_bytes()));
    std::snprintf(text, sizeof text, ": %.0f %% of %.1f MB, %d states", 100.0 * static_cast<double>(at) / size,
                  size / 1e6, frames);
    return log_path + text;
  };
  while (!interrupt_signal() && log.next(e)) {
    if (progress.on()) {
      const auto at = static_cast<int64_t>(file.tellg());
      progress.update(progress_text(at < 0 ? log.size_bytes() : at));
    }
    if (e.channel != channel) continue;
    ropetrack::rope_state_t msg;
    wire::RopeStateValues s;
    if (!wire::safe_decode(e.data.data(), e.data.size(), msg, nullptr) || !wire::from_lcm(msg, s, nullptr)) {
      ++bad;
      continue;
    }
    if (!track_path.empty()) {
      write_track_line(out, utime_to_seconds(s.utime), s.nodes);
    } else {
      for (Eigen::Index i = 0; i < s.nodes.rows(); ++i) {
        out << std::fixed << std::setprecision(6) << utime_to_seconds(s.utime) << std::defaultfloat
            << std::setprecision(std::numeric_limits<double>::max_digits10) << ',' << s.sequence << ',' << int(s.status)
            << ',' << i << ',' << s.nodes(i, 0) << ',' << s.nodes(i, 1) << ',' << s.nodes(i, 2) << ','
            << s.velocities(i, 0) << ',' << s.velocities(i, 1) << ',' << s.velocities(i, 2) << ','
            << int(s.visible[static_cast<size_t>(i)]) << '\n';
      }
    }
    ++frames;
    if (!out) throw std::runtime_error(out_file.error());
  }
  if (progress.on()) progress.update(progress_text(log.size_bytes()), true);
  progress.finish();
  if (!out) throw std::runtime_error(out_file.error());
  if (frames == 0 && !interrupt_signal()) throw std::runtime_error(log_path + ": no " + channel + " messages");
  out_file.commit();
  if (const int sig = interrupt_signal()) {
    std::cerr << "ropetrack export: interrupted (" << signal_name(sig) << "): " << frames << " frames written to "
              << out_path << " (kept: what was written before the signal)\n";
    return 128 + sig;
  }
  std::cerr << "exported " << frames << " rope states from " << channel << " to " << out_path;
  if (bad) std::cerr << " (" << bad << " malformed messages skipped)";
  if (log.corrupt_regions() > 0)
    std::cerr << " (" << log.corrupt_regions() << " corrupt log regions skipped: " << log.last_error() << ")";
  std::cerr << "\n";
  return 0;
}

const CommandRegistration registration{
    "export", "rope states of an LCM log as a text track or CSV", [](CLI::App& sub) {
      auto log = std::make_shared<std::string>();
      auto track = std::make_shared<std::string>();
      auto csv = std::make_shared<std::string>();
      auto channel = std::make_shared<std::string>("ROPETRACK_ROPE_STATE");
      sub.add_option("log", *log, "LCM log written by `ropetrack play --out-log` or lcm-logger")->required();
      sub.add_option("--track", *track, "write a text track");
      sub.add_option("--csv", *csv, "write CSV, one row per node per frame");
      sub.add_option("--channel", *channel, "rope state channel");
      return [=]() { return run_export(*log, *track, *csv, *channel); };
    }};

}  // namespace
}  // namespace ropetrack::commands
