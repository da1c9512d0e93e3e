#include "bullet_rope.hpp"

#include <Bullet3Common/b3AlignedAllocator.h>
#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
// Staged at configure time (cmake/BulletInverseDynamics.cmake): Debian ships the libraries only.
#include <BulletInverseDynamics/MultiBodyTree.hpp>
#include <InverseDynamics/MultiBodyTreeCreator.hpp>
#include <InverseDynamics/btMultiBodyTreeCreator.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <vector>

namespace ropetrack::simulation::detail {
namespace id = btInverseDynamics;

namespace {

// Layout of the Bullet multibody (N capsules, N-1 Cardan joints):
//   base                 = capsule 0 (free-floating)
//   Bullet link 2k       = connector of joint k: revolute about z ("yaw"), pivot at the end of
//                          capsule k, negligible mass, no collision shape
//   Bullet link 2k + 1   = capsule k+1: revolute about y ("pitch"), same pivot
// MultiBodyTree body index = Bullet link index + 1 (body 0 is the base).
int capsule_link(int capsule) { return capsule == 0 ? -1 : 2 * capsule - 1; }
int capsule_body(int capsule) { return capsule_link(capsule) + 1; }
int joint_point_body(int joint) { return 2 * joint + 1; }  // connector body: origin = joint point

// Mass of the connector body relative to a capsule: small enough to be negligible, large enough
// to keep the inverse-dynamics tree's mass parameters valid and Featherstone's recursion regular.
constexpr double kConnectorMassFraction = 1e-2;

btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d to_eigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
Eigen::Matrix3d to_eigen(const btMatrix3x3& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m[r][c];
  return out;
}
btQuaternion to_bt(const Eigen::Quaterniond& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
Eigen::Quaterniond to_eigen(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()); }
Eigen::Vector3d to_eigen(const id::vec3& v) { return Eigen::Vector3d(v(0), v(1), v(2)); }
Eigen::Matrix3d to_eigen(const id::mat33& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m(r, c);
  return out;
}

void check(int result, const char* what) {
  if (result == -1) throw std::runtime_error(std::string("Bullet inverse dynamics: ") + what + " failed");
}

}  // namespace

struct BulletRope::State {
  BulletRopeParams params;
  // Destruction runs bottom-up: the world is deleted (after removing its objects, see
  // ~BulletRope) before the solver, broadphase, dispatcher and configuration it points to.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btCapsuleShapeX> capsule_shape;  // inertia only (see the colliders below)
  std::unique_ptr<btSphereShape> node_sphere;
  std::unique_ptr<btCompoundShape> start_sphere_shape, both_spheres_shape;
  std::unique_ptr<btStaticPlaneShape> table_shape;
  std::unique_ptr<btCollisionObject> table;
  std::unique_ptr<btMultiBody> multibody;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<id::MultiBodyTree> tree;
  // ID-tree scratch vectors (allocated once).
  id::vecx id_q{0}, id_u{0}, id_du{0}, id_tau{0};
  id::matxx id_mass{0, 0};
  double total_mass = 0;
  Eigen::Matrix3d world_R_base() const { return to_eigen(multibody->getBaseWorldTransform().getBasis()); }
  btAlignedObjectArray<btQuaternion> scratch_rot;
  btAlignedObjectArray<btVector3> scratch_pos;

  int num_dofs() const { return 6 + 2 * (params.num_links - 1); }

  // Also when the constructor throws half way (out of memory: ulimit -v), every object the world
  // holds leaves it before the world is deleted, so that no world points to a freed object.
  ~State() {
    if (!world) return;
    if (table) world->removeCollisionObject(table.get());
    for (auto& collider : colliders) world->removeCollisionObject(collider.get());
    if (multibody) world->removeMultiBody(multibody.get());
    world.reset();
  }

