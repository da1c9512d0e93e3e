#include <catch2/catch.hpp>

#include "curves.hpp"
#include "ropetrack/estimator/registration/initialization.hpp"

using namespace ropetrack::registration;
using namespace ropetrack::registration::test;

TEST_CASE("Initialisation orders nodes along straight, U, S and spiral ropes", "[registration][init]") {
  for (Shape shape : {Shape::kStraight, Shape::kU, Shape::kS, Shape::kSpiral}) {
    const Eigen::MatrixX3d truth = make_curve(shape, 1.0, 50);
    const Eigen::MatrixX3d cloud = tube_cloud(make_curve(shape, 1.0, 2000), 1500, 0.005, 0.001, 21);
    const InitResult r = initialize_rope(cloud, 50);
    REQUIRE(r.status == RegistrationStatus::kOk);
    REQUIRE(r.nodes.rows() == 50);
    const double error = mean_node_error_any_direction(r.nodes, truth);
    INFO(shape_name(shape) << ": mean node error " << error * 1e3 << " mm, L = " << r.length);
    CHECK(error < 0.01);
    CHECK(std::abs(r.length - 1.0) < 0.03);
  }
}

TEST_CASE("Initialisation bridges a gap in the cloud", "[registration][init]") {
  const Eigen::MatrixX3d truth = make_curve(Shape::kS, 1.0, 50);
  const Eigen::MatrixX3d cloud = tube_cloud(make_curve(Shape::kS, 1.0, 2000), 1500, 0.005, 0.001, 22, true, 0.45, 0.5);
  const InitResult r = initialize_rope(cloud, 50);
  REQUIRE(r.status == RegistrationStatus::kOk);
  CHECK(mean_node_error_any_direction(r.nodes, truth) < 0.01);
}

TEST_CASE("Initialisation reports degenerate clouds", "[registration][init]") {
  CHECK(initialize_rope(Eigen::MatrixX3d::Random(10, 3), 50).status == RegistrationStatus::kTooFewPoints);
  const Eigen::MatrixX3d blob = (Eigen::MatrixX3d::Random(500, 3) * 0.01).rowwise() + Eigen::RowVector3d(0, 0, 0.8);
  CHECK(initialize_rope(blob, 50).status == RegistrationStatus::kSingleBlob);
  CHECK(initialize_rope(Eigen::MatrixX3d::Constant(100, 3, std::nan("")), 50).status ==
        RegistrationStatus::kTooFewPoints);
  CHECK(initialize_rope(blob, 1).status == RegistrationStatus::kInvalidOptions);
}
