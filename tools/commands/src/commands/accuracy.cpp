// `ropetrack accuracy [--scenes a,b,...]`: the accuracy table of docs/accuracy.md — every synthetic scene
// through the tracker in four configurations (the paper's ablation: SPR alone, + recovery,
// + simulation with PD, the full method with feedback linearization), scored against ground truth.
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include <array>
#include <cstdio>

#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "command.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/offline/evaluation.hpp"
#include "ropetrack/offline/playback.hpp"

namespace ropetrack::tools {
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

int run_accuracy(const std::vector<std::string>& scenes_in, const std::string& config_path, bool full_only) {
  cv::setNumThreads(1);
  std::vector<std::string> scenes = scenes_in;
  if (scenes.empty()) scenes = synthetic::Scene::names();
  std::printf("| scene | variant | frames | statuses (T/O/L) | mean mm | p95 mm | max mm | occl>30%% mean mm "
              "| curve mm | flips | slip mm | LOST in view |\n");
  std::printf("|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& name : scenes) {
    const auto scene = synthetic::Scene::make(name);
    std::vector<synthetic::SceneFrame> frames;
    for (int i = 0; i < scene.frame_count(); ++i) frames.push_back(scene.render(i));
    for (const auto& variant : kVariants) {
      if (full_only && &variant != &kVariants.back()) continue;
      const auto config = load_config(config_path, variant.sets);
      tracker::Tracker tracker(config.tracker);
      std::vector<TrackFrame> truth, tracked;
      std::vector<double> occlusion;
      PlaybackSummary summary;
      int lost_in_view = 0;  // LOST while the whole rope is in the image and at most 30 % of it hidden
      for (const auto& sf : frames) {
        const auto r = tracker.step(sf.frame);
        summary.add(r);
        lost_in_view += r.status == tracker::TrackingStatus::kLost && sf.truth.rope_present &&
                        sf.truth.occluded_fraction <= 0.3;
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
      std::printf("| %s | %s | %d | %d/%d/%d | %.1f | %.1f | %.1f | %s | %.1f | %d | %.1f | %d |\n", name.c_str(),
                  variant.name, ev.matched_frames, summary.status_counts[2], summary.status_counts[3],
                  summary.status_counts[4], ev.node.mean * 1e3, ev.node.p95 * 1e3, ev.node.max * 1e3, occl,
                  ev.curve.mean * 1e3, ev.order_flips, ev.slip.mean * 1e3, lost_in_view);
      std::fflush(stdout);
    }
  }
  return 0;
}

const CommandRegistration registration{
    "accuracy", "accuracy table on the synthetic scenes, with the paper's ablations", [](CLI::App& sub) {
      auto scenes = std::make_shared<std::vector<std::string>>();
      auto config = std::make_shared<std::string>();
      sub.add_option("--scenes", *scenes, "scenes (default: all)")->delimiter(',');
      auto full_only = std::make_shared<bool>(false);
      sub.add_option("--config", *config, "YAML config file (the variants override on top)");
      sub.add_flag("--full-only", *full_only, "only the full pipeline (FL), no ablations");
      return [=]() { return run_accuracy(*scenes, *config, *full_only); };
    }};

}  // namespace
}  // namespace ropetrack::tools
