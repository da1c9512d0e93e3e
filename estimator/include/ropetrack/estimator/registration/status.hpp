#pragma once
// Outcome of a registration stage. Degenerate input yields a status, never garbage nodes: the
// tracker holds the previous state or re-initialises on anything but kOk.
namespace ropetrack::registration {

enum class RegistrationStatus {
  kOk = 0,
  kTooFewPoints,  ///< fewer finite cloud points than the options' minimum
  kSingleBlob,  ///< the cloud is one compact blob, not a rope (too small an extent)
  kInvalidNodes,  ///< prior/input nodes non-finite, duplicated, or too few
  kDiverged,  ///< cloud far from the prior, or the result left the cloud / went non-finite
  kInvalidOptions,  ///< options out of range (see is_valid)
  kPostprocessFailed  ///< spline resampling or the inextensibility refinement failed
};

/// Stable lower-case name, e.g. "too_few_points".
const char* to_string(RegistrationStatus status);

}  // namespace ropetrack::registration
