// `ropetrack demo [--scene NAME] [--out DIR]`: the main job on an embedded default — the whole
// pipeline on a synthetic scene with an occluding arm; writes overlay PNGs, the track, the ground
// truth with its occlusion file, and summary.json (statuses, stage times, the evaluation), and
// prints the tracker summary and the evaluation.
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "command.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/estimator/statistics.hpp"
#include "ropetrack/offline/evaluation.hpp"
#include "ropetrack/offline/output_files.hpp"
#include "ropetrack/offline/overlay.hpp"
#include "ropetrack/offline/playback.hpp"

namespace ropetrack::commands {
using ropetrack::config::load_config;
using ropetrack::formats::TrackFrame;
using ropetrack::formats::utime_to_seconds;
using ropetrack::formats::write_track_line;
using ropetrack::offline::draw_overlay;
using ropetrack::offline::errno_suffix;
using ropetrack::offline::evaluate_track;
using ropetrack::offline::evaluation_json;
using ropetrack::offline::format_summary;
using ropetrack::offline::OverlayInput;
using ropetrack::offline::PlaybackSummary;

namespace {

/// A JSON string literal of `s` (names and descriptions: printable ASCII, quotes and backslashes escaped).
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

/// A text output of the demo, checked when closed ("cannot write to PATH: <errno text>").
struct DemoFile {
  std::string path;
  std::ofstream out;
  explicit DemoFile(std::string p) : path(std::move(p)) {
    errno = 0;
    out.open(path);
    if (!out) throw std::runtime_error(path + ": cannot open for writing" + errno_suffix());
  }
  void close() {
    errno = 0;
    out.close();
    if (!out) throw std::runtime_error("cannot write to " + path + errno_suffix());
  }
};

int run_demo(const std::string& scene_name, const std::string& out_dir, const std::string& config_path,
             const std::vector<std::string>& sets, int overlay_every) {
  cv::setNumThreads(1);
  namespace fs = std::filesystem;
  fs::create_directories(out_dir);
  const auto config = load_config(config_path, sets);
  const auto scene = synthetic::Scene::make(scene_name);
  tracker::Tracker tracker(config.tracker);
  DemoFile track(out_dir + "/track.txt"), truth_file(out_dir + "/groundtruth.txt"),
      occlusion_file(out_dir + "/groundtruth_occlusion.txt");
  synthetic::write_occlusion_header(occlusion_file.out, scene);
  std::vector<TrackFrame> truth, tracked;
  std::vector<double> occlusion;
  PlaybackSummary summary;
  int overlays = 0;
  int64_t first_utime = 0;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const auto sf = scene.render(i);
    if (i == 0) first_utime = sf.frame.utime;
    const tracker::TrackResult r = tracker.step(sf.frame);
    summary.add(r);
    const double stamp = utime_to_seconds(sf.frame.utime);
    if (sf.truth.rope_present) {
      write_track_line(truth_file.out, stamp, sf.truth.nodes);
      synthetic::write_occlusion_line(occlusion_file.out, sf);
      truth.push_back({stamp, sf.truth.nodes});
      occlusion.push_back(sf.truth.occluded_fraction);
    }
    if (r.has_state) {
      write_track_line(track.out, stamp, r.nodes);
      tracked.push_back({stamp, r.nodes});
    }
    if (overlay_every > 0 && i % overlay_every == 0) {
      const std::string path = out_dir + "/overlay_" + std::to_string(1000 + i).substr(1) + ".png";
      OverlayInput in{r.nodes, r.node_visible,
                      r.cloud, to_string(r.status),
                      i,       static_cast<double>(sf.frame.utime - first_utime) * 1e-6};
      errno = 0;
      if (!cv::imwrite(path, draw_overlay(sf.frame, in))) {
        throw std::runtime_error("cannot write to " + path + errno_suffix("OpenCV could not write the PNG"));
      }
      ++overlays;
    }
  }
  for (DemoFile* f : {&track, &truth_file, &occlusion_file}) f->close();
  std::cout << "scene " << scene.name() << ": " << scene.description() << "\n" << format_summary(summary) << "\n";
  const auto ev = evaluate_track(truth, tracked, occlusion);
  std::printf("evaluation (%d frames with truth and state):\n", ev.matched_frames);
  std::printf("  node error   mean %.2f  median %.2f  p95 %.2f  max %.2f mm\n", ev.node.mean * 1e3,
              ev.node.median * 1e3, ev.node.p95 * 1e3, ev.node.max * 1e3);
  std::printf("  curve error  mean %.2f  median %.2f  p95 %.2f  max %.2f mm\n", ev.curve.mean * 1e3,
              ev.curve.median * 1e3, ev.curve.p95 * 1e3, ev.curve.max * 1e3);
  if (ev.node_occluded.frames > 0) {
    std::printf("  occluded >30%%: %d frames, node error mean %.2f  p95 %.2f mm\n", ev.node_occluded.frames,
                ev.node_occluded.mean * 1e3, ev.node_occluded.p95 * 1e3);
  }
  // summary.json: the run in one machine-readable file.
  DemoFile json(out_dir + "/summary.json");
  json.out << "{\n  \"scene\": " << json_string(scene.name())
           << ",\n  \"description\": " << json_string(scene.description()) << ",\n  \"frames\": " << summary.frames
           << ",\n  \"status\": {";
  for (int s = 0; s < 5; ++s) {
    json.out << (s ? ", " : "") << json_string(to_string(static_cast<tracker::TrackingStatus>(s))) << ": "
             << summary.status_counts[static_cast<size_t>(s)];
  }
  json.out << "},\n  \"stage_ms\": {";
  for (size_t k = 0; k < summary.stage_order.size(); ++k) {
    const auto& v = summary.stage_ms.at(summary.stage_order[k]);
    char text[96];
    std::snprintf(text, sizeof text, "{\"median\": %.4f, \"p99\": %.4f}", percentile(v, 0.5), percentile(v, 0.99));
    json.out << (k ? ", " : "") << json_string(summary.stage_order[k]) << ": " << text;
  }
  json.out << "},\n  \"evaluation\": " << evaluation_json(ev, "  ") << ",\n  \"files\": {\"track\": \"track.txt\", "
           << "\"truth\": \"groundtruth.txt\", \"occlusion\": \"groundtruth_occlusion.txt\", \"overlays\": " << overlays
           << "}\n}\n";
  json.close();
  std::printf("wrote %s/track.txt, groundtruth.txt, groundtruth_occlusion.txt, summary.json and %d overlay PNGs\n",
              out_dir.c_str(), overlays);
  return 0;
}

const CommandRegistration registration{
    "demo", "the whole pipeline on a synthetic scene with occlusion: overlays, track, evaluation", [](CLI::App& sub) {
      auto scene = std::make_shared<std::string>("arm_over");
      auto out = std::make_shared<std::string>("ropetrack-demo");
      auto config = std::make_shared<std::string>();
      auto sets = std::make_shared<std::vector<std::string>>();
      auto every = std::make_shared<int>(30);
      sub.add_option("--scene", *scene, "synthetic scene (see `ropetrack synth --list`)");
      sub.add_option("--out", *out, "output folder");
      sub.add_option("--config", *config, "YAML config file");
      sub.add_option("--set", *sets, "key=value config overrides");
      sub.add_option("--overlay-every", *every, "write an overlay PNG every n frames (0: none)");
      return [=]() { return run_demo(*scene, *out, *config, *sets, *every); };
    }};

}  // namespace
}  // namespace ropetrack::commands
