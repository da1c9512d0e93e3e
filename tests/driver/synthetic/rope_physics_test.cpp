// Tests of the XPBD rope simulator that moves the synthetic scenes' rope (driver/synthetic/src/rope_physics).
// Every scenario is fixed (no randomness, no clocks); the numbers in the comments were measured with the
// defaults (81 particles, 30 substeps per 1/30 s frame). Run with -s to see the measured values.
#include "rope_physics.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using ropetrack::synthetic::detail::RopePhysics;
using Params = RopePhysics::Params;
using Eigen::Vector3d;

constexpr double kDt = 1.0 / 30.0;
constexpr double kR = 0.005;  // default radius: a rope on the table has z = kR
constexpr double kPi = 3.14159265358979323846;

Eigen::MatrixX3d straight(const Vector3d& a, const Vector3d& b) {
  Eigen::MatrixX3d m(2, 3);
  m.row(0) = a.transpose();
  m.row(1) = b.transpose();
  return m;
}

/// Minimum-jerk profile 0 -> 1 for u in [0, 1] (peak slope 1.875).
double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

double max_speed(const RopePhysics& rope) { return std::sqrt(rope.velocities().colwise().squaredNorm().maxCoeff()); }

/// Worst segment strain and worst total-length error seen over the frames of a run.
struct LengthWatch {
  double max_strain = 0;
  double max_length_error = 0;  // |current length - L| / L
  void see(const RopePhysics& rope) {
    max_strain = std::max(max_strain, rope.max_segment_strain());
    max_length_error =
        std::max(max_length_error, std::fabs(rope.current_length() - rope.params().length) / rope.params().length);
  }
};

/// Mean discrete curvature (turning angle / l) at particles [c - k, c + k].
double mean_curvature(const RopePhysics& rope, int c, int k) {
  const Eigen::Matrix3Xd& x = rope.positions();
  double sum = 0;
  for (int i = c - k; i <= c + k; ++i) {
    const Vector3d a = (x.col(i) - x.col(i - 1)).normalized();
    const Vector3d b = (x.col(i + 1) - x.col(i)).normalized();
    sum += std::acos(std::clamp(a.dot(b), -1.0, 1.0)) / rope.segment_length();
  }
  return sum / (2 * k + 1);
}

}  // namespace

TEST_CASE("rope_physics: an end dragged along a curve and pulled fast keeps the rope inextensible",
          "[synthetic][rope_physics]") {
  SECTION("dragged along a circle of radius 0.3 m at 0.3 m/s for 3 s (starting abruptly)") {
    RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}));
    const Vector3d h0 = rope.point_at(0);
    const int g = rope.grasp(0, h0);
    LengthWatch watch;
    const double radius = 0.3, speed = 0.3;
    for (int f = 1; f <= 90; ++f) {
      const double a = speed / radius * f * kDt;
      rope.move_grasp(g, h0 + Vector3d(-radius * std::sin(a), radius * (1 - std::cos(a)), 0.0));
      rope.step(kDt);
      watch.see(rope);
      REQUIRE(rope.positions().allFinite());
    }
    // Measured: strain 3.0e-4, length error 1.2e-5.
    CHECK(watch.max_strain < 0.01);
    CHECK(watch.max_length_error < 0.005);
    // The rope was really dragged: its far end moved.
    CHECK((rope.point_at(1.0) - Vector3d(1, 0, kR)).norm() > 0.1);
  }
  SECTION("pulled back and up with a minimum-jerk profile peaking at 0.8 m/s") {
    RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}));
    const Vector3d h0 = rope.point_at(0);
    const int g = rope.grasp(0, h0);
    const double distance = 0.5, peak = 0.8;
    const double duration = 1.875 * distance / peak;
    const Vector3d direction = Vector3d(-0.6, 0.75, 0.2).normalized();
    LengthWatch watch;
    double fastest = 0;
    Vector3d last = h0;
    for (int f = 1; f <= static_cast<int>(std::ceil(duration / kDt)) + 15; ++f) {
      const Vector3d target = h0 + distance * min_jerk(f * kDt / duration) * direction;
      fastest = std::max(fastest, (target - last).norm() / kDt);
      last = target;
      rope.move_grasp(g, target);
      rope.step(kDt);
      watch.see(rope);
      REQUIRE(rope.positions().allFinite());
    }
    CHECK(fastest > 0.79);
    // Measured: strain 1.1e-3, length error 5e-6.
    CHECK(watch.max_strain < 0.01);
    CHECK(watch.max_length_error < 0.005);
  }
}