  // Copies the current Bullet state into the ID tree's q and u. Base in the tree: q = x-y-z Euler
  // angles (world_R_base = Rx(α)Ry(β)Rz(γ)), then a position coordinate; u = angular velocity in the
  // base frame, then a linear-velocity coordinate. MultiBodyTree.hpp says the latter two are the
  // world position and velocity of the base origin (its centre of mass), but Bullet 3.24's
  // MultiBodyTreeImpl rotates the position by body_T_parent twice and the velocity by
  // body_T_parentᵀ (= world_R_base) instead of body_T_parent; the coordinates that yield the right
  // kinematics are q_pos = R_base p_world and u_lin = R_baseᵀ R_baseᵀ v_world. The tree's linear
  // acceleration coordinate is used unrotated (a_body = R_baseᵀ a_world) and its base force is the
  // body-frame force. All of this is checked against Bullet's forward dynamics and finite
  // differences in tests/estimator/simulation (inverse-dynamics consistency).
  // Our layout (chain_ik.hpp) uses (ω_body, v_world, joints) for u and u̇ and the dual
  // (moment_body, force_world, joint torques) for τ; the conversions are below.
  void load_tree_state() {
    const btTransform base = multibody->getBaseWorldTransform();
    const Eigen::Matrix3d world_R_base = to_eigen(base.getBasis());
    const Eigen::Vector3d euler = world_R_base.eulerAngles(0, 1, 2);
    const Eigen::Vector3d omega_body = world_R_base.transpose() * to_eigen(multibody->getBaseOmega());
    const Eigen::Vector3d velocity =
        world_R_base.transpose() * (world_R_base.transpose() * to_eigen(multibody->getBaseVel()));
    const Eigen::Vector3d position = world_R_base * to_eigen(base.getOrigin());
    for (int i = 0; i < 3; ++i) {
      id_q(i) = euler(i);
      id_q(3 + i) = position(i);
      id_u(i) = omega_body(i);
      id_u(3 + i) = velocity(i);
    }
    for (int l = 0; l < multibody->getNumLinks(); ++l) {
      id_q(6 + l) = multibody->getJointPos(l);
      id_u(6 + l) = multibody->getJointVel(l);
    }
  }
};

namespace {

// Bullet's default allocators (LinearMath's and Bullet3Common's) return NULL when memory runs out and Bullet writes
// through it (a segfault in btDefaultCollisionConfiguration's pools under `ulimit -v`). This one throws std::bad_alloc
// instead, which the daemon ends on with its out-of-memory status. Installed at static initialisation, before any
// Bullet allocation, so every block is freed by the allocator that made it.
void* aligned_alloc_or_throw(size_t size, int alignment) {
  void* p = nullptr;
  const size_t align = std::max<size_t>(static_cast<size_t>(alignment), sizeof(void*));
  if (::posix_memalign(&p, align, size ? size : 1) != 0) throw std::bad_alloc();
  return p;
}
void aligned_free(void* p) { std::free(p); }
const bool kAllocatorInstalled = [] {
  btAlignedAllocSetCustomAligned(aligned_alloc_or_throw, aligned_free);
  b3AlignedAllocSetCustomAligned(aligned_alloc_or_throw, aligned_free);  // the inverse dynamics' arrays
  return true;
}();

}  // namespace

BulletRope::BulletRope(const BulletRopeParams& params) : s_(std::make_unique<State>()) {
  (void)kAllocatorInstalled;
  State& s = *s_;
  s.params = params;
  const int n = params.num_links;
  const double length = params.link_length;
  const double radius = params.radius;

  s.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  s.dispatcher = std::make_unique<btCollisionDispatcher>(s.collision_config.get());
  s.broadphase = std::make_unique<btDbvtBroadphase>();
  s.solver = std::make_unique<btMultiBodyConstraintSolver>();
  s.world = std::make_unique<btMultiBodyDynamicsWorld>(s.dispatcher.get(), s.broadphase.get(), s.solver.get(),
                                                       s.collision_config.get());
  s.world->setGravity(btVector3(0, 0, -params.gravity));
  s.world->getSolverInfo().m_numIterations = params.solver_iterations;
  // Isotropic Coulomb friction: without this flag Bullet's multibody solver uses a single friction
  // direction fixed by the contact normal alone (btPlaneSpace1), i.e. no friction across it.
  s.world->getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;

  // Capsule along local x; total length = link length (cylinder part L − 2r), so consecutive
  // capsules meet at the joint points and the rope is exactly `num_links · L` long.
  s.capsule_shape = std::make_unique<btCapsuleShapeX>(radius, std::max(0.0, length - 2 * radius));
  btVector3 capsule_inertia;
  s.capsule_shape->calculateLocalInertia(params.link_mass, capsule_inertia);
  const double connector_mass = params.link_mass * kConnectorMassFraction;
  const btVector3 connector_inertia = capsule_inertia * kConnectorMassFraction;

  const int num_bt_links = 2 * (n - 1);
  s.multibody = std::make_unique<btMultiBody>(num_bt_links, params.link_mass, capsule_inertia,
                                              /*fixedBase=*/false, /*canSleep=*/false);
  for (int k = 0; k + 1 < n; ++k) {
    const int connector = 2 * k;
    const int capsule = 2 * k + 1;
    s.multibody->setupRevolute(connector, connector_mass, connector_inertia, capsule_link(k),
                               btQuaternion::getIdentity(), btVector3(0, 0, 1), btVector3(0.5 * length, 0, 0),
                               btVector3(0, 0, 0),
                               /*disableParentCollision=*/true);
    s.multibody->setupRevolute(capsule, params.link_mass, capsule_inertia, connector, btQuaternion::getIdentity(),
                               btVector3(0, 1, 0), btVector3(0, 0, 0), btVector3(0.5 * length, 0, 0),
                               /*disableParentCollision=*/true);
  }
  s.multibody->finalizeMultiDof();
  s.multibody->setHasSelfCollision(false);
  // Bullet's velocity-proportional damping is not part of the inverse-dynamics model: off, so
  // that the FL feed-forward cancels the dynamics exactly; damping comes from Kd and friction.
  s.multibody->setLinearDamping(0);
  s.multibody->setAngularDamping(0);
  s.multibody->setMaxCoordinateVelocity(1e3);
  s.multibody->setCanSleep(false);
  s.total_mass = params.link_mass * n + connector_mass * (n - 1);

  s.world->addMultiBody(s.multibody.get());
  // Table contact. A capsule is the sphere of radius r swept along its axis, so its distance to a
  // plane is the smaller of its two end spheres' distances: against the (only) collision partner,
  // the table plane, the capsule chain collides exactly like spheres of radius r at the nodes.
  // Each link carries the sphere at its start node (the last link also the one at its end), which
  // gives one contact per node instead of two coincident ones per joint from adjacent capsules —
  // half the contact rows for Bullet's multibody solver, whose cost is O(contacts × links).
  s.node_sphere = std::make_unique<btSphereShape>(radius);
  s.start_sphere_shape = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false, 1);
  s.start_sphere_shape->addChildShape(btTransform(btQuaternion::getIdentity(), btVector3(-0.5 * length, 0, 0)),
                                      s.node_sphere.get());
  s.both_spheres_shape = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false, 2);
  s.both_spheres_shape->addChildShape(btTransform(btQuaternion::getIdentity(), btVector3(-0.5 * length, 0, 0)),
                                      s.node_sphere.get());
  s.both_spheres_shape->addChildShape(btTransform(btQuaternion::getIdentity(), btVector3(0.5 * length, 0, 0)),
                                      s.node_sphere.get());
  const int rope_group = 2, table_group = 1;
  for (int c = 0; c < n; ++c) {
    const int link = capsule_link(c);
    auto collider = std::make_unique<btMultiBodyLinkCollider>(s.multibody.get(), link);
    collider->setCollisionShape(c + 1 < n ? s.start_sphere_shape.get() : s.both_spheres_shape.get());
    collider->setFriction(params.friction);
    collider->setRestitution(0);
    if (link < 0) {
      s.multibody->setBaseCollider(collider.get());
    } else {
      s.multibody->getLink(link).m_collider = collider.get();
    }
    s.colliders.push_back(std::move(collider));  // owned before the world refers to it
    s.world->addCollisionObject(s.colliders.back().get(), rope_group, table_group);
  }
  if (params.table_enabled) {
    // Clearance. Under feedback linearization g(q) cancels gravity, so a rope that follows its
    // targets on the table surface presses on it with ~zero force, yet Bullet's multibody solver
    // turns every contact within the collision margin into three constraint rows and sets each up
    // over all links (O(contacts × links): 72 % of the Bullet step, 50 contacts). The simulated
    // table therefore lies `table_clearance` below the estimated one (z = 0), and a contact point
    // becomes a constraint only once it is within half the clearance of that lowered plane, i.e.
    // once the rope is pushed at least clearance/2 into the estimated surface (a bad target, a
    // jump, the PD law resting on the table). The accuracy table is unchanged by it to 0.1 mm for
    // the full method (docs/performance.md, "Where the time goes"). Half the clearance, not zero: the constraint then
    // engages before the rope reaches the lowered plane, so a rope moving down at v is caught with clearance/2 to spare
    // in one step rather than after penetrating.
    s.table_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), -params.table_clearance);
    s.table = std::make_unique<btCollisionObject>();
    s.table->setCollisionShape(s.table_shape.get());
    if (params.table_clearance > 0) s.table->setContactProcessingThreshold(0.5 * params.table_clearance);
    // Bullet multiplies the two friction coefficients: the table's 1 leaves the rope's μ.
    s.table->setFriction(1.0);
    s.table->setRestitution(0);
    s.world->addCollisionObject(s.table.get(), table_group, rope_group);
  }

  id::btMultiBodyTreeCreator creator;
  check(creator.createFromBtMultiBody(s.multibody.get(), false), "createFromBtMultiBody");
  s.tree.reset(id::CreateMultiBodyTree(creator));
  if (!s.tree) throw std::runtime_error("Bullet inverse dynamics: CreateMultiBodyTree failed");
  id::vec3 gravity;
  gravity(0) = 0;
  gravity(1) = 0;
  gravity(2) = -params.gravity;
  check(s.tree->setGravityInWorldFrame(gravity), "setGravityInWorldFrame");
  if (s.tree->numDoFs() != s.num_dofs()) throw std::runtime_error("Bullet inverse dynamics: DOF count mismatch");
  const int dofs = s.num_dofs();
  s.id_q.resize(dofs);
  s.id_u.resize(dofs);
  s.id_du.resize(dofs);
  s.id_tau.resize(dofs);
  s.id_mass.resize(dofs, dofs);
}

