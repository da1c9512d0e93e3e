// `ropetrack play --source URI [--config FILE] [--set k=v] [--camera-info YAML] [--out-log FILE] [--out-track FILE]
// [--realtime]`
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include <iostream>

#include "cli_checks.hpp"
#include "command.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/offline/output_files.hpp"
#include "ropetrack/offline/playback.hpp"

namespace ropetrack::commands {
using ropetrack::config::load_config;
using ropetrack::offline::format_sequence_gaps;
using ropetrack::offline::format_summary;
using ropetrack::offline::InterruptHandlers;
using ropetrack::offline::no_frames_reason;
using ropetrack::offline::PlaybackOptions;
using ropetrack::offline::run_playback;
using ropetrack::offline::signal_name;

namespace {

const CommandRegistration registration{
    "play", "run a recording, a synthetic scene or a camera through the tracker (not as the daemon: no bus)",
    [](CLI::App& sub) {
      struct Args {
        std::string source, config;
        std::vector<std::string> sets;
        PlaybackOptions options;
        bool realtime = false, quiet = false;
      };
      auto a = std::make_shared<Args>();
      sub.add_option("--source", a->source,
                     "source URI: tum:DIR, lcmlog:FILE, oni:FILE, synthetic:SCENE, openni[:URI-or-serial] or "
                     "freenect[:INDEX-or-SERIAL] (cameras: see `ropetrack devices`)")
          ->required();
      sub.add_option("--config", a->config, "YAML config file");
      sub.add_option("--set", a->sets, "key=value config overrides (e.g. tracking.simulation_enabled=false)");
      sub.add_option("--out-log", a->options.out_log, "write an LCM log of the rope state and cloud channels");
      sub.add_option("--out-track", a->options.out_track, "write the rope states as a text track");
      sub.add_option("--camera-info", a->options.source.camera_info_path,
                     "openni, oni:, freenect: ROS camera_info YAML of the colour stream (its intrinsics)");
      sub.add_option("--max-frames", a->options.max_frames, "stop after this many frames (0: all)")
          ->check(non_negative());
      sub.add_flag("--realtime", a->realtime, "pace the source by its timestamps");
      sub.add_flag("--quiet", a->quiet, "no progress bar");
      return [a]() {
        cv::setNumThreads(1);
        const auto config = load_config(a->config, a->sets);
        a->options.source.realtime = a->realtime;
        a->options.progress = !a->quiet;
        a->options.channel_prefix = config.daemon.channel_prefix;
        a->options.frame_name = config.daemon.frame_name;
        const InterruptHandlers handlers;  // SIGINT/SIGTERM/SIGHUP: stop after the frame, keep the outputs
        const auto summary = run_playback(a->source, config.tracker, a->options);
        std::cout << format_summary(summary);
        std::cerr << format_sequence_gaps(a->source, summary);
        if (summary.interrupted) {
          std::string files;
          for (const std::string* f : {&a->options.out_log, &a->options.out_track}) {
            if (!f->empty()) files += (files.empty() ? "" : " and ") + *f;
          }
          std::cerr << "ropetrack play: interrupted (" << signal_name(summary.interrupted)
                    << "): " << summary.states_written << " frames written to "
                    << (files.empty() ? std::string("no output") : files)
                    << (files.empty() ? "" : " (kept: what was written before the signal, renamed into place)") << "\n";
          return 128 + summary.interrupted;
        }
        if (summary.frames == 0) {
          std::cerr << "ropetrack play: frames: 0: " << no_frames_reason(summary) << "\n";
          return 1;
        }
        if (summary.states_written == 0) {
          // The files are written (a run is not an error for tracking nothing), but say it: an
          // empty --out-log is a valid LCM log of no event, which `view --log` would refuse.
          for (const std::string* f : {&a->options.out_log, &a->options.out_track}) {
            if (!f->empty())
              std::cerr << "ropetrack play: warning: " << *f << " holds no rope state: no frame of the "
                        << summary.frames << " was tracked (see the status counts)\n";
          }
        }
        return 0;
      };
    }};

}  // namespace
}  // namespace ropetrack::commands
