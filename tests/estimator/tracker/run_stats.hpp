#pragma once
// Summaries of per-frame errors for the tracker tests.
#include <algorithm>
#include <vector>

namespace ropetrack::test {

inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

inline double p95(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<size_t>(0.95 * static_cast<double>(v.size() - 1))];
}

}  // namespace ropetrack::test
