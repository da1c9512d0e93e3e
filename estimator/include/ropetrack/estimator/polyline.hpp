#pragma once
// Distance from a point to a polyline (the rope's nodes joined by segments), used by the tracker's
// fit test and pruning, the rope-like cluster test, and the evaluation.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace ropetrack {

/// Shortest distance from `p` to the segments of `line` (rows are points); to the point itself for
/// a one-point line, infinity for an empty one.
template <class Line>
double distance_to_polyline(const Eigen::Vector3d& p, const Line& line) {
  const Eigen::Index n = line.rows();
  if (n == 1) return (line.row(0).transpose() - p).norm();
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const Eigen::Vector3d a = line.row(i).transpose();
    const Eigen::Vector3d ab = line.row(i + 1).transpose() - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab - p).squaredNorm());
  }
  return std::sqrt(best);
}

}  // namespace ropetrack
