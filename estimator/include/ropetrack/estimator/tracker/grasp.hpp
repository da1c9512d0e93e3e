#pragma once
// The robot's grippers in the tracker (docs/design.md, "Grippers"): a gripper that closes near the
// rope holds the point of the rope nearest its centre point until it opens. A held point is known,
// not guessed: the prior is carried with the gripper, the registration pins the point to it
// (registration/point_pin.hpp), the simulated rope's node there is driven at full gain, and the
// holding gripper's volume hides the nodes under it rather than leaving them unexplained.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ropetrack/estimator/grippers.hpp"
#include "ropetrack/estimator/params.hpp"
#include "ropetrack/estimator/registration/point_pin.hpp"

namespace ropetrack::tracker {

struct GraspOptions {
  bool enabled = true;  ///< use RgbdFrame::grippers (no gripper input: no effect either way)
  double attach_distance = 0.03;  ///< m: a gripper closing this near the rope holds it
  double occluder_radius = 0.04;  ///< m: nodes this near a gripper are hidden by it, not missing
  double carry_length = 0.15;  ///< m along the rope: how far a held point's move carries the prior with it

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "use the robot's gripper states (grippers.txt, PREFIX_GRIPPERS) when the frames carry them",
      false, true);
    v("attach_distance", attach_distance,
      "a gripper closing this near the tracked rope holds its nearest point until it opens, m", 0.001, 0.5);
    v("occluder_radius", occluder_radius,
      "nodes this near a gripper are hidden by it (not evidence against the state), m", 0.0, 0.5);
    v("carry_length", carry_length,
      "length of rope either side of a held point that the prior moves with the gripper (Gaussian, m)", 0.001, 10.0);
  }
  bool is_valid(std::string* error = nullptr) const { return validate_options(*this, error); }
};

/// A point of the rope a gripper holds.
struct Attachment {
  int gripper_id = 0;
  double arc_fraction = 0;  ///< where along the rope: 0 at node 0, 1 at the last node
  Eigen::Vector3d gripper_position = Eigen::Vector3d::Zero();  ///< this frame's, camera frame, m
  /// The published state's held point to the gripper, m (set by the tracker after the step).
  double distance = 0;
};

/// The point of `nodes` (a polyline) at `arc_fraction` of its length.
Eigen::Vector3d point_at_arc_fraction(const Eigen::MatrixX3d& nodes, double arc_fraction);

/// Which grippers hold the rope, from frame to frame.
class GraspTracker {
 public:
  explicit GraspTracker(const GraspOptions& options = {}) : options_(options) {}

  struct Changes {
    std::vector<int> attached, released;  ///< gripper ids, this frame
  };
  /// Updates the attachments with this frame's grippers against the rope `nodes` (the prior; no
  /// rows: no state, and no gripper is decided). A gripper that is open or absent releases; a
  /// closed one not yet decided holds the rope's nearest point if that is within
  /// attach_distance, and is decided either way until it opens (closing far from the rope and then
  /// touching it is not a grasp).
  Changes update(const std::vector<GripperState>& grippers, const Eigen::MatrixX3d& nodes);
  /// The attachments as pins of an M-node chain (equal arc length).
  std::vector<registration::PointPin> pins(Eigen::Index nodes) const;
  /// `prior` with each held point moved to its gripper, the rope beside it carried along
  /// (Gaussian in arc length, carry_length; the moves interpolate every held point exactly).
  /// Without attachments, `prior` itself.
  Eigen::MatrixX3d carry(const Eigen::MatrixX3d& prior) const;
  /// Per node of `nodes`: 1 where a gripper that holds the rope is within occluder_radius. An open
  /// gripper is not counted: one pushing the rope has it in view right beside its fingers.
  std::vector<uint8_t> hidden_by_holding(const Eigen::MatrixX3d& nodes) const;
  const std::vector<Attachment>& attachments() const { return attachments_; }
  void clear() {
    attachments_.clear();
    decided_.clear();
  }

 private:
  GraspOptions options_;
  std::vector<Attachment> attachments_;
  std::map<int, bool> decided_;  // closed grippers already decided (true: holding)
};

}  // namespace ropetrack::tracker
