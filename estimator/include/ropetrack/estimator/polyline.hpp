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

/// distance_to_polyline for many points against one polyline: the segments are laid out once as
/// arrays (structure of arrays) with each segment's 1/|ab|², so the per-point loop over segments
/// vectorises. The same distance as distance_to_polyline up to rounding (a multiplication by the
/// reciprocal instead of a division).
class PolylineDistance {
 public:
  template <class Line>
  explicit PolylineDistance(const Line& line) {
    const Eigen::Index n = line.rows();
    single_ = n == 1;
    if (single_) {
      point_ = line.row(0).transpose();
      return;
    }
    const Eigen::Index segments = std::max<Eigen::Index>(n - 1, 0);
    for (auto* a : {&ax_, &ay_, &az_, &bx_, &by_, &bz_, &inv_len2_, &t_}) a->resize(segments);
    for (Eigen::Index i = 0; i < segments; ++i) {
      const Eigen::Vector3d a = line.row(i).transpose();
      const Eigen::Vector3d ab = line.row(i + 1).transpose() - a;
      ax_[i] = a.x(), ay_[i] = a.y(), az_[i] = a.z();
      bx_[i] = ab.x(), by_[i] = ab.y(), bz_[i] = ab.z();
      const double len2 = ab.squaredNorm();
      inv_len2_[i] = len2 > 0 ? 1.0 / len2 : 0.0;  // a zero-length segment: t = 0, its start point
    }
  }

  /// Not thread-safe (one scratch array per object): one object per thread.
  double operator()(const Eigen::Vector3d& p) const {
    if (single_) return (point_ - p).norm();
    if (inv_len2_.size() == 0) return std::numeric_limits<double>::infinity();
    const double px = p.x(), py = p.y(), pz = p.z();
    // Eigen's packet maths (SSE2 min/max) where a plain loop's clamps stop the auto-vectoriser.
    t_ = (((px - ax_) * bx_ + (py - ay_) * by_ + (pz - az_) * bz_) * inv_len2_).max(0.0).min(1.0);
    const double best =
        ((ax_ + t_ * bx_ - px).square() + (ay_ + t_ * by_ - py).square() + (az_ + t_ * bz_ - pz).square()).minCoeff();
    return std::sqrt(best);
  }

 private:
  bool single_ = false;
  Eigen::Vector3d point_ = Eigen::Vector3d::Zero();
  Eigen::ArrayXd ax_, ay_, az_, bx_, by_, bz_, inv_len2_;
  mutable Eigen::ArrayXd t_;
};

}  // namespace ropetrack
