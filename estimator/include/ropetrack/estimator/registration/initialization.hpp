#pragma once
// Automatic initialisation on the first frame where the rope is seen: order the cloud along the
// rope by geodesic distance (a k-nearest-neighbour graph joined by its minimum spanning tree, so
// gaps are bridged), from one end of the graph's longest shortest path to the other; average the
// points in arc-length bins to a centreline, fit a cubic spline, place N nodes at equal arc length
// and estimate the rope length L. Works for any non-crossing shape (straight, U, S, spiral).
#include <string>

#include <Eigen/Core>

#include "ropetrack/estimator/params.hpp"
#include "ropetrack/estimator/registration/status.hpp"

namespace ropetrack::registration {

struct InitOptions {
  int graph_neighbours = 8;  ///< k of the geodesic k-nearest-neighbour graph
  double bin_length = 0.015;  ///< centreline bin width along the rope, m
  int min_points = 30;  ///< fewer finite points: kTooFewPoints
  double min_rope_length = 0.05;  ///< geodesic extent below this: kSingleBlob, m
  int max_points = 4000;  ///< the cloud is subsampled (every k-th point) above this

  template <class V>
  void visit(V& v) {
    v("graph_neighbours", graph_neighbours, "neighbours per point of the geodesic graph", 2, 64);
    v("bin_length", bin_length, "centreline bin width along the rope, m", 1e-3, 1.0);
    v("min_points", min_points, "fewer finite points give too_few_points", 3, 1000000);
    v("min_rope_length", min_rope_length, "geodesic extent below this gives single_blob, m", 1e-3, 100.0);
    v("max_points", max_points, "cloud subsampled above this many points", 100, 1000000);
  }
  bool is_valid(std::string* error = nullptr) const { return validate_options(*this, error); }
};

struct InitResult {
  Eigen::MatrixX3d nodes;  ///< n_nodes × 3, equally spaced along the estimated centreline
  double length = 0;  ///< estimated rope length L, m
  RegistrationStatus status = RegistrationStatus::kOk;
};

/// Places `n_nodes` (≥ 2) nodes along the rope seen in `cloud` (N × 3, metres). Which end gets
/// node 0 is the geodesic sweep's choice (deterministic for a given cloud).
InitResult initialize_rope(const Eigen::MatrixX3d& cloud, int n_nodes, const InitOptions& options = {});

}  // namespace ropetrack::registration
