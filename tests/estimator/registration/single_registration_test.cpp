// One registration from a given prior (`ropetrack register`, single_registration_defaults()):
// shapes and lengths drawn at random, a prior perturbed by a smooth 16 mm displacement (normal and
// along the rope), a cloud seen whole or with a third of the rope hidden. Node error against the
// truth's nodes, node by node (a slide along the rope counts).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <random>

#include "curves.hpp"
#include "ropetrack/estimator/registration/registration.hpp"

using namespace ropetrack::registration;
using namespace ropetrack::registration::test;

namespace {

struct Case {
  Eigen::MatrixX3d truth, prior, cloud;
};

Case draw_case(unsigned seed, bool occluded) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Shape shapes[] = {Shape::kStraight, Shape::kU, Shape::kS, Shape::kGentle};
  const Shape shape = shapes[seed % 4];
  const double length = 0.7 + 0.6 * uni(rng);
  Case c;
  c.truth = make_curve(shape, length, 50, 6.28 * uni(rng));
  const Eigen::MatrixX3d centre = resample_polyline(c.truth, length, 1000);
  const double hide_from = occluded ? 0.2 + 0.3 * uni(rng) : 2.0;
  const double hide_to = occluded ? hide_from + 0.3 + 0.1 * uni(rng) : 2.0;
  // Points on the centreline with 2 mm noise, 18 per node spacing (a radius-corrected cloud).
  c.cloud = tube_cloud(centre, 900, 0.0, 0.002, seed * 7 + 1, true, hide_from, hide_to);
  Eigen::Vector3d a(2 * uni(rng) - 1, 2 * uni(rng) - 1, 2 * uni(rng) - 1);
  const Eigen::Vector3d phase(6.28 * uni(rng), 6.28 * uni(rng), 6.28 * uni(rng));
  const double f = 0.5 + uni(rng);
  a *= 0.016 / std::sqrt(a.squaredNorm() / 2);  // RMS over the rope about 16 mm
  c.prior = c.truth;
  for (Eigen::Index i = 0; i < c.truth.rows(); ++i) {
    const double s = static_cast<double>(i) / static_cast<double>(c.truth.rows() - 1);
    for (int k = 0; k < 3; ++k) c.prior(i, k) += a[k] * std::sin(2 * M_PI * f * s + phase[k]);
  }
  return c;
}

}  // namespace

TEST_CASE("one registration from a 16 mm-perturbed prior, seen whole or a third hidden", "[registration][single]") {
  RegistrationOptions options = single_registration_defaults();
  options.spr.surface_offset = 0.0;  // the cloud is on the centreline, as `register` takes it
  double worst[2] = {0, 0}, sum[2] = {0, 0}, prior_sum[2] = {0, 0};
  const int cases = 16;
  for (unsigned seed = 1; seed <= cases; ++seed) {
    for (int occluded = 0; occluded < 2; ++occluded) {
      const Case c = draw_case(seed, occluded == 1);
      RopeRegistration registration(options);
      const RegistrationResult r = registration.register_frame(c.cloud, c.prior);  // length: the registered nodes'
      REQUIRE(r.status == RegistrationStatus::kOk);
      const double error = mean_node_error(r.nodes, c.truth);
      INFO("seed " << seed << (occluded ? " occluded" : " visible") << ": " << error * 1e3 << " mm");
      CHECK(error < (occluded ? 0.020 : 0.008));
      worst[occluded] = std::max(worst[occluded], error);
      sum[occluded] += error;
      prior_sum[occluded] += mean_node_error(c.prior, c.truth);
    }
  }
  std::printf(
      "single registration, %d cases each: visible mean %.1f mm, worst %.1f mm; a third hidden mean %.1f mm, "
      "worst %.1f mm (priors %.1f and %.1f mm)\n",
      cases, 1e3 * sum[0] / cases, 1e3 * worst[0], 1e3 * sum[1] / cases, 1e3 * worst[1], 1e3 * prior_sum[0] / cases,
      1e3 * prior_sum[1] / cases);
}
