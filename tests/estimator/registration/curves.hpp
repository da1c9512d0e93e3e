#pragma once
// Test helpers: analytic rope shapes sampled by arc length, tube clouds around them, errors.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ropetrack::registration::test {

enum class Shape { kStraight, kU, kS, kSpiral, kGentle };
inline const char* shape_name(Shape s) {
  switch (s) {
    case Shape::kStraight: return "straight";
    case Shape::kU: return "U";
    case Shape::kS: return "S";
    case Shape::kSpiral: return "spiral";
    case Shape::kGentle: return "gentle";
  }
  return "?";
}

// Points equally spaced by arc length along a dense polyline (first = start).
inline Eigen::MatrixX3d resample_polyline(const Eigen::MatrixX3d& dense, double length, int n) {
  std::vector<double> arc(static_cast<size_t>(dense.rows()), 0.0);
  for (Eigen::Index i = 1; i < dense.rows(); ++i)
    arc[static_cast<size_t>(i)] = arc[static_cast<size_t>(i - 1)] + (dense.row(i) - dense.row(i - 1)).norm();
  Eigen::MatrixX3d out(n, 3);
  size_t k = 1;
  for (int j = 0; j < n; ++j) {
    const double s = length * j / (n - 1);
    while (k + 1 < arc.size() && arc[k] < s) ++k;
    const double f = (s - arc[k - 1]) / (arc[k] - arc[k - 1]);
    out.row(j) = dense.row(static_cast<Eigen::Index>(k - 1)) +
                 f * (dense.row(static_cast<Eigen::Index>(k)) - dense.row(static_cast<Eigen::Index>(k - 1)));
  }
  return out;
}

// A planar curve of the given arc length on a table-like plane in the camera frame (z ≈ 0.8 m,
// tilted 30° about x), sampled at n points equally spaced by arc length. `phase` shifts the shape.
inline Eigen::MatrixX3d make_curve(Shape shape, double length, int n, double phase = 0.0) {
  const int dense_n = 20000;
  Eigen::MatrixX3d dense(dense_n, 3);
  for (int i = 0; i < dense_n; ++i) {
    const double u = static_cast<double>(i) / (dense_n - 1);  // 0..1
    double x = 0, y = 0;
    switch (shape) {
      case Shape::kStraight:
        x = 1.5 * length * u;
        y = 0.02 * std::sin(phase);
        break;
      case Shape::kU: {
        const double r = 0.09, leg = (length - M_PI * r) / 2 + 0.01;  // trimmed by arc length
        const double total = 2 * leg + M_PI * r;
        const double s = u * total;
        if (s < leg) {
          x = leg - s;
          y = -r;
        } else if (s < leg + M_PI * r) {
          const double a = (s - leg) / r;
          x = -r * std::sin(a);
          y = -r * std::cos(a);
        } else {
          x = s - leg - M_PI * r;
          y = r;
        }
        break;
      }
      case Shape::kS:
        x = 1.2 * length * u;
        y = 0.09 * std::sin(2 * M_PI * x / 0.4 + phase);
        break;
      // Curvature radius above ~0.25 m, like the synthetic scenes' ropes.
      case Shape::kGentle:
        x = 1.2 * length * u;
        y = 0.06 * std::sin(2 * M_PI * x / 0.8 + phase);
        break;
      case Shape::kSpiral: {
        const double theta = 0.6 + 5.5 * M_PI * u;  // r from 4 cm, 6.5 cm between turns
        const double r = 0.04 + 0.065 * (theta - 0.6) / (2 * M_PI);
        x = r * std::cos(theta + phase);
        y = r * std::sin(theta + phase);
        break;
      }
    }
    dense.row(i) << x, y, 0.0;
  }
  Eigen::MatrixX3d curve = resample_polyline(dense, length, n);
  // Centre by the continuous curve's centroid (not the samples'), so that curves sampled with
  // different n coincide.
  curve.rowwise() -= resample_polyline(dense, length, 4001).colwise().mean();
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::MatrixX3d placed = (curve * tilt.transpose()).rowwise() + Eigen::RowVector3d(0.0, 0.05, 0.8);
  return placed;
}

// n_points on the surface of a tube of `radius` around the polyline `centre` (dense), uniformly in
// arc length (stratified), on the half facing the camera (origin) when visible_only; Gaussian noise added.
// Points whose arc position lies in [hide_from, hide_to] (fractions of the length) are omitted.
inline Eigen::MatrixX3d tube_cloud(const Eigen::MatrixX3d& centre, int n_points, double radius, double noise,
                                   unsigned seed, bool visible_only = true, double hide_from = 2.0,
                                   double hide_to = 2.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, noise);
  std::vector<double> arc(static_cast<size_t>(centre.rows()), 0.0);
  for (Eigen::Index i = 1; i < centre.rows(); ++i)
    arc[static_cast<size_t>(i)] = arc[static_cast<size_t>(i - 1)] + (centre.row(i) - centre.row(i - 1)).norm();
  const double length = arc.back();
  Eigen::MatrixX3d out(n_points, 3);
  int count = 0;
  // Stratified in arc length (like a voxel-downsampled cloud, not Poisson-clumped).
  for (int attempt = 0; count < n_points; ++attempt) {
    const double f = std::fmod((attempt + uni(rng)) / n_points, 1.0);
    const double angle = (uni(rng) - 0.5) * (visible_only ? M_PI : 2 * M_PI);
    const double jitter[3] = {gauss(rng), gauss(rng), gauss(rng)};
    if (f >= hide_from && f <= hide_to) continue;
    const double s = f * length;
    size_t k = 1;
    while (k + 1 < arc.size() && arc[k] < s) ++k;
    const double t = (s - arc[k - 1]) / (arc[k] - arc[k - 1]);
    const Eigen::Vector3d a = centre.row(static_cast<Eigen::Index>(k - 1)).transpose();
    const Eigen::Vector3d b = centre.row(static_cast<Eigen::Index>(k)).transpose();
    const Eigen::Vector3d p = a + t * (b - a);
    const Eigen::Vector3d tangent = (b - a).normalized();
    // Normal pointing at the camera, projected orthogonal to the tangent.
    Eigen::Vector3d toward = -p;
    toward -= toward.dot(tangent) * tangent;
    toward.normalize();
    const Eigen::Vector3d side = tangent.cross(toward);
    const Eigen::Vector3d q = p + radius * (std::cos(angle) * toward + std::sin(angle) * side) +
                              Eigen::Vector3d(jitter[0], jitter[1], jitter[2]);
    out.row(count++) = q.transpose();
  }
  return out;
}

inline double mean_node_error(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return (a - b).rowwise().norm().mean();
}
inline double max_node_error(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return (a - b).rowwise().norm().maxCoeff();
}
// Ordering-agnostic: the rope has no preferred end.
inline double mean_node_error_any_direction(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return std::min(mean_node_error(a, b), mean_node_error(a, b.colwise().reverse().eval()));
}
inline Eigen::VectorXd segment_lengths(const Eigen::MatrixX3d& nodes) {
  Eigen::VectorXd out(nodes.rows() - 1);
  for (Eigen::Index i = 0; i + 1 < nodes.rows(); ++i) out[i] = (nodes.row(i + 1) - nodes.row(i)).norm();
  return out;
}

}  // namespace ropetrack::registration::test
