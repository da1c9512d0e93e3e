// Points held by grippers (point_pin.hpp): SPR and the refinement keep a held point at its
// gripper, which fixes what the cloud cannot show, a rope slid along itself.
#include <catch2/catch.hpp>

#include "curves.hpp"
#include "ropetrack/estimator/registration/registration.hpp"

using namespace ropetrack::registration;
using namespace ropetrack::registration::test;

namespace {

// The U rope's nodes slid `slide` metres along itself (the same curve, other material points).
Eigen::MatrixX3d slid_u(double slide, int n) {
  const Eigen::MatrixX3d dense = make_curve(Shape::kU, 1.2, 4000);
  const double shift = slide / 1.2;  // of the 1.2 m dense curve's length
  Eigen::MatrixX3d out(n, 3);
  const Eigen::MatrixX3d fine = resample_polyline(dense, 1.2, 4000);
  for (int i = 0; i < n; ++i) {
    const double s = 0.1 / 1.2 + static_cast<double>(i) / (n - 1) * (1.0 / 1.2) + shift;  // 1 m of the 1.2 m curve
    out.row(i) = fine.row(static_cast<Eigen::Index>(std::lround(s * 3999)));
  }
  return out;
}

RegistrationOptions tracker_like() {
  RegistrationOptions r;
  r.spr.lambda = r.spr.tau = 1000.0;
  r.spr.surface_offset = 0.0;
  return r;
}

}  // namespace

TEST_CASE("a held point pins the registration where the cloud cannot tell", "[registration][pin]") {
  const int n = 41;
  const Eigen::MatrixX3d truth = slid_u(0.0, n);
  const Eigen::MatrixX3d prior = slid_u(0.03, n);  // slid 3 cm along the rope: the cloud looks the same
  // Both ends hidden (under hands): the cloud, 15 % to 85 % of the rope, has no end to anchor to.
  const Eigen::MatrixX3d cloud = tube_cloud(slid_u(0.0, 2001).middleRows(300, 1401), 900, 0.0, 0.0005, 3);
  RopeRegistration plain(tracker_like()), held(tracker_like());
  const RegistrationResult without = plain.register_frame(cloud, prior, 1.0);
  REQUIRE(without.status == RegistrationStatus::kOk);
  const double slid_error = mean_node_error(without.nodes, truth);
  INFO("without the pin: mean node error " << slid_error);
  CHECK(slid_error > 0.01);  // much of the slide stays: nothing in the cloud says otherwise

  const std::vector<PointPin> pins{{20, 0.5, 0.5 * (truth.row(20) + truth.row(21)).transpose()}};
  const RegistrationResult with = held.register_frame(cloud, prior, 1.0, nullptr, &pins);
  REQUIRE(with.status == RegistrationStatus::kOk);
  INFO("with the pin: mean node error " << mean_node_error(with.nodes, truth) << ", held point "
                                        << (pinned_point(with.nodes, pins[0]) - pins[0].position).norm());
  CHECK((pinned_point(with.spr_nodes, pins[0]) - pins[0].position).norm() < 0.005);
  CHECK((pinned_point(with.nodes, pins[0]) - pins[0].position).norm() < 0.002);
  CHECK(mean_node_error(with.nodes, truth) < 0.5 * slid_error);
  // Every segment still exactly L/(N−1).
  const Eigen::VectorXd lengths = segment_lengths(with.nodes);
  CHECK(lengths.maxCoeff() - lengths.minCoeff() < 2e-4);
}

TEST_CASE("pins that do not fit the chain are refused, an empty list changes nothing", "[registration][pin]") {
  const int n = 41;
  const Eigen::MatrixX3d prior = slid_u(0.01, n);
  const Eigen::MatrixX3d cloud = tube_cloud(slid_u(0.0, 200), 900, 0.0, 0.0005, 4);
  RopeRegistration a(tracker_like()), b(tracker_like());
  const std::vector<PointPin> none;
  const RegistrationResult plain = a.register_frame(cloud, prior, 1.0);
  const RegistrationResult empty = b.register_frame(cloud, prior, 1.0, nullptr, &none);
  REQUIRE(plain.status == RegistrationStatus::kOk);
  CHECK(plain.nodes == empty.nodes);  // bit for bit
  for (const PointPin& bad :
       {PointPin{n - 1, 0.0, Eigen::Vector3d::Zero()}, PointPin{-1, 0.0, Eigen::Vector3d::Zero()},
        PointPin{3, 1.5, Eigen::Vector3d::Zero()}, PointPin{3, 0.5, Eigen::Vector3d::Constant(std::nan(""))}}) {
    const std::vector<PointPin> pins{bad};
    CHECK(b.register_frame(cloud, prior, 1.0, nullptr, &pins).status == RegistrationStatus::kInvalidOptions);
    InextensibleRefiner refiner;
    CHECK(refiner.refine(prior, 1.0, &pins).status == RegistrationStatus::kPostprocessFailed);
  }
}
