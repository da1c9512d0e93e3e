// `ropetrack eval --truth groundtruth.txt --track FILE [--json]`: node and curve error, order flips,
// slip along the rope.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <filesystem>

#include "command.hpp"
#include "ropetrack/formats/input_file.hpp"
#include "ropetrack/offline/evaluation.hpp"
#include "ropetrack/offline/evaluation_plot.hpp"

namespace ropetrack::commands {
using ropetrack::formats::input_file_problem;
using ropetrack::formats::read_track_file;
using ropetrack::offline::ErrorSummary;
using ropetrack::offline::evaluate_track;
using ropetrack::offline::evaluation_json;
using ropetrack::offline::plot_evaluation;
using ropetrack::offline::read_occlusion_file;

namespace {

void print_summary(const char* name, const ErrorSummary& s) {
  std::printf("%-22s frames %5d  mean %6.2f  median %6.2f  p95 %6.2f  max %6.2f mm  <1cm %5.1f%%  <2cm %5.1f%%\n", name,
              s.frames, s.mean * 1e3, s.median * 1e3, s.p95 * 1e3, s.max * 1e3, 100 * s.under_1cm, 100 * s.under_2cm);
}

const CommandRegistration registration{
    "eval", "score a text track against ground truth (node and curve error, order flips, slip)", [](CLI::App& sub) {
      auto truth = std::make_shared<std::string>();
      auto track = std::make_shared<std::string>();
      auto occlusion = std::make_shared<std::string>();
      auto json = std::make_shared<bool>(false);
      auto plot = std::make_shared<std::string>();
      sub.add_option("--truth", *truth, "ground truth (text track, e.g. groundtruth.txt)")->required();
      sub.add_option("--track", *track, "tracked states (text track)")->required();
      sub.add_option("--occlusion", *occlusion, "occlusion file (default: groundtruth_occlusion.txt beside --truth)");
      sub.add_flag("--json", *json, "print JSON");
      sub.add_option("--plot", *plot,
                     "also draw node and curve error over time, occlusion beneath, as FILE.png (needs gnuplot)");
      return [=]() {
        const auto truth_frames = read_track_file(*truth);
        const auto track_frames = read_track_file(*track);
        if (truth_frames.empty()) throw std::runtime_error(*truth + ": no frames");
        if (!occlusion->empty()) {  // given: it must be there (the default beside --truth may be absent)
          if (const std::string problem = input_file_problem(*occlusion); !problem.empty())
            throw std::runtime_error(*occlusion + ": " + problem);
        }
        std::string occ_path = *occlusion;
        if (occ_path.empty())
          occ_path = (std::filesystem::path(*truth).parent_path() / "groundtruth_occlusion.txt").string();
        const auto occ = read_occlusion_file(occ_path);
        if (occ.empty()) {
          std::fprintf(
              stderr,
              "ropetrack eval: warning: no occlusion data (%s absent or empty): the occluded rows count no frame\n",
              occ_path.c_str());
        }
        std::vector<double> fractions(truth_frames.size(), 0.0);
        for (size_t i = 0, k = 0; i < truth_frames.size(); ++i) {
          while (k < occ.size() && occ[k].first < truth_frames[i].timestamp - 1e-4) ++k;
          if (k < occ.size() && std::abs(occ[k].first - truth_frames[i].timestamp) < 1e-4) fractions[i] = occ[k].second;
        }
        const auto ev = evaluate_track(truth_frames, track_frames, fractions);
        if (ev.matched_frames == 0) throw std::runtime_error(*track + ": no frame matches a ground-truth timestamp");
        if (!plot->empty())
          plot_evaluation(ev, *plot,
                          std::filesystem::path(*track).filename().string() + " against " +
                              std::filesystem::path(*truth).filename().string());
        if (*json) {
          std::printf("%s\n", evaluation_json(ev).c_str());
        } else {
          std::printf("matched %d frames (%d track frames without truth)\n", ev.matched_frames, ev.unmatched_frames);
          print_summary("node error", ev.node);
          print_summary("curve error", ev.curve);
          print_summary("node error, occl>30%", ev.node_occluded);
          print_summary("curve error, occl>30%", ev.curve_occluded);
          std::printf("%-22s frames %5d of %d (track node order reversed against the truth)\n", "order flips",
                      ev.order_flips, ev.matched_frames);
          print_summary("slip along the rope", ev.slip);
        }
        return 0;
      };
    }};

}  // namespace
}  // namespace ropetrack::commands
