#include <catch2/catch.hpp>

#include <cmath>

#include <Eigen/Dense>

#include "curves.hpp"
#include "ropetrack/estimator/registration/registration.hpp"
#include "ropetrack/estimator/registration/spr.hpp"

using namespace ropetrack::registration;
using namespace ropetrack::registration::test;

namespace {

// Plain deformable CPD (Myronenko & Song 2010, Fig. 4), written independently of SprRegistration:
// dense P, the (G + λσ² d(P1)⁻¹) W = d(P1)⁻¹ P Y − X form of the M-step.
Eigen::MatrixX3d reference_cpd(const Eigen::MatrixX3d& y, const Eigen::MatrixX3d& x, double beta, double lambda,
                               double w, int iterations) {
  const Eigen::Index n = y.rows(), m = x.rows();
  const int dim = 3;
  double sigma2 = 0;
  for (Eigen::Index a = 0; a < m; ++a)
    for (Eigen::Index b = 0; b < n; ++b) sigma2 += (y.row(b) - x.row(a)).squaredNorm();
  sigma2 /= static_cast<double>(dim * m * n);
  Eigen::MatrixXd g(m, m);
  for (Eigen::Index a = 0; a < m; ++a)
    for (Eigen::Index b = 0; b < m; ++b) g(a, b) = std::exp(-(x.row(a) - x.row(b)).squaredNorm() / (2 * beta * beta));
  Eigen::MatrixX3d t = x;
  for (int it = 0; it < iterations; ++it) {
    Eigen::MatrixXd p(m, n);
    const double c =
        std::pow(2 * M_PI * sigma2, dim / 2.0) * w / (1 - w) * static_cast<double>(m) / static_cast<double>(n);
    for (Eigen::Index b = 0; b < n; ++b) {
      for (Eigen::Index a = 0; a < m; ++a) p(a, b) = std::exp(-(y.row(b) - t.row(a)).squaredNorm() / (2 * sigma2));
      p.col(b) /= p.col(b).sum() + c;
    }
    const Eigen::VectorXd p1 = p.rowwise().sum();
    const Eigen::VectorXd pt1 = p.colwise().sum().transpose();
    const Eigen::MatrixX3d py = p * y;
    const Eigen::MatrixXd lhs = g + lambda * sigma2 * Eigen::MatrixXd(p1.cwiseInverse().asDiagonal());
    const Eigen::MatrixX3d rhs = p1.cwiseInverse().asDiagonal() * py - x;
    const Eigen::MatrixX3d wmat = lhs.fullPivLu().solve(rhs);
    t = x + g * wmat;
    const double np = p1.sum();
    sigma2 =
        (pt1.dot(y.rowwise().squaredNorm()) - 2 * (py.array() * t.array()).sum() + p1.dot(t.rowwise().squaredNorm())) /
        (np * dim);
  }
  return t;
}

SprOptions fixed_iteration_options(int iterations) {
  SprOptions o;
  o.max_iterations = o.min_iterations = iterations;
  o.tolerance = 0;
  o.max_node_step = 0;
  o.anneal = 1.0;
  o.e_step_epsilon = 0;
  o.sigma2_init_mode = Sigma2Init::kAllPairs;
  o.sigma2_init_min = 1e-12;
  o.sigma2_min = 1e-12;
  o.max_prior_distance = 100;
  o.max_final_sigma = 100;
  o.max_mean_node_move = 100;
  o.surface_offset = 0;
  return o;
}

}  // namespace