BulletRope::~BulletRope() = default;  // State's destructor takes the objects out of the world

int BulletRope::num_links() const { return s_->params.num_links; }
int BulletRope::num_dofs() const { return s_->num_dofs(); }
double BulletRope::total_mass() const { return s_->total_mass; }

void BulletRope::set_state(const ChainConfiguration& q, const Eigen::VectorXd& u) {
  State& s = *s_;
  btMultiBody& mb = *s.multibody;
  const Eigen::Quaterniond orientation = q.base_orientation.normalized();
  btTransform base;
  base.setOrigin(to_bt(q.base_position));
  base.setRotation(to_bt(orientation));
  mb.setBaseWorldTransform(base);
  mb.setBaseOmega(to_bt(orientation * Eigen::Vector3d(u.head<3>())));
  mb.setBaseVel(to_bt(Eigen::Vector3d(u.segment<3>(3))));
  for (int l = 0; l < mb.getNumLinks(); ++l) {
    mb.setJointPos(l, q.joint_angles(l));
    mb.setJointVel(l, u(6 + l));
  }
  mb.clearForcesAndTorques();
  mb.forwardKinematics(s.scratch_rot, s.scratch_pos);
  mb.updateCollisionObjectWorldTransforms(s.scratch_rot, s.scratch_pos);
}

