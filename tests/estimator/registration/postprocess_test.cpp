#include <catch2/catch.hpp>

#include <random>

#include "curves.hpp"
#include "ropetrack/estimator/registration/postprocess.hpp"

using namespace ropetrack::registration;
using namespace ropetrack::registration::test;

TEST_CASE("Spline resampling gives equal arc length and removes zig-zag", "[registration][postprocess]") {
  // Nodes on a circle of radius 0.2 m at uneven angles.
  const int n = 30;
  Eigen::MatrixX3d nodes(n, 3);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (int i = 0; i < n; ++i) {
    const double a = (i + (i > 0 && i < n - 1 ? jitter(rng) : 0.0)) * (M_PI / (n - 1));
    nodes.row(i) << 0.2 * std::cos(a), 0.2 * std::sin(a), 1.0;
  }
  const Eigen::MatrixX3d out = resample_equal_arc_length(nodes, 40);
  REQUIRE(out.rows() == 40);
  CHECK((out.row(0) - nodes.row(0)).norm() < 1e-12);
  CHECK((out.row(39) - nodes.row(n - 1)).norm() < 1e-12);
  const Eigen::VectorXd lengths = segment_lengths(out);
  CHECK(lengths.maxCoeff() - lengths.minCoeff() < 2e-4);
  for (int i = 0; i < 40; ++i) CHECK(std::abs(Eigen::Vector2d(out(i, 0), out(i, 1)).norm() - 0.2) < 1e-3);

  // Zig-zag of ±2 mm around a straight line: the resampled chain is evenly spaced again.
  Eigen::MatrixX3d zig = make_curve(Shape::kStraight, 1.0, 50);
  for (int i = 1; i < 49; i += 2) zig(i, 0) += 0.002;
  const Eigen::VectorXd zl = segment_lengths(resample_equal_arc_length(zig, 50));
  CHECK(zl.maxCoeff() - zl.minCoeff() < 1e-3);
  CHECK(resample_equal_arc_length(Eigen::MatrixX3d::Zero(1, 3), 10).rows() == 0);
}

TEST_CASE("Inextensible refinement makes every segment exactly L/(N-1)", "[registration][postprocess]") {
  for (Shape shape : {Shape::kStraight, Shape::kU, Shape::kS, Shape::kSpiral}) {
    for (double length : {0.95, 1.0, 1.05}) {
      // A registered-looking chain: the curve with noise, uneven spacing and 1 m of arc.
      Eigen::MatrixX3d nodes = make_curve(shape, 1.0, 50);
      std::mt19937 rng(11);
      std::normal_distribution<double> noise(0.0, 0.001);
      for (Eigen::Index i = 0; i < nodes.rows(); ++i)
        for (int c = 0; c < 3; ++c) nodes(i, c) += noise(rng);
      InextensibleRefiner refiner;
      const RefineResult r = refiner.refine(resample_equal_arc_length(nodes, 50), length);
      INFO(shape_name(shape) << " L = " << length << ": max move " << r.max_move << " mean " << r.mean_move);
      REQUIRE(r.status == RegistrationStatus::kOk);
      const Eigen::VectorXd lengths = segment_lengths(r.nodes);
      CHECK((lengths.array() - length / 49).abs().maxCoeff() < 1e-4);
      CHECK((lengths.array() - length / 49).abs().maxCoeff() < 1e-9);  // in fact: exact
      CHECK(r.max_length_error < 1e-9);
      CHECK(r.max_move > 0);
      CHECK(r.mean_move < 0.04);  // close to the input even when stretched by 5 %
      if (length == 1.0) CHECK(r.max_move < 0.005);
      // Converged, not stopped by the iteration cap (Gauss-Newton first steps; postprocess.cpp):
      // Ceres reports iteration 0 plus the steps taken.
      if (length == 1.0) {
        CHECK(r.ceres_iterations <= PostprocessOptions{}.max_iterations);
        PostprocessOptions damped;
        damped.initial_trust_region = 1e4;  // Ceres' default
        CHECK(InextensibleRefiner(damped).refine(resample_equal_arc_length(nodes, 50), length).ceres_iterations ==
              damped.max_iterations + 1);
      }
      // Reusing the refiner (same problem structure) gives the same answer.
      const RefineResult again = refiner.refine(resample_equal_arc_length(nodes, 50), length);
      CHECK(again.nodes == r.nodes);
    }
  }
  CHECK(refine_inextensible(Eigen::MatrixX3d::Zero(1, 3), 1.0).status == RegistrationStatus::kPostprocessFailed);
  CHECK(refine_inextensible(make_curve(Shape::kU, 1.0, 10), -1.0).status == RegistrationStatus::kPostprocessFailed);
}
