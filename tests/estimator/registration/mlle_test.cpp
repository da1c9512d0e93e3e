#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include "curves.hpp"
#include "ropetrack/estimator/registration/mlle.hpp"

using namespace ropetrack::registration;
using namespace ropetrack::registration::test;

namespace {
void check_phi(const Eigen::MatrixXd& phi) {
  REQUIRE(phi.allFinite());
  const double scale = phi.cwiseAbs().maxCoeff();
  REQUIRE(scale > 0);
  CHECK((phi - phi.transpose()).cwiseAbs().maxCoeff() < 1e-12 * scale);
  CHECK((phi * Eigen::VectorXd::Ones(phi.rows())).cwiseAbs().maxCoeff() < 1e-9 * scale);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(phi);
  CHECK(eig.eigenvalues().minCoeff() > -1e-9 * scale);
}
}  // namespace

TEST_CASE("MLLE Phi is symmetric, PSD, and annihilates constants", "[registration][mlle]") {
  for (Shape shape : {Shape::kStraight, Shape::kU, Shape::kS, Shape::kSpiral}) {
    for (bool chain : {true, false}) {
      for (int k : {3, 5, 8}) {
        INFO(shape_name(shape) << " chain=" << chain << " k=" << k);
        const Eigen::MatrixX3d nodes = make_curve(shape, 1.0, 50);
        check_phi(mlle_weights(nodes, k, 1, chain));
      }
    }
  }
  SECTION("random 3-D points, d = 2") {
    std::srand(7);
    const Eigen::MatrixX3d nodes = Eigen::MatrixX3d::Random(30, 3);
    check_phi(mlle_weights(nodes, 6, 2, false));
  }
}

TEST_CASE("MLLE of a straight chain: translated, rotated and scaled copies cost nothing", "[registration][mlle]") {
  const Eigen::MatrixX3d nodes = make_curve(Shape::kStraight, 1.0, 20);
  const Eigen::MatrixXd phi = mlle_weights(nodes, 5, 1);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::MatrixX3d moved = ((1.3 * nodes * r.transpose()).rowwise() + Eigen::RowVector3d(0.1, -0.2, 0.3)).eval();
  // A zig-zag of ±5 mm is expensive; the moved copy costs almost nothing (only through the 1e-3
  // regularisation of the local weights).
  Eigen::MatrixX3d zigzag = nodes;
  for (Eigen::Index i = 0; i < zigzag.rows(); i += 2) zigzag(i, 2) += 0.01;
  const double zigzag_cost = (zigzag.transpose() * phi * zigzag).trace();
  CHECK(zigzag_cost > 1e-5);
  CHECK((moved.transpose() * phi * moved).trace() < 1e-2 * zigzag_cost);
  CHECK((nodes.transpose() * phi * nodes).trace() < 1e-2 * zigzag_cost);
}

TEST_CASE("MLLE tolerates coincident nodes", "[registration][mlle]") {
  Eigen::MatrixX3d nodes = make_curve(Shape::kU, 1.0, 20);
  nodes.row(5) = nodes.row(4);
  nodes.row(6) = nodes.row(4);
  check_phi(mlle_weights(nodes, 5, 1));
  check_phi(mlle_weights(Eigen::MatrixX3d::Zero(10, 3), 4, 1));
}

TEST_CASE("MLLE chain neighbours are the index window", "[registration][mlle]") {
  const auto nb = mlle_neighbours(make_curve(Shape::kS, 1.0, 10), 4, true);
  CHECK(nb[0] == std::vector<int>{1, 2, 3, 4});
  CHECK(nb[5] == std::vector<int>{3, 4, 6, 7});
  CHECK(nb[9] == std::vector<int>{5, 6, 7, 8});
}