TEST_CASE("rope_physics: a rope resting on the table stays put", "[synthetic][rope_physics]") {
  // An S-shaped rope laid 2 mm above the table: it drops, and bending would unroll it without friction.
  Eigen::MatrixX3d s_curve(200, 3);
  for (int k = 0; k < 200; ++k) {
    const double u = k / 199.0 * 1.3;
    s_curve.row(k) = Eigen::RowVector3d(0.6 * u, 0.12 * std::sin(2 * kPi * u / 0.9), kR + 0.002);
  }
  auto motion_after_settling = [&](const Params& params, double* z_min, double* z_max) {
    RopePhysics rope(s_curve, params);
    rope.settle(60);
    const Eigen::Matrix3Xd before = rope.positions();
    rope.settle(90);
    *z_min = rope.positions().row(2).minCoeff();
    *z_max = rope.positions().row(2).maxCoeff();
    return (rope.positions() - before).colwise().norm().maxCoeff();
  };
  double z_min = 0, z_max = 0;
  const double motion = motion_after_settling(Params(), &z_min, &z_max);
  CHECK(motion < 0.5e-3);  // measured 0
  CHECK(z_min >= kR - 1e-4);
  CHECK(z_max <= kR + 1e-3);

  // Control: without friction the same rope keeps moving (so the checks above can fail).
  Params slippery;
  slippery.static_friction = slippery.kinetic_friction = 0.0;
  CHECK(motion_after_settling(slippery, &z_min, &z_max) > 5e-3);
}

TEST_CASE("rope_physics: table friction holds back a rope dragged by one end", "[synthetic][rope_physics]") {
  // Rope along +y; end 0 dragged 0.3 m along +x (minimum jerk, 1 s), then held for 1 s.
  struct Result {
    double far_end;  // far end displacement at the end
    double mean;  // mean particle displacement at the end
    double coasting;  // largest particle displacement during the hold
    double speed_after;  // largest particle speed at the end
  };
  auto drag = [](double mu_s, double mu_k) {
    Params params;
    params.static_friction = mu_s;
    params.kinetic_friction = mu_k;
    RopePhysics rope(straight({0, 0, kR}, {0, 1, kR}), params);
    const Eigen::Matrix3Xd start = rope.positions();
    const Vector3d h0 = rope.point_at(0);
    const int g = rope.grasp(0, h0);
    Eigen::Matrix3Xd at_stop;
    for (int f = 1; f <= 60; ++f) {
      rope.move_grasp(g, h0 + Vector3d(0.3 * min_jerk(f / 30.0), 0, 0));
      rope.step(kDt);
      if (f == 30) at_stop = rope.positions();
    }
    const int last = rope.particle_count() - 1;
    return Result{(rope.positions().col(last) - start.col(last)).norm(),
                  (rope.positions() - start).colwise().norm().mean(),
                  (rope.positions() - at_stop).colwise().norm().maxCoeff(), max_speed(rope)};
  };
  const Result rough = drag(0.5, 0.4);
  const Result smooth = drag(0.0, 0.0);
  // Measured: far end 0.083 m with friction, 0.186 m without; mean 0.126 vs 0.179 m; coasting 1e-6 vs 0.12 m.
  CHECK(rough.far_end > 0.01);  // the rest of the rope is dragged along
  CHECK(rough.far_end < 0.5 * smooth.far_end);
  CHECK(rough.mean < 0.8 * smooth.mean);
  CHECK(rough.coasting < 1e-4);  // stops with the hand (measured 1e-6) ...
  CHECK(rough.speed_after < 1e-6);
  CHECK(smooth.coasting > 0.02);  // ... while the frictionless rope keeps sliding
  CHECK(smooth.speed_after > 0.02);
}

