#pragma once
// Median / percentile of a set of durations, for bench tables and play's summary.
#include <algorithm>
#include <cmath>
#include <vector>

namespace ropetrack {

/// Nearest-rank percentile (q in [0, 1]) of `values`; 0 for an empty set.
inline double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<size_t>(std::ceil(q * static_cast<double>(values.size())));
  return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace ropetrack
