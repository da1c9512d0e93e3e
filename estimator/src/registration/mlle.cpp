// MLLE weights, docs/spr.md "MLLE weights" steps 1-6 (Zhang & Wang's modified LLE as used by SPR).
#include "ropetrack/estimator/registration/mlle.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Dense>

// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen's SSE code for max-size
// (stack) matrices; the values are always written before use.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace ropetrack::registration {
namespace {
// Stack-allocated dynamic matrices (k ≤ 30, see SprOptions): no heap traffic per node.
constexpr int kMaxK = 31;
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxK, kMaxK>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxK, 1>;
using SmallRowVector = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxK>;
using Frame = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxK>;
}  // namespace

std::vector<std::vector<int>> mlle_neighbours(const Eigen::MatrixX3d& nodes, int k, bool chain) {
  const int m = static_cast<int>(nodes.rows());
  k = std::clamp(k, 0, std::max(0, m - 1));
  std::vector<std::vector<int>> neighbours(m);
  for (int i = 0; i < m; ++i) {
    auto& list = neighbours[i];
    list.reserve(k);
    if (chain) {
      // Window of k+1 consecutive indices containing i, centred where possible.
      int low = std::clamp(i - k / 2, 0, m - 1 - k);
      for (int j = low; j <= low + k; ++j)
        if (j != i) list.push_back(j);
    } else {
      std::vector<int> order(m);
      std::iota(order.begin(), order.end(), 0);
      std::vector<double> d2(m);
      for (int j = 0; j < m; ++j) d2[j] = (nodes.row(j) - nodes.row(i)).squaredNorm();
      d2[i] = -1.0;  // self first, then dropped
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return d2[a] < d2[b]; });
      list.assign(order.begin() + 1, order.begin() + 1 + k);
    }
  }
  return neighbours;
}

Eigen::MatrixXd mlle_weights(const Eigen::MatrixX3d& nodes, int k, int d, bool chain_neighbours) {
  const int m = static_cast<int>(nodes.rows());
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(m, m);
  if (m < 2) return phi;
  k = std::clamp(k, 1, std::min(m - 1, kMaxK - 1));
  d = std::clamp(d, 1, k);
  const auto neighbours = mlle_neighbours(nodes, k, chain_neighbours);

  std::vector<SmallVector> eigenvalues(m);  // descending
  std::vector<SmallMatrix> eigenvectors(m);  // columns in the same order
  std::vector<SmallVector> local_weights(m);
  std::vector<double> rho(m);
  Frame g(3, k);
  Eigen::SelfAdjointEigenSolver<SmallMatrix> eig(k);
  for (int i = 0; i < m; ++i) {
    // Step 1: local frame G_i = [x_j − x_i] and its Gram matrix.
    for (int c = 0; c < k; ++c) g.col(c) = (nodes.row(neighbours[i][c]) - nodes.row(i)).transpose();
    const SmallMatrix gram = g.transpose() * g;
    eig.compute(gram);
    eigenvalues[i] = eig.eigenvalues().reverse().cwiseMax(0.0);
    eigenvectors[i] = eig.eigenvectors().rowwise().reverse();
    // Step 2: ratio of the residual to the principal eigenvalues.
    const double head = eigenvalues[i].head(d).sum();
    const double tail = eigenvalues[i].tail(k - d).sum();
    rho[i] = head > 0 ? tail / head : 0.0;
    // Step 3: regularised local reconstruction weights (coincident nodes: trace 0 → use 1).
    const double trace = gram.trace();
    SmallMatrix c = gram;
    c.diagonal().array() += 1e-3 * (trace > 0 ? trace : 1.0);
    const SmallVector w = c.ldlt().solve(SmallVector::Ones(k));
    const double sum = w.sum();
    local_weights[i] = std::abs(sum) > 0 ? SmallVector(w / sum) : SmallVector(SmallVector::Constant(k, 1.0 / k));
  }
  std::vector<double> sorted = rho;
  std::nth_element(sorted.begin(), sorted.begin() + m / 2, sorted.end());
  const double eta = sorted[m / 2];

  SmallMatrix wt;
  std::vector<int> index(static_cast<size_t>(k + 1));
  for (int i = 0; i < m; ++i) {
    // Step 4: size of the local null space, reduced while its eigenvalue share exceeds η.
    const SmallVector& lambda = eigenvalues[i];
    int s = std::max(1, k - d);
    while (s > 1) {
      const double head = lambda.head(k - s).sum();
      const double tail = lambda.tail(s).sum();
      if (head > 0 && tail / head > eta)
        --s;
      else
        break;
    }
    const SmallMatrix v = eigenvectors[i].rightCols(s);
    // Step 5: Householder vector mapping colsum(V_i) onto α·1.
    const SmallVector colsum = v.colwise().sum().transpose();
    const double alpha = colsum.norm() / std::sqrt(static_cast<double>(s));
    SmallVector u = colsum.array() - alpha;
    const double norm_u = u.norm();
    // Step 6: W_i and its contribution to Φ.
    SmallMatrix wi = (1.0 - alpha) * (1.0 - alpha) * local_weights[i] * SmallRowVector::Ones(s);
    if (norm_u > 1e-5) {
      u /= norm_u;
      wi += (2.0 - alpha) * (v - 2.0 * (v * u) * u.transpose());
    } else {
      wi += (2.0 - alpha) * v;
    }
    wt.resize(k + 1, s);
    wt.row(0).setConstant(-1.0);
    wt.bottomRows(k) = wi;
    const SmallMatrix block = wt * wt.transpose();
    index[0] = i;
    for (int c = 0; c < k; ++c) index[static_cast<size_t>(c + 1)] = neighbours[i][c];
    for (int a = 0; a <= k; ++a)
      for (int b = 0; b <= k; ++b) phi(index[a], index[b]) += block(a, b);
  }
  return phi;
}

}  // namespace ropetrack::registration