TEST_CASE("SPR with tau = 0 equals plain deformable CPD", "[registration][spr]") {
  const Eigen::MatrixX3d x = make_curve(Shape::kS, 1.0, 25);
  const Eigen::MatrixX3d truth = make_curve(Shape::kS, 1.0, 25, 0.4).rowwise() + Eigen::RowVector3d(0.01, 0.02, 0.0);
  const Eigen::MatrixX3d y = tube_cloud(resample_polyline(truth, polyline_length(truth), 500), 300, 0.005, 0.001, 3);
  for (double w : {0.0, 0.2}) {
    SprOptions o = fixed_iteration_options(20);
    o.tau = 0;
    o.beta = 0.15;
    o.lambda = 20;
    o.outlier_weight = w;
    SprRegistration spr(o);
    const SprResult r = spr.register_nodes(y, x);
    REQUIRE(r.status == RegistrationStatus::kOk);
    const Eigen::MatrixX3d expected = reference_cpd(y, x, o.beta, o.lambda, w, 20);
    INFO("w = " << w);
    CHECK(max_node_error(r.nodes, expected) < 1e-9);
    CHECK(max_node_error(r.nodes, x) > 1e-3);  // it did move
  }
}

TEST_CASE("E-step cutoff: skipped posteriors are below epsilon", "[registration][spr]") {
  const Eigen::MatrixX3d nodes = make_curve(Shape::kU, 1.0, 50);
  const Eigen::MatrixX3d cloud = tube_cloud(make_curve(Shape::kU, 1.0, 2000), 1000, 0.005, 0.001, 5);
  for (double sigma2 : {1e-5, 1e-4, 1e-3}) {
    SprEStep dense, cut;
    const EStepSums exact = dense.run(cloud, nodes, sigma2, 0.1, 0.0);
    const double eps = 1e-4;
    const EStepSums approx = cut.run(cloud, nodes, sigma2, 0.1, eps);
    INFO("sigma2 " << sigma2 << " evaluated " << approx.evaluated_terms << " of " << exact.evaluated_terms);
    CHECK(exact.evaluated_terms == 50 * 1000);
    CHECK((approx.p1 - exact.p1).cwiseAbs().maxCoeff() < eps * 1000);
    CHECK((approx.pt1.head(1000) - exact.pt1.head(1000)).cwiseAbs().maxCoeff() < 50 * eps);
    CHECK(std::abs(approx.neg_log_likelihood - exact.neg_log_likelihood) < 1000 * 50 * eps);
    if (sigma2 == 1e-5) CHECK(approx.evaluated_terms < exact.evaluated_terms / 5);
  }
}

TEST_CASE("E-step candidate lists give the full scan's result exactly", "[registration][spr]") {
  const Eigen::MatrixX3d nodes = make_curve(Shape::kS, 1.0, 50);
  const Eigen::MatrixX3d cloud = tube_cloud(make_curve(Shape::kS, 1.0, 2000), 1000, 0.005, 0.001, 6);
  SprEStep reused, fresh;
  reused.run(cloud, nodes, 2e-5, 0.1, 1e-4);  // builds the lists
  for (double shift : {0.001, 0.003, 0.02}) {
    const Eigen::MatrixX3d moved = nodes.rowwise() + Eigen::RowVector3d(shift, -shift, 0.0);
    const long scans = reused.full_scans();
    const EStepSums a = reused.run(cloud, moved, 1.5e-5, 0.1, 1e-4, true);
    const EStepSums b = fresh.run(cloud, moved, 1.5e-5, 0.1, 1e-4);
    INFO("shift " << shift);
    CHECK(a.p1 == b.p1);
    CHECK(a.py == b.py);
    CHECK(a.neg_log_likelihood == b.neg_log_likelihood);
    CHECK(a.evaluated_terms == b.evaluated_terms);
    // Moves below margin/2 (5 mm) reuse the lists; larger ones rescan.
    CHECK(reused.full_scans() == scans + (shift * std::sqrt(2.0) < 0.005 ? 0 : 1));
  }
}

