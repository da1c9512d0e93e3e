#include "ropetrack/estimator/registration/registration.hpp"

namespace ropetrack::registration {

RopeRegistration::RopeRegistration(RegistrationOptions options)
    : options_(std::move(options)), spr_(options_.spr), refiner_(options_.postprocess) {}

RegistrationResult RopeRegistration::register_frame(const Eigen::MatrixX3d& cloud, const Eigen::MatrixX3d& prior_nodes,
                                                    double rope_length, const SprVisibility* visibility,
                                                    const std::vector<PointPin>* pins) {
  RegistrationResult result;
  result.nodes = prior_nodes;
  if (!options_.is_valid()) {
    result.status = RegistrationStatus::kInvalidOptions;
    return result;
  }
  result.spr = spr_.register_nodes(cloud, prior_nodes, visibility, pins);
  result.spr_nodes = result.spr.nodes;
  result.status = result.spr.status;
  if (result.status != RegistrationStatus::kOk) return result;
  if (!options_.postprocess.enabled) {
    result.nodes = result.spr_nodes;
    return result;
  }
  const Eigen::MatrixX3d resampled = resample_equal_arc_length(
      result.spr_nodes, static_cast<int>(result.spr_nodes.rows()), options_.postprocess.spline_samples_per_segment);
  if (resampled.rows() != result.spr_nodes.rows()) {
    result.status = RegistrationStatus::kPostprocessFailed;
    return result;
  }
  result.length = rope_length > 0                        ? rope_length
                  : options_.postprocess.rope_length > 0 ? options_.postprocess.rope_length
                                                         : polyline_length(resampled);
  result.refine = refiner_.refine(resampled, result.length, pins);
  result.status = result.refine.status;
  if (result.status == RegistrationStatus::kOk) result.nodes = result.refine.nodes;
  return result;
}

InitResult RopeRegistration::initialize(const Eigen::MatrixX3d& cloud, int n_nodes) const {
  InitResult result = initialize_rope(cloud, n_nodes, options_.init);
  if (result.status == RegistrationStatus::kOk && options_.postprocess.rope_length > 0)
    result.length = options_.postprocess.rope_length;
  return result;
}

}  // namespace ropetrack::registration
