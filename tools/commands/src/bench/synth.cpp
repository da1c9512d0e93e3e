// Benchmark "synth": time to render one synthetic RGB-D frame (ray casting, noise, ground truth).
#include <algorithm>
#include <chrono>
#include <string>

#include "ropetrack/synthetic/scene.hpp"
#include "command.hpp"
#include "ropetrack/estimator/statistics.hpp"

namespace ropetrack::commands {
namespace {

const BenchRegistration kSynthBench(
    "synth", "render time per synthetic frame (default scene arm_over)", [](const BenchOptions& options) {
      const std::string name = options.scene.empty() ? "arm_over" : options.scene;
      const synthetic::Scene scene = synthetic::Scene::make(name);
      std::vector<double> ms;
      const int frames = std::max(1, options.frames);
      for (int i = 0; i < frames; ++i) {
        const int index = i % scene.frame_count();
        const auto t0 = std::chrono::steady_clock::now();
        const synthetic::SceneFrame frame = scene.render(index);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      return std::vector<BenchRow>{{"synth.render", percentile(ms, 0.5), percentile(ms, 0.99),
                                    "scene " + name + ", " + std::to_string(frames) + " frames"}};
    });

}  // namespace
}  // namespace ropetrack::commands
