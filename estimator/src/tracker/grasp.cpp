#include "ropetrack/estimator/tracker/grasp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

namespace ropetrack::tracker {
namespace {

// Cumulative arc length at each node, m.
Eigen::VectorXd arc_lengths(const Eigen::MatrixX3d& nodes) {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(nodes.rows());
  for (Eigen::Index i = 1; i < nodes.rows(); ++i) s(i) = s(i - 1) + (nodes.row(i) - nodes.row(i - 1)).norm();
  return s;
}

struct Projection {
  double distance = 0, arc_fraction = 0;
};

Projection project(const Eigen::Vector3d& p, const Eigen::MatrixX3d& nodes, const Eigen::VectorXd& s) {
  Projection best{std::numeric_limits<double>::infinity(), 0.0};
  const double total = s(s.size() - 1);
  for (Eigen::Index i = 0; i + 1 < nodes.rows(); ++i) {
    const Eigen::Vector3d a = nodes.row(i).transpose();
    const Eigen::Vector3d ab = nodes.row(i + 1).transpose() - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - p).norm();
    if (d < best.distance) best = {d, total > 0 ? (s(i) + t * (s(i + 1) - s(i))) / total : 0.0};
  }
  return best;
}

}  // namespace

Eigen::Vector3d point_at_arc_fraction(const Eigen::MatrixX3d& nodes, double arc_fraction) {
  if (nodes.rows() == 0) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  if (nodes.rows() == 1) return nodes.row(0).transpose();
  const Eigen::VectorXd s = arc_lengths(nodes);
  const double target = std::clamp(arc_fraction, 0.0, 1.0) * s(s.size() - 1);
  Eigen::Index i = 0;
  while (i + 2 < nodes.rows() && s(i + 1) < target) ++i;
  const double len = s(i + 1) - s(i);
  const double t = len > 0 ? std::clamp((target - s(i)) / len, 0.0, 1.0) : 0.0;
  return ((1.0 - t) * nodes.row(i) + t * nodes.row(i + 1)).transpose();
}

GraspTracker::Changes GraspTracker::update(const std::vector<GripperState>& grippers, const Eigen::MatrixX3d& nodes) {
  Changes changes;
  auto find = [&](int id) -> const GripperState* {
    for (const GripperState& g : grippers)
      if (g.id == id) return &g;
    return nullptr;
  };
  for (auto it = attachments_.begin(); it != attachments_.end();) {
    const GripperState* g = options_.enabled ? find(it->gripper_id) : nullptr;
    if (!g || !g->closed) {
      changes.released.push_back(it->gripper_id);
      it = attachments_.erase(it);
    } else {
      it->gripper_position = g->position;
      ++it;
    }
  }
  for (auto it = decided_.begin(); it != decided_.end();) {
    const GripperState* g = options_.enabled ? find(it->first) : nullptr;
    it = !g || !g->closed ? decided_.erase(it) : std::next(it);
  }
  if (!options_.enabled || nodes.rows() < 2) return changes;
  const Eigen::VectorXd s = arc_lengths(nodes);
  for (const GripperState& g : grippers) {
    if (!g.closed || decided_.count(g.id)) continue;
    const Projection p = project(g.position, nodes, s);
    const bool holds = p.distance <= options_.attach_distance;
    decided_[g.id] = holds;
    if (!holds) continue;
    attachments_.push_back({g.id, p.arc_fraction, g.position, 0.0});
    changes.attached.push_back(g.id);
  }
  return changes;
}

std::vector<registration::PointPin> GraspTracker::pins(Eigen::Index nodes) const {
  std::vector<registration::PointPin> out;
  if (nodes < 2) return out;
  for (const Attachment& a : attachments_) {
    const double u = a.arc_fraction * static_cast<double>(nodes - 1);
    registration::PointPin pin;
    pin.node = std::clamp(static_cast<int>(std::floor(u)), 0, static_cast<int>(nodes) - 2);
    pin.fraction = std::clamp(u - pin.node, 0.0, 1.0);
    pin.position = a.gripper_position;
    out.push_back(pin);
  }
  return out;
}

Eigen::MatrixX3d GraspTracker::carry(const Eigen::MatrixX3d& prior) const {
  if (attachments_.empty() || prior.rows() < 2) return prior;
  // Radial basis interpolation along the rope: node i moves by Σ_j k(s_i, s_j) c_j with
  // k(a, b) = exp(−(a − b)²/2ℓ²), and the c_j solve K c = (g_j − prior(s_j)) so that each held
  // point lands on its gripper (two grippers on one rope both do).
  const Eigen::VectorXd s = arc_lengths(prior);
  const double total = s(s.size() - 1);
  const auto m = static_cast<Eigen::Index>(attachments_.size());
  const double inv_2l2 = 1.0 / (2.0 * options_.carry_length * options_.carry_length);
  Eigen::VectorXd held(m);
  Eigen::MatrixX3d miss(m, 3);
  for (Eigen::Index j = 0; j < m; ++j) {
    const Attachment& a = attachments_[static_cast<size_t>(j)];
    held(j) = a.arc_fraction * total;
    miss.row(j) = (a.gripper_position - point_at_arc_fraction(prior, a.arc_fraction)).transpose();
  }
  Eigen::MatrixXd k(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j) k(i, j) = std::exp(-(held(i) - held(j)) * (held(i) - held(j)) * inv_2l2);
  k.diagonal().array() += 1e-6;  // two grippers on nearly one point: the mean of their moves
  const Eigen::MatrixX3d c = k.ldlt().solve(miss);
  Eigen::MatrixX3d out = prior;
  for (Eigen::Index i = 0; i < prior.rows(); ++i)
    for (Eigen::Index j = 0; j < m; ++j)
      out.row(i) += std::exp(-(s(i) - held(j)) * (s(i) - held(j)) * inv_2l2) * c.row(j);
  return out.allFinite() ? out : prior;
}

std::vector<uint8_t> GraspTracker::hidden_by_holding(const Eigen::MatrixX3d& nodes) const {
  std::vector<uint8_t> hidden(static_cast<size_t>(nodes.rows()), 0);
  const double r2 = options_.occluder_radius * options_.occluder_radius;
  for (const Attachment& a : attachments_)
    for (Eigen::Index i = 0; i < nodes.rows(); ++i)
      if ((nodes.row(i).transpose() - a.gripper_position).squaredNorm() <= r2) hidden[static_cast<size_t>(i)] = 1;
  return hidden;
}

}  // namespace ropetrack::tracker