TEST_CASE("rope_physics: the position-based Coulomb rule", "[synthetic][rope_physics]") {
  using ropetrack::synthetic::detail::friction_displacement;
  const double d = 1e-5;  // normal correction of the substep
  // Static: below mu_s * d the tangential displacement is cancelled.
  CHECK(friction_displacement({4.9e-6, 0}, d, 0.5, 0.4).isZero(0));
  CHECK(friction_displacement({3e-6, -3e-6}, d, 0.5, 0.0).isZero(0));
  // Kinetic: at or above mu_s * d it is shortened by mu_k * d along itself.
  CHECK((friction_displacement({5e-6, 0}, d, 0.5, 0.4) - Eigen::Vector2d(1e-6, 0)).norm() < 1e-18);
  CHECK((friction_displacement({0, -2e-5}, d, 0.5, 0.4) - Eigen::Vector2d(0, -1.6e-5)).norm() < 1e-18);
  CHECK((friction_displacement({3e-5, 4e-5}, d, 0.5, 0.4) - Eigen::Vector2d(2.76e-5, 3.68e-5)).norm() < 1e-18);
  // Never reversed; frictionless and contact-free cases pass through.
  CHECK(friction_displacement({5e-6, 0}, d, 0.5, 0.5).isZero(0));
  CHECK(friction_displacement({5e-6, 1e-6}, d, 0.0, 0.0) == Eigen::Vector2d(5e-6, 1e-6));
  CHECK(friction_displacement({5e-6, 1e-6}, 0.0, 0.5, 0.4) == Eigen::Vector2d(5e-6, 1e-6));
  CHECK(friction_displacement({0, 0}, d, 0.0, 0.0).isZero(0));
}

TEST_CASE("rope_physics: a rope let go while sliding stops after the Coulomb distance", "[synthetic][rope_physics]") {
  // Pulled along its axis at 0.5 m/s, then released: dv/dt = -mu_k g - c v (c = damping), so it slides
  // d = v0/c - mu_k g/c^2 ln(1 + c v0/(mu_k g)) further.
  const Params params;
  RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}), params);
  const Vector3d h0 = rope.point_at(1.0);
  const int g = rope.grasp(1.0, h0);
  const double v0 = 0.5;
  double x = 0;  // hand displacement: 0.3 s linear velocity ramp, then constant speed
  for (int f = 1; f <= 30; ++f) {
    const double t = f * kDt;
    x = t < 0.3 ? 0.5 * v0 * t * t / 0.3 : 0.5 * v0 * 0.3 + v0 * (t - 0.3);
    rope.move_grasp(g, h0 + Vector3d(x, 0, 0));
    rope.step(kDt);
  }
  rope.release(g);
  const double tail_at_release = rope.point_at(0).x();
  CHECK(rope.velocities()(0, 0) == Approx(v0).epsilon(0.02));
  rope.settle(45);
  const double a = params.kinetic_friction * params.gravity, c = params.damping;
  const double expected = v0 / c - a / (c * c) * std::log1p(c * v0 / a);  // 0.0308 m
  CHECK(rope.point_at(0).x() - tail_at_release == Approx(expected).epsilon(0.05));
  CHECK(max_speed(rope) < 1e-6);
}

TEST_CASE("rope_physics: bending stiffness shapes a rope lifted at its middle", "[synthetic][rope_physics]") {
  struct Result {
    double radius;  // 1 / mean curvature within +-3 particles (+-3.75 cm) of the grasp
    double lifted_length;  // arc length from the grasp to the first particle on the table
  };
  auto lift = [](double stiffness) {
    Params params;
    params.bending_stiffness = stiffness;
    RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}), params);
    const Vector3d h0 = rope.point_at(0.5);
    const int g = rope.grasp(0.5, h0);
    for (int f = 1; f <= 60; ++f) {  // 0.1 m up in 1 s, 1 s hold
      rope.move_grasp(g, h0 + Vector3d(0, 0, 0.1 * min_jerk(f / 30.0)));
      rope.step(kDt);
    }
    const int c = rope.grasp_particle(g);
    int touch = c;
    while (touch > 0 && rope.positions()(2, touch) > kR + 1e-4) --touch;
    return Result{1.0 / mean_curvature(rope, c, 3), (c - touch) * rope.segment_length()};
  };
  const Result soft = lift(5e-4), stiff = lift(2e-3);
  // Measured: radius 0.079 m vs 0.128 m; lifted length 0.26 m vs 0.34 m.
  CHECK(stiff.radius > 1.4 * soft.radius);
  CHECK(stiff.lifted_length > soft.lifted_length + 0.03);
}

