#include "ropetrack/estimator/tracker/tracker_config.hpp"

namespace ropetrack::tracker {

bool TrackingExperiments::check_fields(std::string* error) const {
  if (reinit_max_height > 0 && !reinit_keeps_rope) {
    if (error) *error = "reinit_max_height: applies only with reinit_keeps_rope";
    return false;
  }
  return true;
}

bool TrackingOptions::check_fields(std::string* error) const {
  auto fail = [&](const char* message) {
    if (error) *error = message;
    return false;
  };
  if (visibility_radius > gate_distance) return fail("visibility_radius: must not exceed gate_distance");
  if (support_radius > gate_distance) return fail("support_radius: must not exceed gate_distance");
  if (lost_distance > gate_distance) return fail("lost_distance: must not exceed gate_distance");
  if (min_points > init_min_points) return fail("min_points: must not exceed init_min_points");
  return true;
}

}  // namespace ropetrack::tracker
