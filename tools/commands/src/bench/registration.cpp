// Registration benchmark: one warm-started frame (SPR + spline resampling + Ceres refinement) of a
// slowly moving, gently curved 1 m rope seen as a noisy visible-surface tube (radius 5 mm), N = 50
// nodes, 1000 and 2000 points, single thread. The E-step and the Ceres refinement are also timed
// alone on each frame's data (the library itself has no clocks).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "ropetrack/estimator/registration/registration.hpp"
#include "command.hpp"
#include "ropetrack/estimator/statistics.hpp"

namespace ropetrack::commands {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
// This thread's CPU time, ms: unaffected by other processes competing for the cores.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// Centreline of frame f: y = 6 cm · sin(2πx/0.8 m + 0.02 f), 1 m of arc, on a plane tilted 30°
// about x at 0.8 m from the camera (the real ropes' curvature radius is ≥ 0.25 m).
Eigen::MatrixX3d centreline(int frame, int samples) {
  const int dense_n = 4000;
  std::vector<Eigen::Vector3d> dense(dense_n);
  std::vector<double> arc(dense_n, 0.0);
  for (int i = 0; i < dense_n; ++i) {
    const double x = 1.2 * i / (dense_n - 1);
    dense[static_cast<size_t>(i)] = {x, 0.06 * std::sin(2 * M_PI * x / 0.8 + 0.02 * frame), 0.0};
    if (i > 0)
      arc[static_cast<size_t>(i)] =
          arc[static_cast<size_t>(i - 1)] + (dense[static_cast<size_t>(i)] - dense[static_cast<size_t>(i - 1)]).norm();
  }
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::MatrixX3d out(samples, 3);
  size_t k = 1;
  for (int j = 0; j < samples; ++j) {
    const double s = 1.0 * j / (samples - 1);
    while (k + 1 < arc.size() && arc[k] < s) ++k;
    const double f = (s - arc[k - 1]) / (arc[k] - arc[k - 1]);
    const Eigen::Vector3d p = dense[k - 1] + f * (dense[k] - dense[k - 1]) - Eigen::Vector3d(0.5, 0.0, 0.0);
    out.row(j) = (tilt * p + Eigen::Vector3d(0.0, 0.05, 0.8)).transpose();
  }
  return out;
}

// `n` points on the camera-facing half of a 5 mm tube around `centre`, stratified along it, 1 mm noise.
Eigen::MatrixX3d tube(const Eigen::MatrixX3d& centre, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.001);
  Eigen::MatrixX3d out(n, 3);
  const Eigen::Index segments = centre.rows() - 1;
  for (int i = 0; i < n; ++i) {
    const double f = (i + uni(rng)) / n * static_cast<double>(segments);
    const Eigen::Index k = std::min<Eigen::Index>(static_cast<Eigen::Index>(f), segments - 1);
    const Eigen::Vector3d a = centre.row(k).transpose(), b = centre.row(k + 1).transpose();
    const Eigen::Vector3d p = a + (f - static_cast<double>(k)) * (b - a);
    const Eigen::Vector3d t = (b - a).normalized();
    Eigen::Vector3d toward = -p - (-p).dot(t) * t;
    toward.normalize();
    const double angle = (uni(rng) - 0.5) * M_PI;
    out.row(i) = (p + 0.005 * (std::cos(angle) * toward + std::sin(angle) * t.cross(toward)) +
                  Eigen::Vector3d(noise(rng), noise(rng), noise(rng)))
                     .transpose();
  }
  return out;
}

std::vector<BenchRow> bench_registration(const BenchOptions& options) {
  std::vector<BenchRow> rows;
  const registration::RegistrationOptions config;
  for (int points : {1000, 2000}) {
    std::mt19937 rng(42);
    registration::RopeRegistration reg(config);
    registration::SprEStep e_step;
    registration::InextensibleRefiner refiner(config.postprocess);
    Eigen::MatrixX3d state = centreline(0, 50);
    std::vector<double> frame_ms, frame_cpu_ms, e_step_us, e_scan_us, ceres_ms;
    long iterations = 0, ceres_iterations = 0;
    int failed = 0;
    const int warmup = 5;
    for (int f = 1; f <= options.frames + warmup; ++f) {
      const Eigen::MatrixX3d cloud = tube(centreline(f, 400), points, rng);
      const double cpu0 = thread_cpu_ms();
      const auto t0 = Clock::now();
      const registration::RegistrationResult r = reg.register_frame(cloud, state, 1.0);
      const double elapsed = ms_since(t0);
      const double cpu = thread_cpu_ms() - cpu0;
      if (r.status != registration::RegistrationStatus::kOk) {
        ++failed;
        continue;
      }
      state = r.nodes;
      if (f <= warmup) continue;
      frame_ms.push_back(elapsed);
      frame_cpu_ms.push_back(cpu);
      iterations += r.spr.iterations;
      ceres_iterations += r.refine.ceres_iterations;
      // The E-step alone, at this frame's final nodes and σ²: the full scan (first iteration of a
      // frame) and the iterations after it, which reuse the candidate lists.
      const auto t1 = Clock::now();
      e_step.run(cloud, r.spr_nodes, r.spr.sigma2, config.spr.outlier_weight, config.spr.e_step_epsilon);
      e_scan_us.push_back(ms_since(t1) * 1e3);
      const int reps = 5;
      const auto t3 = Clock::now();
      for (int k = 0; k < reps; ++k)
        e_step.run(cloud, r.spr_nodes, r.spr.sigma2, config.spr.outlier_weight, config.spr.e_step_epsilon, true);
      e_step_us.push_back(ms_since(t3) * 1e3 / reps);
      // The Ceres refinement alone on the same resampled chain.
      const Eigen::MatrixX3d resampled = registration::resample_equal_arc_length(r.spr_nodes, 50);
      const auto t2 = Clock::now();
      refiner.refine(resampled, 1.0);
      ceres_ms.push_back(ms_since(t2));
    }
    const double median = percentile(frame_ms, 0.5);
    char note[384];
    std::snprintf(note, sizeof note,
                  "%.1f iterations/frame, E-step %.0f us (first of a frame, full scan: %.0f us), Ceres refinement "
                  "%.2f ms (%.0f%% of the frame, %.1f Ceres iterations); CPU time/frame median %.3f ms%s",
                  static_cast<double>(iterations) / std::max<size_t>(frame_ms.size(), 1), percentile(e_step_us, 0.5),
                  percentile(e_scan_us, 0.5), percentile(ceres_ms, 0.5),
                  100.0 * percentile(ceres_ms, 0.5) / std::max(median, 1e-9),
                  static_cast<double>(ceres_iterations) / std::max<size_t>(frame_ms.size(), 1),
                  percentile(frame_cpu_ms, 0.5),
                  failed ? (", " + std::to_string(failed) + " frames failed").c_str() : "");
    rows.push_back(
        {"registration " + std::to_string(points) + " points, 50 nodes", median, percentile(frame_ms, 0.99), note});
  }
  return rows;
}

const BenchRegistration registration{
    "registration", "SPR + spline + Ceres per warm-started frame, 50 nodes, 1000/2000 points", bench_registration};

}  // namespace
}  // namespace ropetrack::commands
