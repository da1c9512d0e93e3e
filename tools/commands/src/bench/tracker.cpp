// Whole-pipeline benchmark: Tracker::step per 640x480 frame (frames rendered before timing), with
// the per-stage split the tracker measures itself.
#include <map>
#include <vector>

#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "command.hpp"
#include "ropetrack/estimator/statistics.hpp"

namespace ropetrack::commands {
namespace {

std::vector<BenchRow> bench_tracker(const BenchOptions& options) {
  const auto scene = synthetic::Scene::make(options.scene.empty() ? "arm_over" : options.scene);
  std::vector<RgbdFrame> frames;
  for (int i = 0; i < scene.frame_count(); ++i) {
    synthetic::SceneFrame f = scene.render(i);
    if (options.grippers) f.frame.grippers = f.truth.grippers;
    frames.push_back(std::move(f.frame));
  }
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> ms;
  std::vector<double> points;
  int timed = 0;
  while (timed < options.frames) {
    tracker::Tracker tracker{tracker::TrackerConfig{}};
    for (const auto& f : frames) {
      const auto r = tracker.step(f);
      if (!r.has_state) continue;
      for (const auto& t : r.timings) {
        if (!ms.count(t.name)) order.push_back(t.name);
        ms[t.name].push_back(t.ms);
      }
      points.push_back(r.cloud.size());
      if (++timed >= options.frames) break;
    }
  }
  std::vector<BenchRow> rows;
  for (const auto& name : order) {
    std::string note;
    if (name == "total") {
      note = std::to_string(timed) + " tracked frames of " + scene.name() + ", 640x480, N=50, median cloud " +
             std::to_string(static_cast<int>(percentile(points, 0.5))) + " points" +
             (options.grippers ? ", with the hands as grippers" : "");
    }
    rows.push_back({name, percentile(ms[name], 0.5), percentile(ms[name], 0.99), note});
  }
  return rows;
}

const BenchRegistration registration{"tracker", "Tracker::step, the whole pipeline per 640x480 frame", bench_tracker};

}  // namespace
}  // namespace ropetrack::commands