ChainConfiguration BulletRope::configuration() const {
  const btMultiBody& mb = *s_->multibody;
  ChainConfiguration q;
  const btTransform base = mb.getBaseWorldTransform();
  q.base_position = to_eigen(base.getOrigin());
  q.base_orientation = to_eigen(base.getRotation()).normalized();
  q.joint_angles.resize(mb.getNumLinks());
  for (int l = 0; l < mb.getNumLinks(); ++l) q.joint_angles(l) = mb.getJointPos(l);
  return q;
}

Eigen::VectorXd BulletRope::velocity() const {
  const btMultiBody& mb = *s_->multibody;
  Eigen::VectorXd u(num_dofs());
  const Eigen::Matrix3d world_R_base = to_eigen(mb.getBaseWorldTransform().getBasis());
  u.head<3>() = world_R_base.transpose() * to_eigen(mb.getBaseOmega());
  u.segment<3>(3) = to_eigen(mb.getBaseVel());
  for (int l = 0; l < mb.getNumLinks(); ++l) u(6 + l) = mb.getJointVel(l);
  return u;
}

bool BulletRope::state_is_finite() const {
  const btMultiBody& mb = *s_->multibody;
  const btTransform base = mb.getBaseWorldTransform();
  if (!to_eigen(base.getOrigin()).allFinite() || !to_eigen(base.getRotation()).coeffs().allFinite()) return false;
  if (!to_eigen(mb.getBaseVel()).allFinite() || !to_eigen(mb.getBaseOmega()).allFinite()) return false;
  for (int l = 0; l < mb.getNumLinks(); ++l) {
    if (!std::isfinite(mb.getJointPos(l)) || !std::isfinite(mb.getJointVel(l))) return false;
  }
  return true;
}

