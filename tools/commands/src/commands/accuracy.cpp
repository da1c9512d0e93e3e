// `ropetrack accuracy [--scenes a,b,...]`: the accuracy table of docs/accuracy.md — every synthetic scene
// through the tracker in four configurations (the paper's ablation: SPR alone, + recovery,
// + simulation with PD, the full method with feedback linearization), scored against ground truth.
// `ropetrack accuracy --family NAME[,NAME...] --seeds A-B [--per-scene] [--jobs N]`: the scene
// families' table (docs/accuracy.md, "Scene families"), the full method only.
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <tuple>

#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "command.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/offline/evaluation.hpp"
#include "ropetrack/offline/family_accuracy.hpp"
#include "ropetrack/offline/playback.hpp"
#include "ropetrack/offline/progress_line.hpp"

namespace ropetrack::commands {
using ropetrack::config::load_config;
using ropetrack::config::renamed_keys;
using ropetrack::config::RenamedKey;
using ropetrack::formats::TrackFrame;
using ropetrack::formats::utime_to_seconds;
using ropetrack::offline::evaluate_track;
using ropetrack::offline::family_table;
using ropetrack::offline::FamilyRunOptions;
using ropetrack::offline::FamilySceneScore;
using ropetrack::offline::parse_seed_range;
using ropetrack::offline::per_frame_table;
using ropetrack::offline::per_scene_table;
using ropetrack::offline::PlaybackSummary;
using ropetrack::offline::ProgressLine;
using ropetrack::offline::run_family_scenes;

namespace {

struct Variant {
  const char* name;
  std::vector<std::string> sets;
};

const std::array<Variant, 4> kVariants{{
    {"SPR alone", {"perception.recovery.enabled=false", "tracking.simulation_enabled=false"}},
    {"+ recovery", {"tracking.simulation_enabled=false"}},
    // PD diverges at the tracker's one sub-step per frame (and at two); eight are stable for it.
    // Its rope has weight, so table friction matters to it (the full method's rope has none).
    {"+ sim (PD, 8 sub-steps)", {"controller.law=pd", "simulation.substeps_per_frame=8", "simulation.friction=0.5"}},
    {"full (FL)", {}},
}};

// "accuracy: 12/50 scenes (24 %), ETA 3:10, last family:drag:7".
std::string scene_progress(size_t done, size_t total, double elapsed_s, const std::string& last) {
  const double left_s = done > 0 ? elapsed_s / static_cast<double>(done) * static_cast<double>(total - done) : 0.0;
  const auto eta = static_cast<long long>(std::llround(left_s));
  char text[96];
  std::snprintf(text, sizeof text, "accuracy: %zu/%zu scenes (%.0f %%), ETA %lld:%02lld, last ", done, total,
                100.0 * static_cast<double>(done) / static_cast<double>(std::max<size_t>(1, total)), eta / 60,
                eta % 60);
  return text + last;
}

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

int run_accuracy(const std::vector<std::string>& scenes_in, const std::string& config_path,
                 const std::vector<std::string>& sets, bool full_only) {
  cv::setNumThreads(1);
  std::vector<std::string> scenes = scenes_in;
  if (scenes.empty()) scenes = synthetic::Scene::names();
  std::printf(
      "| scene | variant | frames | statuses (T/O/L) | mean mm | p95 mm | max mm | occl>30%% mean mm "
      "| curve mm | flips | slip mm | LOST in view |\n");
  std::printf("|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::fflush(stdout);
  ProgressLine progress(true);
  const auto start = std::chrono::steady_clock::now();
  const size_t runs = scenes.size() * (full_only ? 1 : kVariants.size());
  size_t runs_done = 0;
  for (const auto& name : scenes) {
    const auto scene = synthetic::Scene::make(name);
    std::vector<synthetic::SceneFrame> frames;
    for (int i = 0; i < scene.frame_count(); ++i) frames.push_back(scene.render(i));
    for (const auto& variant : kVariants) {
      if (full_only && &variant != &kVariants.back()) continue;
      const auto config = load_config(config_path, joined(sets, variant.sets));
      tracker::Tracker tracker(config.tracker);
      std::vector<TrackFrame> truth, tracked;
      std::vector<double> occlusion;
      PlaybackSummary summary;
      int lost_in_view = 0;  // LOST while the whole rope is in the image and at most 30 % of it hidden
      for (const auto& sf : frames) {
        const auto r = tracker.step(sf.frame);
        summary.add(r);
        lost_in_view +=
            r.status == tracker::TrackingStatus::kLost && sf.truth.rope_present && sf.truth.occluded_fraction <= 0.3;
        const double stamp = utime_to_seconds(sf.frame.utime);
        if (sf.truth.rope_present) {
          truth.push_back({stamp, sf.truth.nodes});
          occlusion.push_back(sf.truth.occluded_fraction);
        }
        if (r.has_state) tracked.push_back({stamp, r.nodes});
      }
      const auto ev = evaluate_track(truth, tracked, occlusion);
      char occl[32] = "—";
      if (ev.node_occluded.frames > 0) std::snprintf(occl, sizeof occl, "%.1f", ev.node_occluded.mean * 1e3);
      progress.clear();  // the row goes to stdout, which may be the same terminal
      std::printf("| %s | %s | %d | %d/%d/%d | %.1f | %.1f | %.1f | %s | %.1f | %d | %.1f | %d |\n", name.c_str(),
                  variant.name, ev.matched_frames, summary.status_counts[2], summary.status_counts[3],
                  summary.status_counts[4], ev.node.mean * 1e3, ev.node.p95 * 1e3, ev.node.max * 1e3, occl,
                  ev.curve.mean * 1e3, ev.order_flips, ev.slip.mean * 1e3, lost_in_view);
      std::fflush(stdout);
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++runs_done;
      progress.update(scene_progress(runs_done, runs, elapsed, name + ", " + variant.name), runs_done == runs);
    }
  }
  progress.finish();
  return 0;
}

// Does `set` ("key=value") give the rope's radius (under its name or a renamed one)?
bool sets_radius(const std::string& set) {
  std::string key = set.substr(0, set.find('='));
  key.erase(0, key.find_first_not_of(" \t"));
  key.erase(key.find_last_not_of(" \t") + 1);
  if (key == "rope.radius") return true;
  for (const RenamedKey& renamed : renamed_keys())
    if (key == renamed.old_path && std::string(renamed.new_path) == "rope.radius") return true;
  return false;
}

int run_family_accuracy(const std::vector<std::string>& families, const std::string& seeds,
                        const std::string& config_path, const std::vector<std::string>& sets, bool per_scene,
                        bool per_frame, int jobs, bool grippers) {
  const auto start = std::chrono::steady_clock::now();
  FamilyRunOptions options;
  options.families = families;
  if (families.size() == 1 && families.front() == "all") options.families = synthetic::Scene::families();
  std::tie(options.first_seed, options.last_seed) = parse_seed_range(seeds);
  options.config = load_config(config_path, sets).tracker;
  // The tracker is told the rope's radius, as a user would be, unless --set gives one; its length
  // stays the config's (0 by default: estimated).
  options.radius_from_scene = std::none_of(sets.begin(), sets.end(), sets_radius);
  options.jobs = jobs;
  options.per_frame = per_frame;
  options.grippers = grippers;
  ProgressLine progress(true);
  if (progress.on()) {
    options.on_scene_done = [&](size_t done, size_t total, const std::string& scene) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress.update(scene_progress(done, total, elapsed, scene), done == total);
    };
  }
  const std::vector<FamilySceneScore> scores = run_family_scenes(options);
  progress.finish();
  std::printf("%s", family_table(scores).c_str());
  if (per_scene) std::printf("\n%s", per_scene_table(scores).c_str());
  if (per_frame) std::printf("\n%s", per_frame_table(scores).c_str());
  std::fflush(stdout);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "accuracy: %zu scenes in %.1f s (%d job%s)\n", scores.size(), seconds, jobs,
               jobs == 1 ? "" : "s");
  return 0;
}

const CommandRegistration registration{
    "accuracy", "accuracy table on the synthetic scenes, with the paper's ablations; or on scene families",
    [](CLI::App& sub) {
      auto scenes = std::make_shared<std::vector<std::string>>();
      auto config = std::make_shared<std::string>();
      auto sets = std::make_shared<std::vector<std::string>>();
      auto families = std::make_shared<std::vector<std::string>>();
      auto seeds = std::make_shared<std::string>();
      auto per_scene = std::make_shared<bool>(false);
      auto per_frame = std::make_shared<bool>(false);
      auto jobs = std::make_shared<int>(1);
      auto grippers = std::make_shared<bool>(false);
      sub.add_option("--scenes", *scenes, "scenes (default: all)")->delimiter(',');
      auto full_only = std::make_shared<bool>(false);
      sub.add_option("--config", *config, "YAML config file (the variants override on top)");
      sub.add_option("--set", *sets, "key=value config override (repeatable; the variants override on top)");
      sub.add_flag("--full-only", *full_only, "only the full pipeline (FL), no ablations");
      sub.add_option("--family", *families,
                     "scene families instead of the scenes (NAME[,NAME...] or all; see `ropetrack synth --list`): one "
                     "row per family, the full method only, frames with 90 % or more of the rope hidden and the 15 "
                     "after are not scored; the tracker gets each scene's rope.radius (unless --set gives it), "
                     "rope.length stays the config's (0: estimated)")
          ->delimiter(',');
      sub.add_option("--seeds", *seeds, "with --family: the seeds A-B (e.g. 21-70), or one seed");
      sub.add_flag("--per-scene", *per_scene, "with --family: also one row per scene");
      sub.add_flag("--per-frame", *per_frame,
                   "with --family: also one row per frame of every scene (status, hidden share, the published and "
                   "the registered nodes' error, how far the simulation is from the registration, the fastest "
                   "node, the tracker's message), to see what happens in a scene");
      sub.add_option("--jobs", *jobs,
                     "with --family: scenes tracked at once, one thread each (default 1); the "
                     "output is the same for any number")
          ->check(CLI::Range(1, 64));
      sub.add_flag("--grippers", *grippers,
                   "with --family: give the tracker the robot's gripper states (each scene's hands: where they "
                   "hold the rope and whether they are closed), as grippers.txt or PREFIX_GRIPPERS would");
      return [=]() {
        if (!families->empty()) {
          if (!scenes->empty()) throw std::runtime_error("give --scenes or --family, not both");
          if (seeds->empty()) throw std::runtime_error("--family needs --seeds A-B (e.g. --seeds 21-70)");
          return run_family_accuracy(*families, *seeds, *config, *sets, *per_scene, *per_frame, *jobs, *grippers);
        }
        if (!seeds->empty() || *per_scene || *per_frame || *jobs != 1 || *grippers)
          throw std::runtime_error("--seeds, --per-scene, --per-frame, --jobs and --grippers go with --family");
        return run_accuracy(*scenes, *config, *sets, *full_only);
      };
    }};

}  // namespace
}  // namespace ropetrack::commands
