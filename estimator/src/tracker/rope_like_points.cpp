#include <algorithm>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <vector>

#include "ropetrack/estimator/polyline.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"

namespace ropetrack::tracker {
namespace {

// Dijkstra over the neighbour graph from `source`; returns distances and predecessors.
void geodesic(const std::vector<std::vector<std::pair<int, double>>>& graph, int source, std::vector<double>& dist,
              std::vector<int>& pred) {
  dist.assign(graph.size(), std::numeric_limits<double>::infinity());
  pred.assign(graph.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[static_cast<size_t>(source)] = 0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[static_cast<size_t>(u)]) continue;
    for (const auto& [v, w] : graph[static_cast<size_t>(u)]) {
      if (d + w < dist[static_cast<size_t>(v)]) {
        dist[static_cast<size_t>(v)] = d + w;
        pred[static_cast<size_t>(v)] = u;
        queue.push({d + w, v});
      }
    }
  }
}

}  // namespace

std::vector<int> rope_like_points(const Eigen::MatrixX3d& cloud, double link, double min_length, double max_width) {
  const int n = static_cast<int>(cloud.rows());
  std::vector<std::vector<std::pair<int, double>>> graph(static_cast<size_t>(n));
  // Neighbours by sorting along x: O(n log n + n·k) for a thin, spread-out cloud.
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return cloud(a, 0) < cloud(b, 0); });
  const double link2 = link * link;
  for (size_t i = 0; i < order.size(); ++i) {
    const int a = order[i];
    for (size_t j = i + 1; j < order.size(); ++j) {
      const int b = order[j];
      if (cloud(b, 0) - cloud(a, 0) > link) break;
      const double d2 = (cloud.row(a) - cloud.row(b)).squaredNorm();
      if (d2 <= link2) {
        const double d = std::sqrt(d2);
        graph[static_cast<size_t>(a)].push_back({b, d});
        graph[static_cast<size_t>(b)].push_back({a, d});
      }
    }
  }
  std::vector<int> component(static_cast<size_t>(n), -1);
  std::vector<int> kept;
  std::vector<double> dist;
  std::vector<int> pred;
  for (int seed = 0; seed < n; ++seed) {
    if (component[static_cast<size_t>(seed)] >= 0) continue;
    std::vector<int> members;
    std::vector<int> stack{seed};
    component[static_cast<size_t>(seed)] = seed;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      members.push_back(u);
      for (const auto& [v, w] : graph[static_cast<size_t>(u)]) {
        (void)w;
        if (component[static_cast<size_t>(v)] < 0) {
          component[static_cast<size_t>(v)] = seed;
          stack.push_back(v);
        }
      }
    }
    if (members.size() < 3) continue;
    // Geodesic extent: two sweeps (farthest from any point, then farthest from that end).
    geodesic(graph, members.front(), dist, pred);
    int end_a = members.front();
    for (int m : members)
      if (dist[static_cast<size_t>(m)] > dist[static_cast<size_t>(end_a)]) end_a = m;
    geodesic(graph, end_a, dist, pred);
    int end_b = end_a;
    for (int m : members)
      if (dist[static_cast<size_t>(m)] > dist[static_cast<size_t>(end_b)]) end_b = m;
    const double length = dist[static_cast<size_t>(end_b)];
    if (length < min_length) continue;
    std::vector<int> path_index;
    for (int v = end_b; v >= 0; v = pred[static_cast<size_t>(v)]) path_index.push_back(v);
    Eigen::MatrixX3d path(static_cast<Eigen::Index>(path_index.size()), 3);
    for (size_t i = 0; i < path_index.size(); ++i) path.row(static_cast<Eigen::Index>(i)) = cloud.row(path_index[i]);
    // Width: twice the 90th percentile distance to the path (robust to a few stray points).
    std::vector<double> d;
    d.reserve(members.size());
    const PolylineDistance to_path(path);
    for (int m : members) d.push_back(to_path(cloud.row(m).transpose()));
    std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() * 9 / 10), d.end());
    const double width = 2.0 * d[d.size() * 9 / 10];
    if (width > max_width) continue;
    kept.insert(kept.end(), members.begin(), members.end());
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace ropetrack::tracker
