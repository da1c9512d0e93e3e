// The vectorised PolylineDistance against the plain per-segment distance_to_polyline.
#include <catch2/catch.hpp>

#include <random>

#include "ropetrack/estimator/polyline.hpp"

using namespace ropetrack;

TEST_CASE("PolylineDistance equals distance_to_polyline", "[core][polyline]") {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 0.3);
  for (const int nodes : {0, 1, 2, 3, 50}) {
    Eigen::MatrixX3d line(nodes, 3);
    for (int i = 0; i < nodes; ++i) line.row(i) << 0.02 * i + 0.01 * g(rng), 0.05 * g(rng), 0.01 * g(rng);
    if (nodes >= 3) line.row(2) = line.row(1);  // a zero-length segment
    const PolylineDistance distance(line);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d p(g(rng), g(rng), g(rng));
      const double expected = distance_to_polyline(p, line);
      if (nodes == 0) {
        CHECK(std::isinf(distance(p)));
      } else {
        CHECK(distance(p) == Approx(expected).epsilon(1e-12).margin(1e-15));
      }
    }
  }
  // On the line: zero; beside a segment's middle: the perpendicular distance.
  Eigen::MatrixX3d l(2, 3);
  l << 0, 0, 0, 1, 0, 0;
  const PolylineDistance d(l);
  CHECK(d(Eigen::Vector3d(0.5, 0, 0)) == 0.0);
  CHECK(d(Eigen::Vector3d(0.5, 0.2, 0)) == Approx(0.2));
  CHECK(d(Eigen::Vector3d(-0.3, 0.4, 0)) == Approx(0.5));  // beyond the end: to the end point
}