TEST_CASE("rope_physics: bending stiffness is EI (cantilever deflection)", "[synthetic][rope_physics]") {
  // A 0.1 m rope clamped at one end (grasps on particles 0 and 1), no table: tip deflection q L^4 / (8 EI)
  // for small deflections (here 2.9 mm, 3 % of L). Damping 5/s lets it settle in 3 s.
  Params params;
  params.length = 0.1;
  params.bending_stiffness = 5e-3;
  params.damping = 5.0;
  params.table = false;
  RopePhysics rope(straight({0, 0, 1}, {0.1, 0, 1}), params);
  rope.grasp(0.0, rope.point_at(0.0));
  rope.grasp(rope.segment_length(), rope.point_at(rope.segment_length()));
  for (int f = 0; f < 90; ++f) rope.step(kDt);
  const double q = rope.mass() / params.length * params.gravity;
  const double expected = q * std::pow(params.length, 4) / (8 * params.bending_stiffness);
  CHECK(1.0 - rope.point_at(params.length).z() == Approx(expected).epsilon(0.05));
  CHECK(max_speed(rope) < 1e-4);
}

TEST_CASE("rope_physics: axial compliance is 1/EA (a hanging rope's elongation)", "[synthetic][rope_physics]") {
  // Hung from its top end: elongation m g L / (2 EA) (discretised: the weight below each segment).
  Params params;
  params.axial_compliance = 1.0 / 10.0;  // EA = 10 N
  params.damping = 5.0;
  params.table = false;
  RopePhysics rope(straight({0, 0, 2}, {0, 0, 1}), params);
  rope.grasp(0.0, rope.point_at(0.0));
  for (int f = 0; f < 150; ++f) rope.step(kDt);
  const int p = rope.particle_count();
  const double m = rope.mass() / (p - 1);  // segment mass; end particles carry m/2
  double expected = 0;
  for (int j = 0; j < p - 1; ++j) {  // segment j carries the weight of particles j+1 .. p-1
    const double tension = ((p - 2 - j) * m + 0.5 * m) * params.gravity;
    expected += tension * rope.segment_length() * params.axial_compliance;
  }
  CHECK(rope.current_length() - params.length == Approx(expected).epsilon(0.02));  // 0.058 m
}

TEST_CASE("rope_physics: a grasped point follows its target and falls back when released",
          "[synthetic][rope_physics]") {
  RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}));
  const Vector3d h0 = rope.point_at(0.25);
  const int g = rope.grasp(0.25, h0);
  REQUIRE(rope.grasp_arc_length(g) == Approx(0.25));
  double worst = 0;
  Vector3d target = h0;
  for (int f = 1; f <= 30; ++f) {  // lift 0.15 m in 1 s
    target = h0 + Vector3d(0, 0, 0.15 * min_jerk(f / 30.0));
    rope.move_grasp(g, target);
    rope.step(kDt);
    worst = std::max(worst, (rope.point_at(rope.grasp_arc_length(g)) - target).norm());
  }
  const Vector3d centre = target - Vector3d(0.15, 0, 0);
  const double omega = 0.6 / 0.15;  // 0.6 m/s around a circle of radius 0.15 m, for 2 s
  for (int f = 1; f <= 60; ++f) {
    const double a = omega * f * kDt;
    target = centre + 0.15 * Vector3d(std::cos(a), std::sin(a), 0);
    rope.move_grasp(g, target);
    rope.step(kDt);
    worst = std::max(worst, (rope.point_at(rope.grasp_arc_length(g)) - target).norm());
    REQUIRE(rope.positions().allFinite());
  }
  CHECK(worst < 1e-3);
  CHECK(worst < 1e-12);  // the grasped particle is kinematic: exactly on its target
  rope.release(g);
  CHECK_FALSE(rope.has_grasp(g));
  int frames = 0;
  while (frames < 30 && rope.point_at(0.25).z() > kR + 1e-3) {
    rope.step(kDt);
    ++frames;
  }
  CHECK(rope.point_at(0.25).z() <= kR + 1e-3);  // measured: 5 frames
  CHECK(rope.max_segment_strain() < 0.01);
}

