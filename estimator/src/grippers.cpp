#include "ropetrack/estimator/grippers.hpp"

#include <algorithm>
#include <cmath>

namespace ropetrack {

GripperTimeline::Added GripperTimeline::add(const GripperSample& sample, int64_t now_utime) {
  const GripperState& s = sample.state;
  const double norm = s.orientation.coeffs().norm();
  if (!s.position.allFinite() || !s.orientation.coeffs().allFinite() || std::abs(norm - 1.0) > 1e-3) {
    return Added::kNotFinite;
  }
  if (now_utime != INT64_MAX && sample.utime > now_utime && sample.utime - now_utime > options_.max_future_us) {
    return Added::kFuture;
  }
  auto it = samples_.find(s.id);
  if (it == samples_.end()) {
    if (static_cast<int>(samples_.size()) >= options_.max_grippers) return Added::kTooManyGrippers;
    it = samples_.emplace(s.id, std::vector<GripperSample>{}).first;
  }
  std::vector<GripperSample>& list = it->second;
  if (!list.empty() && sample.utime <= list.back().utime) return Added::kOutOfOrder;
  if (list.size() >= options_.max_samples) list.erase(list.begin());
  list.push_back(sample);
  list.back().state.orientation.normalize();
  return Added::kAdded;
}

std::vector<GripperState> GripperTimeline::at(int64_t utime) const {
  std::vector<GripperState> out;
  for (const auto& [id, list] : samples_) {
    // The first sample after utime, and the one before it.
    const auto after = std::upper_bound(list.begin(), list.end(), utime,
                                        [](int64_t t, const GripperSample& s) { return t < s.utime; });
    if (after == list.begin()) continue;  // before its first sample: not known yet
    const GripperSample& a = *(after - 1);
    if (after == list.end()) {
      if (utime - a.utime <= options_.max_age_us) out.push_back(a.state);  // held after the last
      continue;
    }
    const GripperSample& b = *after;
    if (utime - a.utime > options_.max_age_us && b.utime - utime > options_.max_age_us) continue;  // a gap
    const double u = static_cast<double>(utime - a.utime) / static_cast<double>(b.utime - a.utime);
    GripperState s = a.state;
    s.position = (1.0 - u) * a.state.position + u * b.state.position;
    s.orientation = a.state.orientation.slerp(u, b.state.orientation);
    out.push_back(s);
  }
  return out;
}

}  // namespace ropetrack
