// Bullet's inverse dynamics (MultiBodyTree built from the very btMultiBody) against Bullet's own
// forward dynamics, and our layout conversions (MultiBodyTree's floating-base conventions differ
// from its documentation in Bullet 3.24; see bullet_rope.cpp).
#include <catch2/catch.hpp>

#include <random>

#include "bullet_rope.hpp"

using namespace ropetrack::simulation;

namespace {
struct RandomState {
  ChainConfiguration q;
  Eigen::VectorXd u, du;
};
RandomState random_state(int num_links, std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-1, 1);
  RandomState s;
  // A generic base pose: translation not along the rotation axis (that case hides frame errors).
  s.q.base_position = Eigen::Vector3d(0.3 * uniform(rng), 0.4 + 0.1 * uniform(rng), 0.2 * uniform(rng));
  s.q.base_orientation = Eigen::Quaterniond(
      Eigen::AngleAxisd(3 * uniform(rng), Eigen::Vector3d(uniform(rng), uniform(rng), 1).normalized()));
  const int dofs = chain_num_dofs(num_links);
  s.q.joint_angles.resize(dofs - 6);
  for (int i = 0; i < dofs - 6; ++i) s.q.joint_angles(i) = 0.6 * uniform(rng);
  s.u.resize(dofs);
  s.du.resize(dofs);
  for (int i = 0; i < dofs; ++i) {
    s.u(i) = uniform(rng);
    s.du(i) = uniform(rng);
  }
  return s;
}
ChainConfiguration advance(const ChainConfiguration& q, const Eigen::VectorXd& u, double t) {
  ChainConfiguration out = q;
  const Eigen::Vector3d rotation = u.head<3>() * t;
  out.base_orientation =
      q.base_orientation * Eigen::Quaterniond(Eigen::AngleAxisd(rotation.norm(), rotation.normalized()));
  out.base_position += u.segment<3>(3) * t;
  out.joint_angles += u.tail(q.joint_angles.size()) * t;
  return out;
}
Eigen::VectorXd flatten(const Eigen::MatrixX3d& m) {
  Eigen::VectorXd v(3 * m.rows());
  for (Eigen::Index i = 0; i < m.rows(); ++i) v.segment<3>(3 * i) = m.row(i).transpose();
  return v;
}
}  // namespace

TEST_CASE("Inverse dynamics is consistent with Bullet's forward dynamics", "[simulation]") {
  detail::BulletRopeParams params;
  params.num_links = 12;
  params.link_length = 0.02;
  params.link_mass = 0.002;
  params.table_enabled = false;  // no contacts: pure multibody dynamics
  detail::BulletRope rope(params);
  REQUIRE(rope.num_dofs() == chain_num_dofs(12));
  std::mt19937 rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    const RandomState s = random_state(params.num_links, rng);
    rope.set_state(s.q, s.u);

    Eigen::MatrixX3d nodes, velocities;
    rope.node_kinematics(&nodes, &velocities);
    CHECK((nodes - chain_nodes(s.q, params.link_length)).cwiseAbs().maxCoeff() < 1e-12);
    const double eps = 1e-6;
    const Eigen::MatrixX3d fd_velocity = (chain_nodes(advance(s.q, s.u, eps), params.link_length) -
                                          chain_nodes(advance(s.q, s.u, -eps), params.link_length)) /
                                         (2 * eps);
    CHECK((velocities - fd_velocity).cwiseAbs().maxCoeff() < 1e-6);
    Eigen::MatrixXd jacobian;
    rope.node_jacobian(&jacobian);
    CHECK((jacobian * s.u - flatten(velocities)).cwiseAbs().maxCoeff() < 1e-9);

    // τ = M du + c(q,u)u + g ; M from the tree, symmetric; M du = ID(du) − ID(0).
    Eigen::VectorXd tau, tau_zero;
    rope.inverse_dynamics(s.du, &tau);
    rope.inverse_dynamics(Eigen::VectorXd::Zero(rope.num_dofs()), &tau_zero);
    Eigen::MatrixXd mass;
    rope.mass_matrix(&mass);
    CHECK((mass - mass.transpose()).cwiseAbs().maxCoeff() < 1e-15);
    CHECK((mass * s.du - (tau - tau_zero)).cwiseAbs().maxCoeff() < 1e-12);

    // Applying τ in Bullet gives exactly du (semi-implicit Euler: u⁺ = u + h·u̇).
    rope.add_generalized_force(tau);
    const double h = 1e-6;
    rope.step(h);
    const Eigen::VectorXd acceleration = (rope.velocity() - s.u) / h;
    INFO("trial " << trial << ": |u̇ − du| = " << (acceleration - s.du).norm() << " of |du| = " << s.du.norm());
    CHECK((acceleration - s.du).cwiseAbs().maxCoeff() < 1e-6);

    // Node forces are mapped by Jᵀ: u̇ = M⁻¹(Jᵀ F) on top of the τ that cancels c u + g.
    rope.set_state(s.q, s.u);
    Eigen::MatrixX3d forces = Eigen::MatrixX3d::Random(params.num_links + 1, 3) * 0.01;
    rope.add_node_forces(forces);
    rope.add_generalized_force(tau_zero);
    rope.step(h);
    const Eigen::VectorXd expected = mass.ldlt().solve(jacobian.transpose() * flatten(forces));
    CHECK(((rope.velocity() - s.u) / h - expected).cwiseAbs().maxCoeff() < 1e-5 * expected.cwiseAbs().maxCoeff());
  }
}