TEST_CASE("rope_physics: two grasps fold a straight rope into a U", "[synthetic][rope_physics]") {
  RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}));
  const Vector3d a0 = rope.point_at(0.0), b0 = rope.point_at(1.0);
  const int ga = rope.grasp(0.0, a0), gb = rope.grasp(1.0, b0);
  LengthWatch watch;
  for (int f = 1; f <= 60; ++f) {  // both ends forward (+y) 0.4 m and together to 0.2 m apart, in 2 s
    const double u = min_jerk(f / 60.0);
    rope.move_grasp(ga, a0 + Vector3d(0.4 * u, 0.4 * u, 0.02 * u));
    rope.move_grasp(gb, b0 + Vector3d(-0.4 * u, 0.4 * u, 0.02 * u));
    rope.step(kDt);
    watch.see(rope);
    REQUIRE(rope.positions().allFinite());
  }
  rope.release_all();
  rope.settle(30);
  watch.see(rope);
  REQUIRE(rope.positions().allFinite());
  const Vector3d end_a = rope.point_at(0.0), end_b = rope.point_at(1.0), middle = rope.point_at(0.5);
  CHECK((end_a - end_b).norm() < 0.3);
  // A U, not a line: the bend (held back by friction) is well behind the ends.
  CHECK(0.5 * (end_a + end_b).y() - middle.y() > 0.25);
  CHECK(watch.max_strain < 0.01);
  CHECK(watch.max_length_error < 0.005);
}

TEST_CASE("rope_physics: taut and over-stretched ropes stay calm", "[synthetic][rope_physics]") {
  // Two hands lift a rope 0.3 m (1 s) with its ends 0.9 m apart, spread them to `spread` (2 s), and hold
  // (2 s). Returns the largest frame-to-frame particle motion during the last second of the hold.
  auto hold = [](double spread, RopePhysics& rope) {
    const int ga = rope.grasp(0.0, rope.point_at(0.0)), gb = rope.grasp(1.0, rope.point_at(1.0));
    double jitter = 0;
    Eigen::Matrix3Xd last = rope.positions();
    for (int f = 1; f <= 150; ++f) {
      const double up = 0.3 * min_jerk(f / 30.0);
      const double half = 0.5 * (0.9 + (spread - 0.9) * min_jerk((f - 30) / 60.0));
      rope.move_grasp(ga, Vector3d(0.5 - half, 0, kR + up));
      rope.move_grasp(gb, Vector3d(0.5 + half, 0, kR + up));
      rope.step(kDt);
      REQUIRE(rope.positions().allFinite());
      if (f > 120) jitter = std::max(jitter, (rope.positions() - last).colwise().norm().maxCoeff());
      last = rope.positions();
    }
    return jitter;
  };
  SECTION("held with 0.1 % slack (sagging 2 cm, about 7 N of tension)") {
    RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}));
    CHECK(hold(0.999, rope) < 0.5e-3);  // measured 0.05 mm
    CHECK(rope.max_segment_strain() < 1e-3);
    CHECK(rope.point_at(0.5).z() < kR + 0.3 - 0.01);  // it still sags
    CHECK(rope.taut_substeps() == 0);
  }
  SECTION("spread 2 % further than its length: laid straight and stretched evenly") {
    RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}));
    CHECK(hold(1.02, rope) < 1e-9);
    CHECK(rope.current_length() == Approx(1.02));
    CHECK(rope.max_segment_strain() == Approx(0.02));
    CHECK(std::fabs(rope.point_at(0.5).z() - (kR + 0.3)) < 1e-9);
    CHECK(rope.taut_substeps() > 0);
  }
  SECTION("pulled 10 % beyond its length on the table, then back") {
    RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}));
    const Vector3d a0 = rope.point_at(0.0), b0 = rope.point_at(1.0);
    const int ga = rope.grasp(0.0, a0), gb = rope.grasp(1.0, b0);
    double fastest = 0;
    for (int f = 1; f <= 120; ++f) {  // apart by 0.1 m in 1 s, hold 1 s, back in 1 s, hold 1 s
      const double u = f <= 60 ? std::min(1.0, f / 30.0) : std::max(0.0, 1.0 - (f - 60) / 30.0);
      rope.move_grasp(ga, a0 - Vector3d(0.05 * u, 0, 0));
      rope.move_grasp(gb, b0 + Vector3d(0.05 * u, 0, 0));
      rope.step(kDt);
      REQUIRE(rope.positions().allFinite());
      fastest = std::max(fastest, max_speed(rope));
      if (f == 60) {
        CHECK(rope.current_length() == Approx(1.1));
        CHECK(rope.max_segment_strain() == Approx(0.1));
      }
    }
    CHECK(fastest < 0.1);  // the hands move at 0.05 m/s
    CHECK(rope.max_segment_strain() < 0.01);
    CHECK(rope.current_length() == Approx(1.0).epsilon(0.005));
  }
}