void BulletRope::node_kinematics(Eigen::MatrixX3d* nodes, Eigen::MatrixX3d* velocities,
                                 Eigen::VectorXd* link_spin_rates) {
  State& s = *s_;
  const int n = s.params.num_links;
  const double length = s.params.link_length;
  s.load_tree_state();
  check(s.tree->calculatePositionAndVelocityKinematics(s.id_q, s.id_u), "kinematics");
  nodes->resize(n + 1, 3);
  velocities->resize(n + 1, 3);
  id::vec3 origin, velocity, omega;
  id::mat33 world_T_body;
  // A point at `offset` (body frame) on body `body`.
  auto body_point = [&](int body, const Eigen::Vector3d& offset, int row) {
    check(s.tree->getBodyOrigin(body, &origin), "getBodyOrigin");
    check(s.tree->getBodyTransform(body, &world_T_body), "getBodyTransform");
    check(s.tree->getBodyLinearVelocity(body, &velocity), "getBodyLinearVelocity");
    check(s.tree->getBodyAngularVelocity(body, &omega), "getBodyAngularVelocity");
    const Eigen::Vector3d r = to_eigen(world_T_body) * offset;
    nodes->row(row) = (to_eigen(origin) + r).transpose();
    velocities->row(row) = (to_eigen(velocity) + to_eigen(omega).cross(r)).transpose();
  };
  body_point(capsule_body(0), Eigen::Vector3d(-0.5 * length, 0, 0), 0);
  for (int joint = 0; joint + 1 < n; ++joint) body_point(joint_point_body(joint), Eigen::Vector3d::Zero(), joint + 1);
  body_point(capsule_body(n - 1), Eigen::Vector3d(length, 0, 0), n);
  if (link_spin_rates) {
    link_spin_rates->resize(n);
    for (int c = 0; c < n; ++c) {
      check(s.tree->getBodyTransform(capsule_body(c), &world_T_body), "getBodyTransform");
      check(s.tree->getBodyAngularVelocity(capsule_body(c), &omega), "getBodyAngularVelocity");
      (*link_spin_rates)(c) = to_eigen(world_T_body).col(0).dot(to_eigen(omega));
    }
  }
}

