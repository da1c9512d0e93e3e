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
  Eigen::MatrixX3d nodes;        ///< final nodes (post-processed when enabled), M × 3
  Eigen::MatrixX3d spr_nodes;    ///< SPR's raw output
  SprResult spr;                 ///< iterations, σ², objective, ... (spr.nodes == spr_nodes)
  RefineResult refine;           ///< how much the inextensibility refinement moved the nodes
  double length = 0;             ///< rope length L used by the refinement, m
  RegistrationStatus status = RegistrationStatus::kOk;
};

class RopeRegistration {
 public:
  explicit RopeRegistration(RegistrationOptions options = {});
  const RegistrationOptions& options() const { return options_; }

  /// One frame: SPR from `prior_nodes`, then post-processing to `rope_length` (m; ≤ 0: the
  /// options' rope_length, else the prior's polyline length). On failure `nodes` = the prior.
  RegistrationResult register_frame(const Eigen::MatrixX3d& cloud, const Eigen::MatrixX3d& prior_nodes,
                                    double rope_length = 0.0, const SprVisibility* visibility = nullptr);

  /// First frame: nodes and L from the cloud alone (InitResult::length is the configured
  /// rope_length when that is > 0).
  InitResult initialize(const Eigen::MatrixX3d& cloud, int n_nodes) const;

 private:
  RegistrationOptions options_;
  SprRegistration spr_;
  InextensibleRefiner refiner_;
};

}  // namespace ropetrack::registration