TEST_CASE("rope_physics: identical runs are bit-identical", "[synthetic][rope_physics]") {
  auto run = [](int frames, RopePhysics* copy_at_half) {
    RopePhysics rope(straight({0, 0, kR}, {1, 0.2, kR}));
    const Vector3d a0 = rope.point_at(0.1), b0 = rope.point_at(0.9);
    const int ga = rope.grasp(0.1, a0);
    int gb = -1;
    for (int f = 1; f <= frames; ++f) {
      const double t = f * kDt;
      if (f < 50) rope.move_grasp(ga, a0 + Vector3d(0.3 * std::sin(2 * t), 0.2 * t, 0.1 * (1 - std::cos(3 * t))));
      if (f == 20) gb = rope.grasp(0.9, b0);
      if (gb >= 0) rope.move_grasp(gb, b0 + Vector3d(-0.2 * std::sin(t - 20 * kDt), 0, 0.05));
      if (f == 50) rope.release(ga);
      rope.step(kDt);
      if (copy_at_half && f == frames / 2) *copy_at_half = rope;
    }
    return rope;
  };
  RopePhysics half(straight({0, 0, 0}, {1, 0, 0}));
  const RopePhysics one = run(80, &half);
  const RopePhysics two = run(80, nullptr);
  CHECK((one.positions().array() == two.positions().array()).all());
  CHECK((one.velocities().array() == two.velocities().array()).all());
  CHECK((one.material_points(17).array() == two.material_points(17).array()).all());
  // A copy taken mid-run is a full state: stepping it the same way reaches the same result.
  const RopePhysics three = run(40, nullptr);
  CHECK((half.positions().array() == three.positions().array()).all());
  CHECK((half.velocities().array() == three.velocities().array()).all());
}

TEST_CASE("rope_physics: params validation names the bad field", "[synthetic][rope_physics]") {
  std::string error;
  CHECK(Params().is_valid(&error));
  CHECK(Params().is_valid(nullptr));
  struct Case {
    const char* field;
    void (*spoil)(Params&);
  };
  const std::vector<Case> cases = {
      {"length", [](Params& p) { p.length = 0; }},
      {"length", [](Params& p) { p.length = std::nan(""); }},
      {"radius", [](Params& p) { p.radius = -0.001; }},
      {"density", [](Params& p) { p.density = 0; }},
      {"particles", [](Params& p) { p.particles = 2; }},
      {"substeps", [](Params& p) { p.substeps = 0; }},
      {"bending_stiffness", [](Params& p) { p.bending_stiffness = -1e-4; }},
      {"bending_stiffness", [](Params& p) { p.bending_stiffness = INFINITY; }},
      {"axial_compliance", [](Params& p) { p.axial_compliance = -1; }},
      {"damping", [](Params& p) { p.damping = -0.1; }},
      {"gravity", [](Params& p) { p.gravity = std::nan(""); }},
      {"table_height", [](Params& p) { p.table_height = INFINITY; }},
      {"static_friction", [](Params& p) { p.static_friction = -0.5; }},
      {"kinetic_friction", [](Params& p) { p.kinetic_friction = -0.1; }},
      {"kinetic_friction", [](Params& p) { p.kinetic_friction = 0.6; }},  // above mu_s = 0.5
  };
  for (const Case& c : cases) {
    Params p;
    c.spoil(p);
    error.clear();
    INFO(c.field);
    CHECK_FALSE(p.is_valid(&error));
    CHECK(error.rfind(std::string(c.field) + ":", 0) == 0);
    CHECK_FALSE(p.is_valid(nullptr));
    CHECK_THROWS_WITH(RopePhysics(straight({0, 0, 0}, {2, 0, 0}), p), Catch::Contains(c.field));
  }
}

