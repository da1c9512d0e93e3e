#include <catch2/catch.hpp>

#include <random>

#include "ropetrack/estimator/simulation/chain_ik.hpp"
#include "sim_test_util.hpp"

using namespace ropetrack::simulation;

namespace {
ChainConfiguration random_configuration(int num_links, std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> uniform(-1, 1);
  ChainConfiguration q;
  q.base_position = Eigen::Vector3d(uniform(rng), uniform(rng), 0.2 + 0.1 * uniform(rng));
  q.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(uniform(rng) * 3, Eigen::Vector3d::UnitZ())) *
                       Eigen::Quaterniond(Eigen::AngleAxisd(uniform(rng) * 0.5, Eigen::Vector3d::UnitY()));
  q.joint_angles.resize(2 * (num_links - 1));
  for (Eigen::Index i = 0; i < q.joint_angles.size(); ++i) q.joint_angles(i) = max_angle * uniform(rng);
  return q;
}
}  // namespace

TEST_CASE("ChainIK reproduces a chain it can follow exactly", "[simulation]") {
  std::mt19937 rng(7);
  const int n = 50;
  const double L = 0.02;
  const ChainIK ik(n, L, 1.2);
  for (int trial = 0; trial < 5; ++trial) {
    const ChainConfiguration q = random_configuration(n, rng, 0.3);
    const Eigen::MatrixX3d nodes = chain_nodes(q, L);
    const ChainIkResult fit = ik.solve(nodes, q.base_orientation);
    INFO("trial " << trial << " residual " << fit.rms_residual);
    CHECK(fit.rms_residual < 1e-9);
    CHECK(fit.clamped_joints == 0);
    CHECK((chain_nodes(fit.q, L) - nodes).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("ChainIK keeps the link length on inconsistent targets", "[simulation]") {
  const int n = 50;
  const double L = 0.02;
  const ChainIK ik(n, L, 1.2);
  // Stretched by 10 %, a gap of 5 cm in the middle (frozen/occluded part) and noise.
  Eigen::MatrixX3d target = test::s_curve(n, L * 1.1, 0.6, 0.005);
  target.bottomRows(25).rowwise() += Eigen::RowVector3d(0.05, 0.0, 0.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.002);
  for (Eigen::Index i = 0; i < target.size(); ++i) target.data()[i] += noise(rng);
  const ChainIkResult fit = ik.solve(target, Eigen::Quaterniond::Identity());
  for (int k = 0; k < n; ++k) CHECK(std::abs((fit.nodes.row(k + 1) - fit.nodes.row(k)).norm() - L) < 1e-12);
  // The translation fit spreads the length mismatch (10 cm of stretch plus the 5 cm gap) over the
  // rope: anchored at node 0 the far end would be ~15 cm off; here no node is off by more than ~8.
  const double worst = (fit.nodes - target).rowwise().norm().maxCoeff();
  INFO("rms residual " << fit.rms_residual << ", worst node " << worst);
  CHECK(fit.rms_residual < 0.06);
  CHECK(worst < 0.09);
  // Flat target → link frames z-up (table-aligned base roll), no out-of-plane joint angles.
  const Eigen::MatrixX3d flat = test::s_curve(n, L, 0.8, 0.005);
  const ChainIkResult flat_fit = ik.solve(flat, Eigen::Quaterniond::Identity());
  for (int k = 0; k + 1 < n; ++k) CHECK(std::abs(flat_fit.q.joint_angles(2 * k + 1)) < 1e-9);
  CHECK((flat_fit.q.base_orientation.toRotationMatrix().col(2) - Eigen::Vector3d::UnitZ()).norm() < 1e-9);
}

TEST_CASE("ChainIK clamps bends beyond the joint limit", "[simulation]") {
  const int n = 4;
  const double L = 0.02;
  const ChainIK ik(n, L, 0.5);
  Eigen::MatrixX3d zigzag(5, 3);
  zigzag << 0, 0, 0, L, 0, 0, L, L, 0, 2 * L, L, 0, 2 * L, 2 * L, 0;  // 90° bends
  const ChainIkResult fit = ik.solve(zigzag, Eigen::Quaterniond::Identity());
  CHECK(fit.clamped_joints >= 2);
  CHECK(fit.q.joint_angles.cwiseAbs().maxCoeff() <= 0.5 + 1e-12);
  for (int k = 0; k < n; ++k) CHECK(std::abs((fit.nodes.row(k + 1) - fit.nodes.row(k)).norm() - L) < 1e-12);
}
