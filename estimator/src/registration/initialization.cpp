// Automatic initialisation (see initialization.hpp): geodesic ordering of the cloud, centreline by
// arc-length bins, cubic spline, N nodes at equal arc length.
#include "ropetrack/estimator/registration/initialization.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "ropetrack/estimator/registration/postprocess.hpp"

namespace ropetrack::registration {
namespace {

using Graph = std::vector<std::vector<std::pair<int, double>>>;

void add_edge(Graph& graph, int a, int b, double length) {
  for (const auto& [other, unused] : graph[static_cast<size_t>(a)])
    if (other == b) return;
  graph[static_cast<size_t>(a)].emplace_back(b, length);
  graph[static_cast<size_t>(b)].emplace_back(a, length);
}

// k-nearest-neighbour graph (symmetrised) plus the Euclidean minimum spanning tree (Prim, O(N²)),
// so the graph is connected even across gaps in the cloud.
Graph build_graph(const Eigen::MatrixX3d& points, int k) {
  const int n = static_cast<int>(points.rows());
  Graph graph(static_cast<size_t>(n));
  std::vector<std::pair<double, int>> d2(static_cast<size_t>(n));
  k = std::min(k, n - 1);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) d2[static_cast<size_t>(j)] = {(points.row(i) - points.row(j)).squaredNorm(), j};
    d2[static_cast<size_t>(i)].first = std::numeric_limits<double>::infinity();
    std::partial_sort(d2.begin(), d2.begin() + k, d2.end());
    for (int a = 0; a < k; ++a)
      add_edge(graph, i, d2[static_cast<size_t>(a)].second, std::sqrt(d2[static_cast<size_t>(a)].first));
  }
  std::vector<double> best(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<int> parent(static_cast<size_t>(n), -1);
  std::vector<char> in_tree(static_cast<size_t>(n), 0);
  best[0] = 0;
  for (int step = 0; step < n; ++step) {
    int u = -1;
    for (int i = 0; i < n; ++i)
      if (!in_tree[static_cast<size_t>(i)] && (u < 0 || best[static_cast<size_t>(i)] < best[static_cast<size_t>(u)]))
        u = i;
    in_tree[static_cast<size_t>(u)] = 1;
    if (parent[static_cast<size_t>(u)] >= 0)
      add_edge(graph, u, parent[static_cast<size_t>(u)], std::sqrt(best[static_cast<size_t>(u)]));
    for (int i = 0; i < n; ++i) {
      if (in_tree[static_cast<size_t>(i)]) continue;
      const double d = (points.row(i) - points.row(u)).squaredNorm();
      if (d < best[static_cast<size_t>(i)]) {
        best[static_cast<size_t>(i)] = d;
        parent[static_cast<size_t>(i)] = u;
      }
    }
  }
  return graph;
}

std::vector<double> dijkstra(const Graph& graph, int source) {
  std::vector<double> dist(graph.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[static_cast<size_t>(source)] = 0;
  queue.emplace(0.0, source);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[static_cast<size_t>(u)]) continue;
    for (const auto& [v, length] : graph[static_cast<size_t>(u)]) {
      if (d + length < dist[static_cast<size_t>(v)]) {
        dist[static_cast<size_t>(v)] = d + length;
        queue.emplace(d + length, v);
      }
    }
  }
  return dist;
}

int argmax(const std::vector<double>& values) {
  return static_cast<int>(std::max_element(values.begin(), values.end()) - values.begin());
}

}  // namespace

InitResult initialize_rope(const Eigen::MatrixX3d& cloud, int n_nodes, const InitOptions& options) {
  InitResult result;
  if (!options.is_valid() || n_nodes < 2) {
    result.status = RegistrationStatus::kInvalidOptions;
    return result;
  }
  std::vector<Eigen::Index> finite;
  for (Eigen::Index i = 0; i < cloud.rows(); ++i)
    if (cloud.row(i).allFinite()) finite.push_back(i);
  if (static_cast<int>(finite.size()) < options.min_points) {
    result.status = RegistrationStatus::kTooFewPoints;
    return result;
  }
  const size_t stride =
      (finite.size() + static_cast<size_t>(options.max_points) - 1) / static_cast<size_t>(options.max_points);
  Eigen::MatrixX3d points((finite.size() + stride - 1) / stride, 3);
  for (size_t i = 0, r = 0; i < finite.size(); i += stride, ++r)
    points.row(static_cast<Eigen::Index>(r)) = cloud.row(finite[i]);

  // Geodesic double sweep: the farthest point from any point is one end; s = distance from it.
  const Graph graph = build_graph(points, options.graph_neighbours);
  const int end_a = argmax(dijkstra(graph, 0));
  const std::vector<double> s = dijkstra(graph, end_a);
  const double s_max = s[static_cast<size_t>(argmax(s))];
  if (!(s_max >= options.min_rope_length)) {
    result.status = RegistrationStatus::kSingleBlob;
    return result;
  }

  // Centreline: mean of the points in each arc-length bin.
  const int bins = std::max(2, static_cast<int>(std::lround(s_max / options.bin_length)));
  Eigen::MatrixX3d sums = Eigen::MatrixX3d::Zero(bins, 3);
  Eigen::VectorXd s_sums = Eigen::VectorXd::Zero(bins);
  Eigen::VectorXi counts = Eigen::VectorXi::Zero(bins);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const int b = std::clamp(static_cast<int>(s[static_cast<size_t>(i)] / s_max * bins), 0, bins - 1);
    sums.row(b) += points.row(i);
    s_sums[b] += s[static_cast<size_t>(i)];
    ++counts[b];
  }
  std::vector<Eigen::RowVector3d> centre;
  std::vector<double> centre_s;
  for (int b = 0; b < bins; ++b) {
    if (counts[b] == 0) continue;
    centre.emplace_back(sums.row(b) / counts[b]);
    centre_s.push_back(s_sums[b] / counts[b]);
  }
  if (centre.size() < 2) {
    result.status = RegistrationStatus::kSingleBlob;
    return result;
  }
  // The first/last bin centroids lie about half a bin inside the rope's ends: extend the
  // centreline along its end tangents by their mean geodesic distance to the ends.
  const size_t last = centre.size() - 1;
  const Eigen::RowVector3d head_dir = (centre[0] - centre[1]).normalized();
  const Eigen::RowVector3d tail_dir = (centre[last] - centre[last - 1]).normalized();
  Eigen::MatrixX3d line(static_cast<Eigen::Index>(centre.size() + 2), 3);
  line.row(0) = centre[0] + head_dir * centre_s[0];
  for (size_t i = 0; i < centre.size(); ++i) line.row(static_cast<Eigen::Index>(i + 1)) = centre[i];
  line.row(line.rows() - 1) = centre[last] + tail_dir * std::max(0.0, s_max - centre_s[last]);
  if (!line.allFinite()) {
    result.status = RegistrationStatus::kSingleBlob;
    return result;
  }

  result.nodes = resample_equal_arc_length(line, n_nodes);
  // L: arc length of the same spline, finely sampled.
  result.length = polyline_length(resample_equal_arc_length(line, 20 * static_cast<int>(line.rows())));
  if (result.nodes.rows() != n_nodes || !result.nodes.allFinite() || !(result.length > 0))
    result.status = RegistrationStatus::kSingleBlob;
  return result;
}

}  // namespace ropetrack::registration