TEST_CASE("SPR recovers rigid translations and rotations of a curve", "[registration][spr]") {
  const Eigen::MatrixX3d nodes = make_curve(Shape::kS, 1.0, 50);
  // A dense centreline extended half a node spacing beyond the end nodes: every node sits at the
  // centroid of its share of the cloud.
  const double spacing = 1.0 / 49;
  Eigen::MatrixX3d extended(52, 3);
  extended.row(0) = nodes.row(0) + 0.5 * spacing * (nodes.row(0) - nodes.row(1)).normalized();
  extended.middleRows(1, 50) = nodes;
  extended.row(51) = nodes.row(49) + 0.5 * spacing * (nodes.row(49) - nodes.row(48)).normalized();
  const Eigen::RowVector3d centroid = nodes.colwise().mean();
  struct Motion {
    const char* name;
    Eigen::Matrix3d r;
    Eigen::RowVector3d t;
  };
  const std::vector<Motion> motions = {
      {"translate 1 cm", Eigen::Matrix3d::Identity(), {0.01, 0, 0}},
      {"translate 2 cm diagonal", Eigen::Matrix3d::Identity(), {0.012, -0.01, 0.01}},
      {"rotate 5 deg about z",
       Eigen::AngleAxisd(5 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
       {0, 0, 0}},
      {"rotate 8 deg + translate",
       Eigen::AngleAxisd(8 * M_PI / 180, Eigen::Vector3d(1, 1, 1).normalized()).toRotationMatrix(),
       {0.005, 0.005, 0}},
  };
  for (const auto& motion : motions) {
    auto move = [&](const Eigen::MatrixX3d& p) {
      return Eigen::MatrixX3d(((p.rowwise() - centroid) * motion.r.transpose()).rowwise() + (centroid + motion.t));
    };
    const Eigen::MatrixX3d cloud = resample_polyline(move(extended), polyline_length(extended), 1500);
    // The per-frame budget (30 iterations, no annealing) is for small warm-started motions; a rigid
    // motion of centimetres along a uniform curve converges slowly (sliding is nearly free) and the
    // coherence prior resists it, so give EM room and anneal as for a cold start.
    SprOptions o;
    o.surface_offset = 0;  // the cloud is the centreline itself, not a visible surface
    o.max_iterations = 500;
    o.tolerance = 1e-10;
    o.max_node_step = 1e-7;
    o.anneal = 0.95;  // a large motion: relax the priors as EM converges (docs/spr.md "Annealing")
    SprRegistration spr(o);
    const SprResult r = spr.register_nodes(cloud, nodes);
    INFO(motion.name << ": iterations " << r.iterations << " sigma " << std::sqrt(r.sigma2));
    REQUIRE(r.status == RegistrationStatus::kOk);
    CHECK(mean_node_error(r.nodes, move(nodes)) < 1e-3);
    CHECK(max_node_error(r.nodes, move(nodes)) < 2e-3);  // the end nodes (GMM edge effect)
  }
}

TEST_CASE("SPR of a cloud onto its own template leaves the template unchanged", "[registration][spr]") {
  for (Shape shape : {Shape::kStraight, Shape::kU, Shape::kSpiral}) {
    const Eigen::MatrixX3d nodes = make_curve(shape, 1.0, 50);
    SprOptions o;
    o.surface_offset = 0;
    SprRegistration spr(o);
    const SprResult r = spr.register_nodes(nodes, nodes);
    INFO(shape_name(shape));
    REQUIRE(r.status == RegistrationStatus::kOk);
    CHECK(max_node_error(r.nodes, nodes) < 1e-4);
  }
}

TEST_CASE("SPR reports degenerate input as a status and returns the prior", "[registration][spr]") {
  const Eigen::MatrixX3d nodes = make_curve(Shape::kU, 1.0, 50);
  const Eigen::MatrixX3d cloud = tube_cloud(make_curve(Shape::kU, 1.0, 2000), 1000, 0.005, 0.001, 9);
  SprRegistration spr{SprOptions{}};
  auto expect = [&](const Eigen::MatrixX3d& c, const Eigen::MatrixX3d& prior, RegistrationStatus status) {
    const SprResult r = spr.register_nodes(c, prior);
    CHECK(to_string(r.status) == std::string(to_string(status)));
    if (status != RegistrationStatus::kOk && prior.allFinite()) CHECK(r.nodes == prior);
  };
  expect(cloud, nodes, RegistrationStatus::kOk);
  expect(cloud.topRows(10), nodes, RegistrationStatus::kTooFewPoints);
  Eigen::MatrixX3d nan_cloud = Eigen::MatrixX3d::Constant(100, 3, std::nan(""));
  expect(nan_cloud, nodes, RegistrationStatus::kTooFewPoints);
  // A few NaN points among good ones are dropped.
  Eigen::MatrixX3d some_nan = cloud;
  some_nan.row(3).setConstant(std::nan(""));
  const SprResult dropped = spr.register_nodes(some_nan, nodes);
  CHECK(dropped.status == RegistrationStatus::kOk);
  CHECK(dropped.dropped_points == 1);
  // All points within 2 cm of one spot.
  Eigen::MatrixX3d blob = (Eigen::MatrixX3d::Random(500, 3) * 0.01).rowwise() + nodes.row(25);
  expect(blob, nodes, RegistrationStatus::kSingleBlob);
  Eigen::MatrixX3d nan_nodes = nodes;
  nan_nodes(7, 1) = std::nan("");
  expect(cloud, nan_nodes, RegistrationStatus::kInvalidNodes);
  Eigen::MatrixX3d duplicate = nodes;
  duplicate.row(8) = duplicate.row(9);
  expect(cloud, duplicate, RegistrationStatus::kInvalidNodes);
  expect(cloud, nodes.topRows(2), RegistrationStatus::kInvalidNodes);
  // A cloud 40 cm away from the prior.
  expect(cloud.rowwise() + Eigen::RowVector3d(0.4, 0, 0), nodes, RegistrationStatus::kDiverged);
  SprOptions bad;
  bad.beta = -1;
  CHECK(SprRegistration(bad).register_nodes(cloud, nodes).status == RegistrationStatus::kInvalidOptions);
}

TEST_CASE("SPR tracks a slowly moving rope frame to frame", "[registration][spr]") {
  // A gently curved rope that translates (1 mm/frame), turns (0.15°/frame) and bends (its wave
  // phase advances 0.01 rad/frame): node speeds of 1-2 mm per frame, like the synthetic scenes.
  RopeRegistration registration{RegistrationOptions{}};
  auto pose = [](const Eigen::MatrixX3d& curve, int f) {
    const Eigen::RowVector3d centre = curve.colwise().mean();
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(0.0026 * f, Eigen::Vector3d(0, -0.5, 0.87).normalized()).toRotationMatrix();
    return Eigen::MatrixX3d(((curve.rowwise() - centre) * r.transpose()).rowwise() +
                            (centre + Eigen::RowVector3d(0.001 * f, -0.0005 * f, 0.0)));
  };
  Eigen::MatrixX3d state = pose(make_curve(Shape::kGentle, 1.0, 50, 0.0), 0);
  double worst_mean = 0, sum = 0;
  int total_iterations = 0;
  const int frames = 40;
  for (int f = 1; f <= frames; ++f) {
    const Eigen::MatrixX3d truth = pose(make_curve(Shape::kGentle, 1.0, 50, 0.01 * f), f);
    const Eigen::MatrixX3d dense = pose(make_curve(Shape::kGentle, 1.0, 1000, 0.01 * f), f);
    const Eigen::MatrixX3d cloud = tube_cloud(dense, 1000, 0.005, 0.001, 100 + static_cast<unsigned>(f));
    const RegistrationResult r = registration.register_frame(cloud, state, 1.0);
    REQUIRE(r.status == RegistrationStatus::kOk);
    state = r.nodes;
    total_iterations += r.spr.iterations;
    worst_mean = std::max(worst_mean, mean_node_error(state, truth));
    sum += mean_node_error(state, truth);
  }
  INFO("mean node error: average " << sum / frames * 1e3 << " mm, worst frame " << worst_mean * 1e3
                                   << " mm; iterations/frame " << static_cast<double>(total_iterations) / frames);
  CHECK(sum / frames < 0.005);
  CHECK(worst_mean < 0.0075);
  CHECK(total_iterations <= 30 * frames);
}

TEST_CASE("SPR keeps the structure with the tip or half of the rope missing", "[registration][spr]") {
  struct Case {
    const char* name;
    double from, to;
  };
  for (const Case c : {Case{"tip missing", 0.85, 1.0}, Case{"half missing", 0.5, 1.0}}) {
    RopeRegistration registration{RegistrationOptions{}};
    Eigen::MatrixX3d state = make_curve(Shape::kU, 1.0, 50, 0.0);
    Eigen::MatrixX3d raw;
    for (int f = 1; f <= 10; ++f) {
      const Eigen::RowVector3d drift(0.002 * f, 0.001 * f, 0.0);
      const Eigen::MatrixX3d dense = make_curve(Shape::kU, 1.0, 1000).rowwise() + drift;
      const Eigen::MatrixX3d cloud =
          tube_cloud(dense, 1000, 0.005, 0.001, 200 + static_cast<unsigned>(f), true, c.from, c.to);
      const RegistrationResult r = registration.register_frame(cloud, state, 1.0);
      REQUIRE(r.status == RegistrationStatus::kOk);
      const Eigen::VectorXd raw_lengths = segment_lengths(r.spr_nodes);
      const Eigen::VectorXd final_lengths = segment_lengths(r.nodes);
      INFO(c.name << " frame " << f << ": raw segments " << raw_lengths.minCoeff() << ".." << raw_lengths.maxCoeff()
                  << " final max error " << (final_lengths.array() - 1.0 / 49).abs().maxCoeff()
                  << " refinement moved max " << r.refine.max_move);
      CHECK((raw_lengths.array() - 1.0 / 49).abs().maxCoeff() < 0.05 / 49);
      CHECK((final_lengths.array() - 1.0 / 49).abs().maxCoeff() < 1e-4);
      state = r.nodes;
    }
    // The hidden part cannot know that the rope drifted 2 cm; the visible part must follow.
    const Eigen::MatrixX3d truth = make_curve(Shape::kU, 1.0, 50).rowwise() + Eigen::RowVector3d(0.02, 0.01, 0.0);
    const auto visible = static_cast<Eigen::Index>(c.from * 50) - 1;
    INFO(c.name << ": mean node error after 10 frames " << mean_node_error(state, truth) * 1e3 << " mm, visible part "
                << mean_node_error(state.topRows(visible), truth.topRows(visible)) * 1e3 << " mm");
    CHECK(mean_node_error(state.topRows(visible), truth.topRows(visible)) < 0.006);
  }
}

TEST_CASE("SPR visibility: recovered points are explained by every node and sizes are checked", "[registration][spr]") {
  const Eigen::MatrixX3d prior = make_curve(Shape::kU, 1.0, 50, 0.0);
  const Eigen::MatrixX3d cloud = tube_cloud(make_curve(Shape::kU, 1.0, 1000), 600, 0.005, 0.001, 9, true, 0.8, 1.0);
  SprVisibility visibility;
  visibility.seen_points.assign(static_cast<size_t>(cloud.rows()), 0);  // every point recovered
  visibility.hidden_nodes.assign(50, 0);
  for (int k = 35; k < 50; ++k) visibility.hidden_nodes[static_cast<size_t>(k)] = 1;
  SprRegistration plain, recovered;
  const SprResult a = plain.register_nodes(cloud, prior);
  const SprResult b = recovered.register_nodes(cloud, prior, &visibility);
  REQUIRE(a.status == RegistrationStatus::kOk);
  CHECK((b.nodes - a.nodes).cwiseAbs().maxCoeff() < 1e-12);

  SprVisibility wrong = visibility;
  wrong.hidden_nodes.pop_back();
  SprRegistration refused;
  CHECK(refused.register_nodes(cloud, prior, &wrong).status == RegistrationStatus::kInvalidOptions);
}
