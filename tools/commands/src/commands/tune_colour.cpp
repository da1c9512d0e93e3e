// `ropetrack tune-colour --source URI [--config FILE] [--set k=v] [--max-frames N]`: proposes
// perception.segmentation ranges from a recording with the rope in view (docs/design.md, "A rope
// of another colour"): the colours of what is in front of the background, over every frame.
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli_checks.hpp"
#include "command.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/estimator/perception/colour_survey.hpp"
#include "ropetrack/estimator/perception/front_end.hpp"

namespace ropetrack::commands {
using ropetrack::config::load_config;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;

namespace {

std::string percent(double share) { return std::to_string(static_cast<int>(std::lround(100.0 * share))) + " %"; }

const CommandRegistration registration{
    "tune-colour", "propose perception.segmentation ranges from a recording with the rope in view", [](CLI::App& sub) {
      struct Args {
        std::string source, config;
        std::vector<std::string> sets;
        SourceOptions source_options;
        int64_t max_frames = 300;
      };
      auto a = std::make_shared<Args>();
      sub.add_option("--source", a->source,
                     "source URI (a recording, or a camera) with the rope in view after the background")
          ->required();
      sub.add_option("--config", a->config,
                     "YAML config file (its perception section: the background and the current ranges)");
      sub.add_option("--set", a->sets, "key=value config overrides");
      sub.add_option("--camera-info", a->source_options.camera_info_path,
                     "openni, oni:, freenect: ROS camera_info YAML");
      sub.add_option("--max-frames", a->max_frames, "frames to read, background included (0: all)")
          ->check(non_negative());
      return [a]() {
        cv::setNumThreads(1);
        const auto config = load_config(a->config, a->sets);
        const perception::SegmentationOptions& current = config.tracker.perception.segmentation;
        auto source = open_source(a->source, a->source_options);
        perception::PerceptionFrontEnd front(config.tracker.perception);
        perception::ColourHistogram histogram;
        RgbdFrame frame;
        int64_t read = 0, surveyed = 0;
        while (a->max_frames == 0 || read < a->max_frames) {
          const SourceStatus s = source->read(frame);
          if (s == SourceStatus::kEndOfStream) break;
          if (s != SourceStatus::kFrame) continue;
          ++read;
          if (front.process(frame).status != perception::FrontEndStatus::kOk) continue;
          histogram.add(frame.bgr, front.background().raw_foreground(), front.rope_mask());
          ++surveyed;
        }
        if (surveyed == 0) {
          std::cerr << "ropetrack tune-colour: " << a->source << ": no frame after the background (" << read
                    << " frames read; the first perception.background frames are the empty table)\n";
          return 1;
        }
        const perception::ColourSurvey survey = histogram.survey(current);
        std::cout << "frames: " << surveyed << " after the background, of " << read << " read from " << a->source
                  << "\n"
                  << "foreground: " << survey.foreground_pixels << " pixels, " << survey.coloured_pixels
                  << " of them coloured (saturation >= 60, value >= 50); "
                  << (survey.foreground_pixels > 0 ? percent(static_cast<double>(survey.rope_colour_pixels) /
                                                             static_cast<double>(survey.foreground_pixels))
                                                   : std::string("0 %"))
                  << " in the current range (hue " << current.hue_min << ".." << current.hue_max
                  << ", saturation >= " << current.saturation_min << ")\n";
        if (survey.dominant_hues.empty()) {
          std::cerr << "ropetrack tune-colour: " << a->source << ": "
                    << (survey.foreground_pixels == 0
                            ? "nothing in front of the background: is the rope in view after the first frames?"
                            : "the foreground has no strong colour: a grey, black or white rope cannot be told apart "
                              "by colour")
                    << "\n";
          return 1;
        }
        std::cout << "hues of the foreground (OpenCV hue 0..179):";
        for (const perception::HueShare& h : survey.dominant_hues)
          std::cout << " " << h.hue_min << ".." << h.hue_max << " " << percent(h.share);
        std::cout << "\n";
        // One proposal per hue window, the largest first: a hand or an arm in view is foreground
        // too, and may be the largest; the rope is the one of its colour.
        for (size_t i = 0; i < survey.dominant_hues.size(); ++i) {
          const perception::HueShare& h = survey.dominant_hues[i];
          std::cout << "\n# " << (i == 0 ? "proposed" : "or") << ", if the rope is hue " << h.hue_min << ".."
                    << h.hue_max << " (it takes " << percent(h.proposed_share) << " of the coloured foreground):\n"
                    << "perception:\n  segmentation:\n    hue_min: " << h.proposed.hue_min
                    << "\n    hue_max: " << h.proposed.hue_max << "\n    saturation_min: " << h.proposed.saturation_min
                    << "\n";
        }
        return 0;
      };
    }};

}  // namespace
}  // namespace ropetrack::commands
