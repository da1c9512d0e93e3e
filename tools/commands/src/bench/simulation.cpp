// Simulation benchmark: RopeSim (Bullet capsule rope, N = 50, on the table) + controller for one
// camera frame (33 ms of sim time), single thread, tracking an S-shaped rope that slides to and fro
// across the table at up to 0.3 m/s. Rows for FL at the default sub-steps and at 1, and FL/PD at 4×
// the sub-steps (PD diverges at the default step). The note gives the sub-step count and the split:
// inverse dynamics (MultiBodyTree RNEA, mass matrix, Jacobians, node kinematics), the implicit-PD
// solve, and Bullet's step (collision, contact solve, integration).
#include <cmath>
#include <cstdio>
#include <ctime>
#include <vector>

#include "ropetrack/estimator/simulation/rope_sim.hpp"
#include "command.hpp"
#include "ropetrack/estimator/statistics.hpp"

namespace ropetrack::commands {
namespace {

// CPU time of this thread, ms: on a shared, loaded machine the wall-clock median includes time the
// thread spent waiting for a core; the CPU figure does not.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

Eigen::MatrixX3d s_curve(int num_links, double link_length, double amplitude, double height, double shift_y) {
  Eigen::MatrixX3d nodes(num_links + 1, 3);
  Eigen::Vector3d p(-0.5, shift_y, height);
  nodes.row(0) = p.transpose();
  for (int k = 0; k < num_links; ++k) {
    const double heading = amplitude * std::sin(2 * M_PI * (k + 0.5) / num_links);
    p += link_length * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
    nodes.row(k + 1) = p.transpose();
  }
  return nodes;
}

BenchRow bench_law(simulation::ControlLaw law, int substeps, int frames) {
  simulation::RopeSimOptions options;
  options.substeps_per_frame = substeps;
  simulation::ControllerOptions controller;
  controller.law = law;
  simulation::RopeSim sim(options, controller, Eigen::Isometry3d::Identity());
  const int n = options.num_links;
  const double L = options.link_length();
  sim.reset(s_curve(n, L, 0.6, options.radius, 0));
  sim.set_measure_timings(true);
  std::vector<double> total, id, implicit, bullet, cpu;
  const int warmup = 30;
  int64_t utime = 0;
  for (int f = 0; f < warmup + frames; ++f) {
    utime += 33333;
    const double t = f / 30.0;
    const double shift = 0.1 * std::sin(2 * M_PI * t / 2.0);  // peak speed 0.31 m/s
    const Eigen::MatrixX3d target = s_curve(n, L, 0.6, options.radius, shift);
    const double cpu_start = thread_cpu_ms();
    sim.step(target, {}, utime);
    const double cpu_ms = thread_cpu_ms() - cpu_start;
    if (f < warmup) continue;
    cpu.push_back(cpu_ms);
    const auto& timings = sim.last_timings();
    total.push_back(timings.total_ms);
    id.push_back(timings.inverse_dynamics_ms);
    implicit.push_back(timings.implicit_solve_ms);
    bullet.push_back(timings.bullet_step_ms);
  }
  const double median = percentile(total, 0.5);
  char note[320];
  std::snprintf(note, sizeof note,
                "substeps=%d (h=%.1f ms); thread CPU median %.3f ms; median split: inverse dynamics "
                "%.3f ms (%.0f%%), implicit PD %.3f ms, Bullet step %.3f ms",
                substeps, 1e3 * options.time_step(), percentile(cpu, 0.5), percentile(id, 0.5),
                100.0 * percentile(id, 0.5) / median, percentile(implicit, 0.5), percentile(bullet, 0.5));
  const char* law_name = law == simulation::ControlLaw::kFeedbackLinearization ? "FL" : "PD";
  char name[96];
  std::snprintf(name, sizeof name, "sim+%s per frame, N=50, %d substeps", law_name, substeps);
  return {name, median, percentile(total, 0.99), note};
}

std::vector<BenchRow> bench_simulation(const BenchOptions& options) {
  const int frames = std::max(10, options.frames);
  const int substeps = simulation::RopeSimOptions{}.substeps_per_frame;
  return {bench_law(simulation::ControlLaw::kFeedbackLinearization, substeps, frames),
          bench_law(simulation::ControlLaw::kFeedbackLinearization, 1, frames),
          bench_law(simulation::ControlLaw::kFeedbackLinearization, 4 * substeps, frames),
          bench_law(simulation::ControlLaw::kPd, 4 * substeps, frames)};
}

const BenchRegistration kRegistration{
    "simulation", "RopeSim + FL/PD controller per camera frame (N = 50, 33 ms of sim time)", bench_simulation};

}  // namespace
}  // namespace ropetrack::commands
