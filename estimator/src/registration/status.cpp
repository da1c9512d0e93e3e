#include "ropetrack/estimator/registration/status.hpp"

namespace ropetrack::registration {

const char* to_string(RegistrationStatus status) {
  switch (status) {
    case RegistrationStatus::kOk: return "ok";
    case RegistrationStatus::kTooFewPoints: return "too_few_points";
    case RegistrationStatus::kSingleBlob: return "single_blob";
    case RegistrationStatus::kInvalidNodes: return "invalid_nodes";
    case RegistrationStatus::kDiverged: return "diverged";
    case RegistrationStatus::kInvalidOptions: return "invalid_options";
    case RegistrationStatus::kPostprocessFailed: return "postprocess_failed";
  }
  return "unknown";
}

}  // namespace ropetrack::registration
