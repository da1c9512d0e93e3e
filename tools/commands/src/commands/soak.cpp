// `ropetrack soak [--scene NAME] [--frames N] [--sample-every K] [--warmup W] [--csv FILE]`:
// synthetic frames through one Tracker for N frames with resident memory sampled; exits 1 when the
// resident set grew by 1 MB or more after the warm-up (the soak criterion; --growth-limit-kb).
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "ropetrack/estimator/tracker/tracker.hpp"
#include "cli_checks.hpp"
#include "command.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/offline/output_files.hpp"
#include "ropetrack/offline/soak.hpp"

namespace ropetrack::commands {
using ropetrack::config::load_config;
using ropetrack::offline::check_outputs;
using ropetrack::offline::MemorySample;
using ropetrack::offline::run_soak;
using ropetrack::offline::SoakOptions;
using ropetrack::offline::SoakResult;

namespace {

struct SoakCli {
  SoakOptions options;
  int64_t growth_limit_kb = 1024;  // 1 MB; 0: report only
  std::string csv_path;
  std::string config_path;
  std::vector<std::string> sets;
};

int run_soak_command(const SoakCli& cli) {
  cv::setNumThreads(1);  // one core, as the daemon's budget and the other offline tools
  const auto config = load_config(cli.config_path, cli.sets);
  std::ofstream csv;
  if (!cli.csv_path.empty()) {
    check_outputs({{cli.config_path, false, "--config"}}, {{cli.csv_path, "--csv"}});
    csv.open(cli.csv_path);
    if (!csv) throw std::runtime_error(cli.csv_path + ": cannot open CSV file for writing");
    csv << "frame,rss_kb,heap_in_use_bytes\n";
  }
  const SoakOptions& o = cli.options;
  std::printf("soak: %lld frames of %s, %dx%d, sampled every %lld, warm-up %lld\n", static_cast<long long>(o.frames),
              o.scene.empty() ? "every scene in turn" : ("'" + o.scene + "' back and forth").c_str(), o.width, o.height,
              static_cast<long long>(o.sample_every), static_cast<long long>(o.warmup));
  std::fflush(stdout);
  const SoakResult r = run_soak(o, config.tracker, [&](const MemorySample& s) {
    std::printf("frame %8lld  rss %8lld kB  heap %10lld B\n", static_cast<long long>(s.frame),
                static_cast<long long>(s.rss_kb), static_cast<long long>(s.heap_in_use_bytes));
    std::fflush(stdout);
    if (csv) csv << s.frame << ',' << s.rss_kb << ',' << s.heap_in_use_bytes << '\n';
  });
  if (csv) {
    csv.flush();
    if (!csv) throw std::runtime_error(cli.csv_path + ": write failed");
  }
  std::printf("frames: %lld\n", static_cast<long long>(r.frames));
  std::printf("statuses:");
  for (int s = 0; s < 5; ++s)
    std::printf(" %s %lld", to_string(static_cast<tracker::TrackingStatus>(s)),
                static_cast<long long>(r.status_counts[static_cast<size_t>(s)]));
  std::printf("\n");
  std::printf("rss after warm-up (frame %lld): %lld kB\n", static_cast<long long>(r.baseline.frame),
              static_cast<long long>(r.baseline.rss_kb));
  std::printf("rss at end (frame %lld): %lld kB\n", static_cast<long long>(r.end.frame),
              static_cast<long long>(r.end.rss_kb));
  std::printf("max rss growth after warm-up: %lld kB\n", static_cast<long long>(r.max_rss_growth_kb));
  std::printf("heap in use after warm-up / at end / max growth: %lld / %lld / %lld B\n",
              static_cast<long long>(r.baseline.heap_in_use_bytes), static_cast<long long>(r.end.heap_in_use_bytes),
              static_cast<long long>(r.max_heap_growth_bytes));
  if (cli.growth_limit_kb == 0) {
    std::printf("rss growth %lld kB (not checked: --growth-limit-kb 0)\n", static_cast<long long>(r.max_rss_growth_kb));
    return 0;
  }
  const bool ok = r.max_rss_growth_kb < cli.growth_limit_kb;
  std::printf("%s: rss growth %lld kB %s %lld kB\n", ok ? "PASS" : "FAIL", static_cast<long long>(r.max_rss_growth_kb),
              ok ? "<" : ">=", static_cast<long long>(cli.growth_limit_kb));
  return ok ? 0 : 1;
}

const CommandRegistration registration{
    "soak", "synthetic frames through one tracker for many frames; fails if memory grows >= 1 MB after warm-up",
    [](CLI::App& sub) {
      auto cli = std::make_shared<SoakCli>();
      sub.add_option("--scene", cli->options.scene,
                     "loop one scene back and forth (default: every scene in turn, with its empty-table frames)");
      sub.add_option("--frames", cli->options.frames, "frames through the tracker")
          ->check(positive())
          ->capture_default_str();
      sub.add_option("--sample-every", cli->options.sample_every, "sample resident memory every K frames")
          ->check(positive())
          ->capture_default_str();
      sub.add_option("--warmup", cli->options.warmup, "frames before the growth baseline")
          ->check(non_negative())
          ->capture_default_str();
      sub.add_option("--growth-limit-kb", cli->growth_limit_kb,
                     "fail when the resident set grows by this much after the warm-up, kB; 0: report only (e.g. under "
                     "ASan, whose quarantine keeps freed memory resident)")
          ->check(non_negative())
          ->capture_default_str();
      sub.add_option("--csv", cli->csv_path, "write every sample (frame,rss_kb,heap_in_use_bytes) to this file");
      sub.add_option("--config", cli->config_path, "YAML config file");
      sub.add_option("--set", cli->sets, "key=value config override (repeatable)");
      return [=]() { return run_soak_command(*cli); };
    }};

}  // namespace
}  // namespace ropetrack::commands
