// Front-end benchmark: segmentation, foreground mask, recovery and downsampling per 640x480 frame
// of a synthetic scene with an occluder (frames are rendered before timing).
#include <chrono>
#include <vector>

#include "ropetrack/estimator/perception/front_end.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "command.hpp"
#include "ropetrack/estimator/statistics.hpp"

namespace ropetrack::commands {
namespace {

struct Timer : perception::FrontEndStageHook {
  std::array<std::chrono::steady_clock::time_point, 4> start{};
  std::array<std::vector<double>, 4> ms;
  void begin(int s) override { start[static_cast<size_t>(s)] = std::chrono::steady_clock::now(); }
  void end(int s) override {
    ms[static_cast<size_t>(s)].push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start[static_cast<size_t>(s)])
            .count());
  }
};

std::vector<BenchRow> bench_front_end(const BenchOptions& options) {
  const auto scene = synthetic::Scene::make(options.scene.empty() ? "arm_over" : options.scene);
  std::vector<RgbdFrame> frames;
  const int n = std::min(scene.frame_count(), std::max(options.frames, scene.background_frames() + 10));
  for (int i = 0; i < n; ++i) frames.push_back(scene.render(i).frame);
  perception::PerceptionOptions po;
  po.background.frames = scene.background_frames();
  perception::PerceptionFrontEnd fe(po);
  Timer timer;
  std::vector<double> total, points;
  // Repeat the scene until `frames` frames past the background have been timed.
  int timed = 0;
  for (int pass = 0; timed < options.frames; ++pass) {
    if (pass > 0) fe = perception::PerceptionFrontEnd(po);
    for (const auto& f : frames) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = fe.process(f, &timer);
      const auto t1 = std::chrono::steady_clock::now();
      if (r.status != perception::FrontEndStatus::kOk) continue;
      total.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      points.push_back(r.cloud.size());
      if (++timed >= options.frames) break;
    }
  }
  std::vector<BenchRow> rows;
  for (size_t s = 0; s < 4; ++s) {
    rows.push_back(
        {perception::kFrontEndStageNames[s], percentile(timer.ms[s], 0.5), percentile(timer.ms[s], 0.99), ""});
  }
  rows.push_back({"front end total", percentile(total, 0.5), percentile(total, 0.99),
                  std::to_string(timed) + " frames of " + scene.name() + ", 640x480, median cloud " +
                      std::to_string(static_cast<int>(percentile(points, 0.5))) + " points"});
  return rows;
}

const BenchRegistration registration{"front_end", "perception front end per 640x480 frame", bench_front_end};

}  // namespace
}  // namespace ropetrack::commands
