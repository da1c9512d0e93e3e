#pragma once
// The registration stage as the tracker and `ropetrack register` use it: SPR warm-started from the
// prior, then (optionally) spline resampling + Ceres inextensibility; initialisation from a cloud.
// Config keys: registration.spr.*, registration.postprocess.*, registration.init.*.
#include <string>

#include <Eigen/Core>

#include "ropetrack/estimator/params.hpp"
#include "ropetrack/estimator/registration/initialization.hpp"
#include "ropetrack/estimator/registration/postprocess.hpp"
#include "ropetrack/estimator/registration/spr.hpp"
#include "ropetrack/estimator/registration/status.hpp"

namespace ropetrack::registration {

struct RegistrationOptions {
  SprOptions spr;
  PostprocessOptions postprocess;
  InitOptions init;

  template <class V>
  void visit(V& v) {
    v.section("spr", spr);
    v.section("postprocess", postprocess);
    v.section("init", init);
  }
  bool is_valid(std::string* error = nullptr) const { return validate_options(*this, error); }
};

struct RegistrationResult {
  Eigen::MatrixX3d nodes;  ///< final nodes (post-processed when enabled), M × 3
  Eigen::MatrixX3d spr_nodes;  ///< SPR's raw output
  SprResult spr;  ///< iterations, σ², objective, ... (spr.nodes == spr_nodes)
  RefineResult refine;  ///< how much the inextensibility refinement moved the nodes
  double length = 0;  ///< rope length L used by the refinement, m
  RegistrationStatus status = RegistrationStatus::kOk;
};

/// One registration from a given prior, not a frame-to-frame track (`ropetrack register`): the
/// structure priors between the tracker's (λ = τ = 1000 m⁻², tracker_config.hpp) and SPR's cold
/// start (1e6). From a 16 mm-perturbed prior with a third of the rope hidden, 1000 lets the
/// hidden part drift as σ shrinks (worst of 16 drawn ropes 62 mm), 3e4 holds it (14 mm), and
/// the visible rope's wrong prior shape is still corrected (worst 5.5 mm; 1e6: 7.8 mm);
/// tests/estimator/registration/single_registration_test.cpp, docs/spr.md "Defaults and why".
inline RegistrationOptions single_registration_defaults() {
  RegistrationOptions r;
  r.spr.lambda = 3e4;
  r.spr.tau = 3e4;
  return r;
}

class RopeRegistration {
 public:
  explicit RopeRegistration(RegistrationOptions options = {});
  const RegistrationOptions& options() const { return options_; }

  /// One frame: SPR from `prior_nodes`, then post-processing to `rope_length` (m; ≤ 0: the
  /// options' rope_length, else the length of SPR's nodes: the cloud's where it is seen, the
  /// prior's shape where it is not; a perturbed prior's own polyline is longer or shorter than
  /// the rope). On failure `nodes` = the prior.
  /// `pins`: points held by grippers (point_pin.hpp), kept at them by SPR and the refinement.
  RegistrationResult register_frame(const Eigen::MatrixX3d& cloud, const Eigen::MatrixX3d& prior_nodes,
                                    double rope_length = 0.0, const SprVisibility* visibility = nullptr,
                                    const std::vector<PointPin>* pins = nullptr);

  /// First frame: nodes and L from the cloud alone (InitResult::length is the configured
  /// rope_length when that is > 0).
  InitResult initialize(const Eigen::MatrixX3d& cloud, int n_nodes) const;

 private:
  RegistrationOptions options_;
  SprRegistration spr_;
  InextensibleRefiner refiner_;
};

}  // namespace ropetrack::registration
