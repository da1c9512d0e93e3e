#pragma once
// Modified Locally Linear Embedding weights (docs/spr.md, "MLLE weights"): the local structure prior Φ
// of SPR, so that the local reconstruction error of a node set T is tr(Tᵀ Φ T).
#include <vector>

#include <Eigen/Core>

namespace ropetrack::registration {

/// Neighbour lists for MLLE: `chain` = the k nodes nearest in index along the rope (shifted inward
/// at the ends, so every node has exactly k), otherwise the k Euclidean nearest nodes.
std::vector<std::vector<int>> mlle_neighbours(const Eigen::MatrixX3d& nodes, int k, bool chain);

/// Φ (M×M): symmetric, positive semi-definite, Φ·1 = 0. `nodes` is the template (M × 3, M > k),
/// `k` the neighbour count, `d` the intrinsic dimension (1 for a rope). Coincident nodes are
/// tolerated (the local Gram matrix is regularised by 1e-3·trace, as in docs/spr.md "MLLE weights" step 3).
Eigen::MatrixXd mlle_weights(const Eigen::MatrixX3d& nodes, int k, int d, bool chain_neighbours = true);

}  // namespace ropetrack::registration
