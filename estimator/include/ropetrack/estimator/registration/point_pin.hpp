#pragma once
// A point of the rope held at a known place: a gripper's grasp (docs/design.md, "Grippers"). The
// held point lies between two nodes, `fraction` of the way from `node` to `node + 1`; SPR's M-step
// and the inextensibility refinement pull (1 − fraction)·x_node + fraction·x_{node+1} to
// `position` (CDCPD2's gripper constraint, as a strong prior rather than a hard equality).
#include <vector>

#include <Eigen/Core>

namespace ropetrack::registration {

struct PointPin {
  int node = 0;  ///< 0 ≤ node < M − 1
  double fraction = 0;  ///< in [0, 1]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< where the held point is, m (caller's frame)
};

/// The held point of `pin` on `nodes` (M × 3).
inline Eigen::Vector3d pinned_point(const Eigen::MatrixX3d& nodes, const PointPin& pin) {
  return (1.0 - pin.fraction) * nodes.row(pin.node).transpose() + pin.fraction * nodes.row(pin.node + 1).transpose();
}

/// True when every pin names a segment of an M-node chain, a fraction in [0, 1] and a finite place.
inline bool pins_fit(const std::vector<PointPin>& pins, Eigen::Index nodes) {
  for (const PointPin& p : pins)
    if (p.node < 0 || p.node + 1 >= nodes || !(p.fraction >= 0.0 && p.fraction <= 1.0) || !p.position.allFinite())
      return false;
  return true;
}

}  // namespace ropetrack::registration