TEST_CASE("rope_physics: the centreline is resampled by arc length", "[synthetic][rope_physics]") {
  // An L-shaped polyline 1.4 m long: the rope takes its first metre, 0.6 m along x then 0.4 m along y.
  Eigen::MatrixX3d corner(3, 3);
  corner << 0, 0, 0.5, 0.6, 0, 0.5, 0.6, 0.8, 0.5;
  Params params;
  params.table = false;
  const RopePhysics rope(corner, params);
  REQUIRE(rope.particle_count() == 81);
  CHECK(rope.segment_length() == Approx(1.0 / 80));
  CHECK((rope.positions().col(0) - Vector3d(0, 0, 0.5)).norm() < 1e-12);
  CHECK((rope.positions().col(48) - Vector3d(0.6, 0, 0.5)).norm() < 1e-12);  // s = 0.6
  CHECK((rope.positions().col(80) - Vector3d(0.6, 0.4, 0.5)).norm() < 1e-12);
  CHECK((rope.point_at(0.3) - Vector3d(0.3, 0, 0.5)).norm() < 1e-12);
  CHECK((rope.point_at(0.8) - Vector3d(0.6, 0.2, 0.5)).norm() < 1e-12);
  CHECK(rope.velocities().isZero(0));

  const Eigen::MatrixX3d nodes = rope.material_points(5);
  REQUIRE(nodes.rows() == 5);
  for (int k = 0; k < 5; ++k) CHECK((nodes.row(k).transpose() - rope.point_at(0.25 * k)).norm() < 1e-15);
  CHECK((nodes.row(4).transpose() - rope.positions().col(80)).norm() == 0.0);

  // Material points feed back as a centreline.
  const RopePhysics again(rope.material_points(81), params);
  CHECK((again.positions() - rope.positions()).cwiseAbs().maxCoeff() < 1e-12);

  CHECK_THROWS_AS(RopePhysics(straight({0, 0, 0}, {0.999, 0, 0})), std::invalid_argument);  // too short
  CHECK_THROWS_AS(RopePhysics(Eigen::MatrixX3d(1, 3)), std::invalid_argument);
  CHECK_THROWS_AS(RopePhysics(straight({0, 0, 0}, {std::nan(""), 0, 0})), std::invalid_argument);
  CHECK_THROWS_AS(rope.point_at(-0.01), std::invalid_argument);
  CHECK_THROWS_AS(rope.point_at(1.01), std::invalid_argument);
  CHECK_THROWS_AS(rope.material_points(1), std::invalid_argument);

  // With the table, points laid below z = r are lifted onto it.
  const RopePhysics on_table(straight({0, 0, -0.1}, {1, 0, 0}));
  CHECK(on_table.positions().row(2).minCoeff() == Approx(kR));
}

TEST_CASE("rope_physics: grasp bookkeeping", "[synthetic][rope_physics]") {
  RopePhysics rope(straight({0, 0, kR}, {1, 0, kR}));
  const int a = rope.grasp(0.33, rope.point_at(0.33));  // snaps to particle 26 (s = 0.325)
  CHECK(rope.grasp_particle(a) == 26);
  CHECK(rope.grasp_arc_length(a) == Approx(0.325));
  CHECK(rope.grasp_particle(rope.grasp(1.0, rope.point_at(1.0))) == 80);
  CHECK(rope.grasp_count() == 2);
  CHECK_THROWS_AS(rope.grasp(0.326, Vector3d(0, 0, 0)), std::invalid_argument);  // particle 26 is held
  CHECK_THROWS_AS(rope.grasp(1.5, Vector3d(0, 0, 0)), std::invalid_argument);
  CHECK_THROWS_AS(rope.grasp(0.5, Vector3d(0, 0, std::nan(""))), std::invalid_argument);
  CHECK_THROWS_AS(rope.move_grasp(99, Vector3d(0, 0, 0)), std::invalid_argument);
  CHECK_THROWS_AS(rope.release(99), std::invalid_argument);
  CHECK_THROWS_AS(rope.settle(1), std::logic_error);
  CHECK_THROWS_AS(rope.step(0.0), std::invalid_argument);
  CHECK_THROWS_AS(rope.step(std::nan("")), std::invalid_argument);
  rope.release(a);
  CHECK_FALSE(rope.has_grasp(a));
  CHECK(rope.grasp_count() == 1);
  const int c = rope.grasp(0.33, rope.point_at(0.33));
  CHECK(c == 2);  // ids are never reused
  rope.release_all();
  CHECK(rope.grasp_count() == 0);
  CHECK(rope.settle(3) < 1e-9);  // a straight rope on the table does not move
  CHECK(rope.time() == Approx(3 * kDt));
}