void BulletRope::inverse_dynamics(const Eigen::VectorXd& du, Eigen::VectorXd* tau) {
  State& s = *s_;
  s.load_tree_state();
  const Eigen::Matrix3d R = s.world_R_base();
  for (int i = 0; i < s.num_dofs(); ++i) s.id_du(i) = du(i);
  const Eigen::Vector3d linear_acceleration_body = R.transpose() * du.segment<3>(3);
  for (int i = 0; i < 3; ++i) s.id_du(3 + i) = linear_acceleration_body(i);
  check(s.tree->calculateInverseDynamics(s.id_q, s.id_u, s.id_du, &s.id_tau), "calculateInverseDynamics");
  tau->resize(s.num_dofs());
  for (int i = 0; i < s.num_dofs(); ++i) (*tau)(i) = s.id_tau(i);
  tau->segment<3>(3) = R * tau->segment<3>(3);  // base force: body → world
}

void BulletRope::mass_matrix(Eigen::MatrixXd* mass) {
  State& s = *s_;
  s.load_tree_state();
  check(s.tree->calculateMassMatrix(s.id_q, &s.id_mass), "calculateMassMatrix");
  const int dofs = s.num_dofs();
  mass->resize(dofs, dofs);
  for (int r = 0; r < dofs; ++r)
    for (int c = 0; c < dofs; ++c) (*mass)(r, c) = s.id_mass(r, c);
  // M in our layout: Sᵀ M_tree S with S = diag(I, R_baseᵀ, I) (u̇_tree,lin = R_baseᵀ u̇_lin).
  const Eigen::Matrix3d Rt = s.world_R_base().transpose();
  mass->middleRows<3>(3) = (Rt.transpose() * mass->middleRows<3>(3)).eval();
  mass->middleCols<3>(3) = (mass->middleCols<3>(3) * Rt).eval();
}

void BulletRope::node_jacobian(Eigen::MatrixXd* jacobian, Eigen::MatrixXd* spin_jacobian) {
  State& s = *s_;
  const int n = s.params.num_links;
  const int dofs = s.num_dofs();
  const double length = s.params.link_length;
  s.load_tree_state();
  check(s.tree->calculateJacobians(s.id_q), "calculateJacobians");
  jacobian->setZero(3 * (n + 1), dofs);
  id::mat3x jac_trans(3, dofs), jac_rot(3, dofs);
  id::mat33 world_T_body;
  auto body_point = [&](int body, const Eigen::Vector3d& offset, int node) {
    check(s.tree->getBodyJacobianTrans(body, &jac_trans), "getBodyJacobianTrans");
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    if (!offset.isZero()) {
      check(s.tree->getBodyJacobianRot(body, &jac_rot), "getBodyJacobianRot");
      check(s.tree->getBodyTransform(body, &world_T_body), "getBodyTransform");
      r = to_eigen(world_T_body) * offset;
    }
    for (int c = 0; c < dofs; ++c) {
      Eigen::Vector3d column(jac_trans(0, c), jac_trans(1, c), jac_trans(2, c));
      if (!offset.isZero()) column += Eigen::Vector3d(jac_rot(0, c), jac_rot(1, c), jac_rot(2, c)).cross(r);
      jacobian->block<3, 1>(3 * node, c) = column;
    }
  };
  body_point(capsule_body(0), Eigen::Vector3d(-0.5 * length, 0, 0), 0);
  for (int joint = 0; joint + 1 < n; ++joint) body_point(joint_point_body(joint), Eigen::Vector3d::Zero(), joint + 1);
  body_point(capsule_body(n - 1), Eigen::Vector3d(length, 0, 0), n);
  // Columns of the tree's linear-velocity coordinate → world base velocity (see load_tree_state).
  const Eigen::Matrix3d Rt = s.world_R_base().transpose();
  jacobian->middleCols<3>(3) = (jacobian->middleCols<3>(3) * (Rt * Rt)).eval();
  if (spin_jacobian) {
    spin_jacobian->resize(n, dofs);
    for (int c = 0; c < n; ++c) {
      check(s.tree->getBodyJacobianRot(capsule_body(c), &jac_rot), "getBodyJacobianRot");
      check(s.tree->getBodyTransform(capsule_body(c), &world_T_body), "getBodyTransform");
      const Eigen::Vector3d axis = to_eigen(world_T_body).col(0);
      for (int k = 0; k < dofs; ++k)
        (*spin_jacobian)(c, k) = axis.dot(Eigen::Vector3d(jac_rot(0, k), jac_rot(1, k), jac_rot(2, k)));
    }
    // Base linear coordinates do not rotate anything (rows are zero there either way).
    spin_jacobian->middleCols<3>(3) = (spin_jacobian->middleCols<3>(3) * (Rt * Rt)).eval();
  }
}

