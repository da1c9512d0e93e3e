// `ropetrack register --cloud FILE --nodes FILE [--config FILE] [--set key=value ...]`: SPR alone
// (plus the inextensibility post-processing unless --no-postprocess) on a point cloud and initial
// nodes, printing the registered nodes as xyz text. Calls the same library function as the
// tracker (RopeRegistration::register_frame), so the printed nodes are the library's, bit for bit.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>

#include "ropetrack/formats/point_file.hpp"
#include "ropetrack/estimator/registration/registration.hpp"
#include "command.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/offline/output_files.hpp"

namespace ropetrack::commands {
using ropetrack::config::load_config;
using ropetrack::config::RopetrackConfig;
using ropetrack::formats::read_point_file;
using ropetrack::formats::write_xyz;
using ropetrack::offline::check_outputs;

namespace {

struct RegisterArgs {
  std::string cloud, nodes, config, output;
  std::vector<std::string> sets;
  bool no_postprocess = false;
  bool verbose = false;
  double length = 0.0;
  int num_nodes = 50;
};

int run_register(const RegisterArgs& a) {
  // Before any work: an output that is an input, or a FIFO, is refused by name.
  if (!a.output.empty()) {
    check_outputs({{a.cloud, false, "--cloud"}, {a.nodes, false, "--nodes"}, {a.config, false, "--config"}},
                  {{a.output, "--output"}});
  }
  // One registration from a given prior, not a track: its own structure priors, which the file
  // and --set override (registration::single_registration_defaults()).
  RopetrackConfig defaults;
  defaults.tracker.registration = registration::single_registration_defaults();
  const RopetrackConfig config = load_config(a.config, a.sets, nullptr, defaults);
  registration::RegistrationOptions options = config.tracker.registration;
  const double length = a.length > 0 ? a.length : config.tracker.rope.length;
  // As in the tracker: the cloud is taken as given (the tracker corrects the surface to the
  // centreline itself, before registration), so SPR's own surface offset is off.
  options.spr.surface_offset = 0.0;
  if (a.no_postprocess) options.postprocess.enabled = false;
  const Eigen::MatrixX3d cloud = read_point_file(a.cloud);
  registration::RopeRegistration registration(options);
  Eigen::MatrixX3d nodes;
  registration::RegistrationStatus status;
  if (a.nodes.empty()) {
    // No initial nodes: the automatic initialisation the tracker runs on its first frame.
    const registration::InitResult init = registration.initialize(cloud, a.num_nodes);
    status = init.status;
    nodes = init.nodes;
    if (a.verbose) std::fprintf(stderr, "initialised %d nodes, rope length %.6f m\n", a.num_nodes, init.length);
  } else {
    const Eigen::MatrixX3d prior = read_point_file(a.nodes);
    const registration::RegistrationResult r = registration.register_frame(cloud, prior, length);
    status = r.status;
    nodes = r.nodes;
    if (a.verbose) {
      std::fprintf(stderr,
                   "%ld points (%d non-finite dropped), %ld nodes: %d iterations, sigma %.3f mm, objective %.6g, "
                   "mean node move %.3f mm, E-step kept %.1f%% of the terms\n",
                   static_cast<long>(cloud.rows()), r.spr.dropped_points, static_cast<long>(prior.rows()),
                   r.spr.iterations, std::sqrt(r.spr.sigma2) * 1e3, r.spr.objective, r.spr.mean_node_move * 1e3,
                   100 * r.spr.e_step_term_fraction);
      if (options.postprocess.enabled && status == registration::RegistrationStatus::kOk)
        std::fprintf(stderr,
                     "post-processing to L = %.6f m: refinement moved nodes by max %.3f mm, mean %.3f mm "
                     "(%d Ceres iterations), segment length error %.2e m\n",
                     r.length, r.refine.max_move * 1e3, r.refine.mean_move * 1e3, r.refine.ceres_iterations,
                     r.refine.max_length_error);
    }
  }
  if (status != registration::RegistrationStatus::kOk) {
    std::fprintf(stderr, "ropetrack register: status %s (no nodes written)\n", registration::to_string(status));
    return 2;
  }
  if (a.output.empty()) {
    write_xyz(std::cout, nodes);
    std::cout.flush();
  } else {
    std::ofstream out(a.output);
    if (!out) throw std::runtime_error(a.output + ": cannot open for writing: " + std::strerror(errno));
    write_xyz(out, nodes);
    out.close();
    if (!out) throw std::runtime_error("cannot write to " + a.output + ": " + std::strerror(errno ? errno : EIO));
  }
  return 0;
}

const CommandRegistration registration{
    "register", "SPR registration of initial nodes to a point cloud (xyz / PLY / PCD ASCII); prints xyz nodes",
    [](CLI::App& sub) {
      auto a = std::make_shared<RegisterArgs>();
      sub.add_option("--cloud", a->cloud, "point cloud: xyz text (one 'x y z' per line), PLY or PCD ASCII, metres")
          ->required();
      sub.add_option("--nodes", a->nodes,
                     "initial nodes (the prior), same formats; omit to run the automatic initialisation");
      sub.add_option("--config", a->config,
                     "YAML config (the project's format; registration.* and rope.length are used; "
                     "registration.spr.lambda and tau default to 3e4 here, 1000 in the tracker)");
      sub.add_option("--set", a->sets, "key=value override, e.g. registration.spr.beta=0.08 (repeatable)");
      sub.add_flag("--no-postprocess", a->no_postprocess,
                   "print SPR's raw nodes (no spline / inextensibility refinement)");
      sub.add_option("--length", a->length,
                     "rope length for the refinement, m (default: the config's rope.length, "
                     "else the length of SPR's registered nodes)");
      sub.add_option("--num-nodes", a->num_nodes, "nodes to place when --nodes is omitted")
          ->check(CLI::Range(2, 100000));
      sub.add_option("-o,--output", a->output, "write the nodes here instead of stdout");
      sub.add_flag("-v,--verbose", a->verbose, "iterations, sigma and refinement figures on stderr");
      return [a]() { return run_register(*a); };
    }};

}  // namespace
}  // namespace ropetrack::commands
