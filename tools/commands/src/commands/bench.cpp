// `ropetrack bench [NAME...]`: per-stage timings (median and p99), single thread, as a Markdown
// table (or JSON). Benchmarks register themselves in tools/src/bench/.
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "command.hpp"

namespace ropetrack::commands {
namespace {

struct BenchArgs {
  std::vector<std::string> names;
  BenchOptions options;
  bool list = false;
};

int run_bench(const BenchArgs& args) {
  cv::setNumThreads(1);  // one core: the product's budget
  auto& registry = bench_registry();
  std::sort(registry.begin(), registry.end(), [](const BenchInfo& a, const BenchInfo& b) { return a.name < b.name; });
  if (args.list) {
    for (const auto& b : registry) std::cout << b.name << "\t" << b.help << "\n";
    return 0;
  }
  for (const auto& n : args.names) {
    if (std::none_of(registry.begin(), registry.end(), [&](const BenchInfo& b) { return b.name == n; })) {
      throw std::runtime_error("unknown benchmark '" + n + "' (see --list)");
    }
  }
  if (args.options.json) std::cout << "[\n";
  bool first = true;
  for (const auto& b : registry) {
    if (!args.names.empty() && std::find(args.names.begin(), args.names.end(), b.name) == args.names.end()) continue;
    const auto rows = b.run(args.options);
    if (args.options.json) {
      for (const auto& r : rows) {
        std::printf("%s  {\"bench\": \"%s\", \"row\": \"%s\", \"median_ms\": %.4f, \"p99_ms\": %.4f, \"note\": \"%s\"}",
                    first ? "" : ",\n", b.name.c_str(), r.name.c_str(), r.median_ms, r.p99_ms, r.note.c_str());
        first = false;
      }
    } else {
      std::printf("\n### %s — %s\n\n| stage | median ms | p99 ms | note |\n|---|---:|---:|---|\n", b.name.c_str(),
                  b.help.c_str());
      for (const auto& r : rows)
        std::printf("| %s | %.3f | %.3f | %s |\n", r.name.c_str(), r.median_ms, r.p99_ms, r.note.c_str());
    }
    std::fflush(stdout);
  }
  if (args.options.json) std::cout << "\n]\n";
  return 0;
}

const CommandRegistration registration{
    "bench", "per-stage timings (median, p99) on synthetic input, single thread", [](CLI::App& sub) {
      auto args = std::make_shared<BenchArgs>();
      sub.add_option("names", args->names, "benchmarks to run (default: all)");
      sub.add_option("--frames", args->options.frames, "frames (repetitions) per benchmark")
          ->check(CLI::Range(10, 1000000));
      sub.add_option("--scene", args->options.scene, "synthetic scene (default: each benchmark's own)");
      sub.add_flag("--json", args->options.json, "JSON rows instead of a Markdown table");
      sub.add_flag("--grippers", args->options.grippers,
                   "tracker: give each frame the scene's hands as the robot's grippers (for scenes with hands)");
      sub.add_flag("--list", args->list, "list the benchmarks");
      return [args] { return run_bench(*args); };
    }};

}  // namespace
}  // namespace ropetrack::commands