void BulletRope::add_generalized_force(const Eigen::VectorXd& tau) {
  btMultiBody& mb = *s_->multibody;
  // Base: moment in the base frame, force in world (our layout).
  const btMatrix3x3 world_R_base = mb.getBaseWorldTransform().getBasis();
  mb.addBaseTorque(world_R_base * btVector3(tau(0), tau(1), tau(2)));
  mb.addBaseForce(btVector3(tau(3), tau(4), tau(5)));
  for (int l = 0; l < mb.getNumLinks(); ++l) mb.addJointTorque(l, tau(6 + l));
}

void BulletRope::add_node_forces(const Eigen::MatrixX3d& forces) {
  btMultiBody& mb = *s_->multibody;
  const int n = s_->params.num_links;
  const double length = s_->params.link_length;
  // A force F at point p of a link is F at its centre of mass plus the moment (p − c) × F.
  auto apply = [&](int capsule, double along, const Eigen::Vector3d& force) {
    const int link = capsule_link(capsule);
    const btTransform& world_T_link = link < 0 ? mb.getBaseWorldTransform() : mb.getLink(link).m_cachedWorldTransform;
    const btVector3 lever = world_T_link.getBasis() * btVector3(along, 0, 0);
    const btVector3 f = to_bt(force);
    if (link < 0) {
      mb.addBaseForce(f);
      mb.addBaseTorque(lever.cross(f));
    } else {
      mb.addLinkForce(link, f);
      mb.addLinkTorque(link, lever.cross(f));
    }
  };
  // Node i (i < N) is the start of capsule i; node N the end of the last capsule. Capsule frames
  // sit at their centres in Bullet.
  for (int i = 0; i < n; ++i) apply(i, -0.5 * length, forces.row(i).transpose());
  apply(n - 1, 0.5 * length, forces.row(n).transpose());
}

void BulletRope::add_link_spin_torques(const Eigen::VectorXd& torques) {
  btMultiBody& mb = *s_->multibody;
  for (int c = 0; c < s_->params.num_links; ++c) {
    const int link = capsule_link(c);
    const btTransform& world_T_link = link < 0 ? mb.getBaseWorldTransform() : mb.getLink(link).m_cachedWorldTransform;
    const btVector3 torque = world_T_link.getBasis().getColumn(0) * torques(c);
    if (link < 0) {
      mb.addBaseTorque(torque);
    } else {
      mb.addLinkTorque(link, torque);
    }
  }
}

void BulletRope::step(double dt) {
  State& s = *s_;
  s.world->stepSimulation(dt, 0, dt);
  s.multibody->clearForcesAndTorques();
  s.multibody->forwardKinematics(s.scratch_rot, s.scratch_pos);
}

int BulletRope::num_solved_contacts() const {
  int count = 0;
  btDispatcher* dispatcher = s_->world->getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    for (int p = 0; p < manifold->getNumContacts(); ++p)
      count += manifold->getContactPoint(p).getDistance() <= manifold->getContactProcessingThreshold();
  }
  return count;
}

}  // namespace ropetrack::simulation::detail
