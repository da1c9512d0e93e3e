// SPR E-step / M-step (docs/spr.md "E-step", "M-step"), warm-started from the prior.
#include "ropetrack/estimator/registration/spr.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "ropetrack/estimator/registration/mlle.hpp"

namespace ropetrack::registration {
namespace {

constexpr double kDim = 3.0;

// Bounding-box diagonal of the first `rows` rows.
double bbox_diagonal(const Eigen::Ref<const Eigen::MatrixX3d>& points) {
  if (points.rows() == 0) return 0.0;
  return (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
}

}  // namespace

bool SprOptions::check_fields(std::string* error) const {
  if (min_iterations > max_iterations) {
    if (error) *error = "min_iterations: must not exceed max_iterations";
    return false;
  }
  if (sigma2_init_min < sigma2_min) {
    if (error) *error = "sigma2_init_min: must not be below sigma2_min";
    return false;
  }
  return true;
}

RegistrationStatus check_nodes(const Eigen::MatrixX3d& nodes, int min_nodes, double min_separation) {
  if (nodes.rows() < min_nodes || !nodes.allFinite()) return RegistrationStatus::kInvalidNodes;
  const double min2 = min_separation * min_separation;
  for (Eigen::Index i = 0; i < nodes.rows(); ++i)
    for (Eigen::Index j = i + 1; j < nodes.rows(); ++j)
      if ((nodes.row(i) - nodes.row(j)).squaredNorm() < min2) return RegistrationStatus::kInvalidNodes;
  return RegistrationStatus::kOk;
}

const EStepSums& SprEStep::run(const Eigen::Ref<const Eigen::MatrixX3d>& cloud, const Eigen::MatrixX3d& nodes,
                               double sigma2, double outlier_weight, double epsilon, bool reuse_candidates,
                               const uint8_t* hidden_nodes, const uint8_t* seen_points) {
  const Eigen::Index m = nodes.rows();
  const Eigen::Index n = cloud.rows();
  if (sums_.p1.size() != m) {
    sums_.p1.resize(m);
    sums_.py.resize(m, 3);
    tx_.resize(m);
    ty_.resize(m);
    tz_.resize(m);
    d2_.resize(m);
    e_.resize(m);
    active_.resize(static_cast<size_t>(m));
  }
  if (sums_.pt1.size() < n) sums_.pt1.resize(n);  // capacity; entries [0, n) are valid
  tx_ = nodes.col(0).array();
  ty_ = nodes.col(1).array();
  tz_ = nodes.col(2).array();
  const bool masked = hidden_nodes && seen_points;
  if (masked) {
    // Out of reach: d² ≈ 1e12 m², far beyond any cutoff, so such a node is never a candidate.
    constexpr double kFar = 1e6;
    hx_ = tx_, hy_ = ty_, hz_ = tz_;
    for (Eigen::Index k = 0; k < m; ++k)
      if (hidden_nodes[k]) hx_[k] = hy_[k] = hz_[k] = kFar;
  }
  sums_.p1.setZero();
  sums_.py.setZero();
  sums_.neg_log_likelihood = 0;
  sums_.evaluated_terms = 0;

  const double w = outlier_weight;
  // c = (2πσ²)^(D/2) · w/(1−w) · M/N   (docs/spr.md "Set-up"; D/2 in the exponent, not D then /2)
  const double c = std::pow(2.0 * M_PI * sigma2, kDim / 2.0) * (w / (1.0 - w)) * static_cast<double>(m) /
                   static_cast<double>(std::max<Eigen::Index>(n, 1));
  const double inv_2s2 = 1.0 / (2.0 * sigma2);
  const double cutoff = epsilon > 0 ? 2.0 * sigma2 * std::log(1.0 / epsilon) : std::numeric_limits<double>::infinity();

  // Candidate lists: valid if built for this cloud and these sizes, nodes moved < margin/2 and
  // the cutoff did not grow (see the header for why the result is then identical).
  bool use_candidates = false;
  if (std::isfinite(cutoff)) {
    use_candidates = reuse_candidates && scan_nodes_.rows() == m &&
                     static_cast<Eigen::Index>(candidate_offsets_.size()) == n + 1 && cutoff <= scan_cutoff_ &&
                     (nodes - scan_nodes_).rowwise().squaredNorm().maxCoeff() < 0.25 * margin * margin;
  }
  const bool build = std::isfinite(cutoff) && !use_candidates;
  if (build) {
    candidate_offsets_.assign(static_cast<size_t>(n + 1), 0);
    candidates_.clear();
    scan_nodes_ = nodes;
    scan_cutoff_ = cutoff;
  }
  if (!use_candidates) ++full_scans_;

  // Σ log(denominator) as a running product renormalised by frexp every 32 points: one log per
  // frame instead of one per point (the denominators are ≥ 1; huge ones are logged directly).
  double log_product_mantissa = 1.0, log_direct = 0.0, shift_sum = 0.0;
  long log_product_exponent = 0;
  int product_count = 0;
  double* d2 = d2_.data();
  for (Eigen::Index p = 0; p < n; ++p) {
    const bool seen_only = masked && seen_points[p];
    const double* tx = seen_only ? hx_.data() : tx_.data();
    const double* ty = seen_only ? hy_.data() : ty_.data();
    const double* tz = seen_only ? hz_.data() : tz_.data();
    const double yx = cloud(p, 0), yy = cloud(p, 1), yz = cloud(p, 2);
    double d2_min = std::numeric_limits<double>::infinity();
    const int* list = nullptr;
    Eigen::Index list_size = m;
    if (use_candidates) {
      list = candidates_.data() + candidate_offsets_[static_cast<size_t>(p)];
      list_size = candidate_offsets_[static_cast<size_t>(p) + 1] - candidate_offsets_[static_cast<size_t>(p)];
      for (Eigen::Index a = 0; a < list_size; ++a) {
        const int k = list[a];
        const double dx = tx[k] - yx, dy = ty[k] - yy, dz = tz[k] - yz;
        d2[a] = dx * dx + dy * dy + dz * dz;
        d2_min = std::min(d2_min, d2[a]);
      }
    } else {
      for (Eigen::Index k = 0; k < m; ++k) {  // vectorised by the compiler (SoA arrays)
        const double dx = tx[k] - yx, dy = ty[k] - yy, dz = tz[k] - yz;
        d2[k] = dx * dx + dy * dy + dz * dz;
      }
      for (Eigen::Index k = 0; k < m; ++k) d2_min = std::min(d2_min, d2[k]);
      if (build) {
        const double reach = std::sqrt(d2_min + cutoff) + margin;
        const double reach2 = reach * reach;
        for (Eigen::Index k = 0; k < m; ++k)
          if (d2[k] <= reach2) candidates_.push_back(static_cast<int>(k));
        candidate_offsets_[static_cast<size_t>(p) + 1] = static_cast<int>(candidates_.size());
      }
    }
    // Terms are scaled by exp(+d2_min/2σ²) (cancels in P) so that far points do not underflow.
    const double threshold = d2_min + cutoff;
    double sum = 0;
    int count = 0;
    for (Eigen::Index a = 0; a < list_size; ++a) {
      if (d2[a] <= threshold) {
        const double e = std::exp(-(d2[a] - d2_min) * inv_2s2);
        e_[count] = e;
        active_[static_cast<size_t>(count)] = list ? list[a] : static_cast<int>(a);
        sum += e;
        ++count;
      }
    }
    sums_.evaluated_terms += count;
    const double shift = d2_min * inv_2s2;
    const double c_scaled =
        c > 0 ? (shift < 700.0 ? c * std::exp(shift) : std::numeric_limits<double>::infinity()) : 0.0;
    if (!std::isfinite(c_scaled)) {  // a far outlier: every posterior is ~0
      sums_.pt1[p] = 0.0;
      sums_.neg_log_likelihood += -std::log(c);
      continue;
    }
    const double denominator = sum + c_scaled;
    shift_sum += shift;
    if (denominator < 1e8) {
      log_product_mantissa *= denominator;
      if (++product_count == 32) {
        int e = 0;
        log_product_mantissa = std::frexp(log_product_mantissa, &e);
        log_product_exponent += e;
        product_count = 0;
      }
    } else {
      log_direct += std::log(denominator);
    }
    const double inv_den = 1.0 / denominator;
    double pt1 = 0;
    for (int a = 0; a < count; ++a) {
      const double prob = e_[a] * inv_den;
      const int k = active_[static_cast<size_t>(a)];
      pt1 += prob;
      sums_.p1[k] += prob;
      sums_.py(k, 0) += prob * yx;
      sums_.py(k, 1) += prob * yy;
      sums_.py(k, 2) += prob * yz;
    }
    sums_.pt1[p] = pt1;
  }
  sums_.neg_log_likelihood +=
      shift_sum - log_direct - std::log(log_product_mantissa) - static_cast<double>(log_product_exponent) * M_LN2;
  sums_.np = sums_.p1.sum();
  return sums_;
}

SprRegistration::SprRegistration(SprOptions options) : options_(std::move(options)) {}

RegistrationStatus SprRegistration::prepare(const Eigen::MatrixX3d& cloud, const Eigen::MatrixX3d& prior_nodes,
                                            const SprVisibility* visibility, SprResult& result) {
  // Centre on the prior's centroid (translation only); drop non-finite points.
  centroid_ = prior_nodes.colwise().mean();
  if (y_.rows() < cloud.rows()) y_.resize(cloud.rows(), 3);
  seen_.clear();
  hidden_.clear();
  const bool visible_info = visibility && !visibility->hidden_nodes.empty();
  if (visible_info) {
    if (static_cast<Eigen::Index>(visibility->hidden_nodes.size()) != prior_nodes.rows() ||
        static_cast<Eigen::Index>(visibility->seen_points.size()) != cloud.rows())
      return RegistrationStatus::kInvalidOptions;
    hidden_ = visibility->hidden_nodes;
    // All nodes hidden: no node could explain a seen point, so the mask says nothing.
    if (std::all_of(hidden_.begin(), hidden_.end(), [](uint8_t h) { return h != 0; })) hidden_.clear();
  }
  Eigen::Index n = 0;
  for (Eigen::Index p = 0; p < cloud.rows(); ++p) {
    if (!cloud.row(p).allFinite()) continue;
    if (!hidden_.empty()) seen_.push_back(visibility->seen_points[static_cast<size_t>(p)]);
    const double range = cloud.row(p).norm();
    const double scale = range > 0 ? (range + options_.surface_offset) / range : 1.0;
    y_.row(n++) = scale * cloud.row(p) - centroid_;
  }
  n_ = n;
  result.dropped_points = static_cast<int>(cloud.rows() - n);
  if (n < options_.min_points) return RegistrationStatus::kTooFewPoints;
  x_ = prior_nodes.rowwise() - centroid_;
  if (bbox_diagonal(y_.topRows(n)) < options_.single_blob_ratio * bbox_diagonal(x_)) {
    return RegistrationStatus::kSingleBlob;
  }
  return RegistrationStatus::kOk;
}

RegistrationStatus SprRegistration::precheck(double& sigma2) {
  const auto y = y_.topRows(n_);
  const Eigen::Index n = n_, m = x_.rows();
  if (static_cast<Eigen::Index>(nearest_.size()) < n) nearest_.resize(static_cast<size_t>(n));
  double sum_all = 0, sum_nearest = 0;
  // Structure-of-arrays node coordinates so the inner loop vectorises.
  sx_ = x_.col(0).array();
  sy_ = x_.col(1).array();
  sz_ = x_.col(2).array();
  for (Eigen::Index p = 0; p < n; ++p) {
    const double yx = y(p, 0), yy = y(p, 1), yz = y(p, 2);
    double d2_min = std::numeric_limits<double>::infinity(), d2_sum = 0;
    for (Eigen::Index k = 0; k < m; ++k) {
      const double dx = sx_[k] - yx, dy = sy_[k] - yy, dz = sz_[k] - yz;
      const double d2 = dx * dx + dy * dy + dz * dz;
      d2_min = std::min(d2_min, d2);
      d2_sum += d2;
    }
    nearest_[static_cast<size_t>(p)] = d2_min;
    sum_nearest += d2_min;
    sum_all += d2_sum;
  }
  auto middle = nearest_.begin() + n / 2;
  std::nth_element(nearest_.begin(), middle, nearest_.begin() + n);
  if (std::sqrt(*middle) > options_.max_prior_distance) return RegistrationStatus::kDiverged;
  sigma2 = options_.sigma2_init_mode == Sigma2Init::kAllPairs ? sum_all / (static_cast<double>(m * n) * kDim)
                                                              : sum_nearest / (static_cast<double>(n) * kDim);
  sigma2 = std::max(sigma2, options_.sigma2_init_min);
  return RegistrationStatus::kOk;
}

void SprRegistration::build_priors() {
  const Eigen::Index m = x_.rows();
  g_.resize(m, m);
  const double inv_2b2 = 1.0 / (2.0 * options_.beta * options_.beta);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = i; j < m; ++j)
      g_(i, j) = g_(j, i) = std::exp(-(x_.row(i) - x_.row(j)).squaredNorm() * inv_2b2);
  if (options_.tau > 0) {
    phi_ = mlle_weights(x_, options_.mlle_neighbours, options_.mlle_dimension, options_.mlle_chain_neighbours);
    phi_g_.noalias() = phi_ * g_;
    phi_x_.noalias() = phi_ * x_;
  }
}

SprRegistration::EmOutcome SprRegistration::em_iteration(int it, EmState& em, SprResult& result) {
  const auto y = y_.topRows(n_);
  const bool use_mlle = options_.tau > 0;
  const bool masked = !hidden_.empty();
  const EStepSums& s = e_step_.run(y, t_, em.sigma2, options_.outlier_weight, options_.e_step_epsilon, it > 0,
                                   masked ? hidden_.data() : nullptr, masked ? seen_.data() : nullptr);
  em.evaluated += s.evaluated_terms;
  // Objective L (docs/spr.md "Objective and stopping") at the current T, σ², W.
  double objective = s.neg_log_likelihood + s.np * kDim / 2.0 * std::log(em.sigma2) +
                     em.lambda / 2.0 * (w_.transpose() * g_ * w_).trace() +
                     options_.prior_anchor_points / (2.0 * em.sigma2) * (t_ - x_).squaredNorm();
  if (use_mlle) {
    const Eigen::MatrixX3d& structure = options_.mlle_relative ? (t_minus_x_ = t_ - x_) : t_;
    objective += em.tau / 2.0 * (structure.transpose() * phi_ * structure).trace();
  }
  const double mu_pin = options_.pin_points;
  for (const PointPin& pin : pins_)
    objective += mu_pin / (2.0 * em.sigma2) * (pinned_point(t_, pin) - pin.position).squaredNorm();

  // M-step: (d(P1)G + λσ²I + τσ²ΦG) W = PY − d(P1)X − τσ²ΦX
  // With μ anchor points per node at X: P1 + μ and PY + μX, so the right side is unchanged.
  const double mu = options_.prior_anchor_points;
  p1_anchored_ = s.p1.array() + mu;
  a_.noalias() = p1_anchored_.asDiagonal() * g_;
  a_.diagonal().array() += em.lambda * em.sigma2;
  rhs_.noalias() = s.py - s.p1.asDiagonal() * x_;
  if (use_mlle) {
    a_.noalias() += (em.tau * em.sigma2) * phi_g_;
    if (!options_.mlle_relative) rhs_.noalias() -= (em.tau * em.sigma2) * phi_x_;
  }
  // Held points (docs/spr.md "Held points"): μ_p/(2σ²)‖cᵀT − g‖² adds μ_p·c·cᵀ to d(P1) on both
  // sides, and μ_p·c·gᵀ to the right.
  for (const PointPin& pin : pins_) {
    const Eigen::Index k = pin.node;
    const double c0 = 1.0 - pin.fraction, c1 = pin.fraction;
    const Eigen::RowVector3d miss = pin.position.transpose() - (c0 * x_.row(k) + c1 * x_.row(k + 1));
    const Eigen::RowVectorXd cg = c0 * g_.row(k) + c1 * g_.row(k + 1);
    a_.row(k) += (mu_pin * c0) * cg;
    a_.row(k + 1) += (mu_pin * c1) * cg;
    rhs_.row(k) += (mu_pin * c0) * miss;
    rhs_.row(k + 1) += (mu_pin * c1) * miss;
  }
  lu_.compute(a_);
  w_ = lu_.solve(rhs_);
  t_prev_ = t_;
  t_.noalias() = x_ + g_ * w_;
  // σ² = (Σ Pᵀ1‖y‖² + Σ P1‖t‖² − 2 tr(PYᵀT)) / (N_P D)
  const double np = std::max(s.np, 1e-12);
  em.sigma2 = (s.pt1.head(n_).dot(y.rowwise().squaredNorm()) + s.p1.dot(t_.rowwise().squaredNorm()) -
               2.0 * (s.py.array() * t_.array()).sum()) /
              (np * kDim);
  ++em.iterations;
  if (!t_.allFinite() || !std::isfinite(em.sigma2)) return EmOutcome::kDiverged;
  if (em.sigma2 < options_.sigma2_min) {
    em.sigma2 = options_.sigma2_min;
    return EmOutcome::kConverged;
  }
  const double relative_change = it > 0 ? std::abs((objective - em.objective_prev) / objective) : 1.0;
  em.objective_prev = objective;
  result.objective = objective;
  const double step = std::sqrt((t_ - t_prev_).rowwise().squaredNorm().maxCoeff());
  if (em.iterations >= options_.min_iterations &&
      (relative_change < options_.tolerance || (options_.max_node_step > 0 && step < options_.max_node_step)))
    return EmOutcome::kConverged;
  em.lambda *= options_.anneal;
  em.tau *= options_.anneal;
  return EmOutcome::kContinue;
}

SprResult SprRegistration::register_nodes(const Eigen::MatrixX3d& cloud, const Eigen::MatrixX3d& prior_nodes,
                                          const SprVisibility* visibility, const std::vector<PointPin>* pins) {
  SprResult result;
  result.nodes = prior_nodes;
  if (!options_.is_valid()) {
    result.status = RegistrationStatus::kInvalidOptions;
    return result;
  }
  if ((result.status = check_nodes(prior_nodes)) != RegistrationStatus::kOk) return result;
  pins_.clear();
  if (pins && !pins->empty()) {
    if (!pins_fit(*pins, prior_nodes.rows())) {
      result.status = RegistrationStatus::kInvalidOptions;
      return result;
    }
    pins_ = *pins;
  }
  if ((result.status = prepare(cloud, prior_nodes, visibility, result)) != RegistrationStatus::kOk) return result;
  for (PointPin& pin : pins_) pin.position -= centroid_.transpose();
  EmState em;
  if ((result.status = precheck(em.sigma2)) != RegistrationStatus::kOk) return result;
  build_priors();

  const Eigen::Index m = x_.rows();
  w_.setZero(m, 3);
  t_ = x_;
  em.lambda = options_.lambda;
  em.tau = options_.tau;
  for (int it = 0; it < options_.max_iterations; ++it) {
    const EmOutcome outcome = em_iteration(it, em, result);
    if (outcome == EmOutcome::kDiverged) {
      result.status = RegistrationStatus::kDiverged;
      result.iterations = em.iterations;
      return result;
    }
    if (outcome == EmOutcome::kConverged) break;
  }
  result.iterations = em.iterations;
  result.sigma2 = em.sigma2;
  result.e_step_term_fraction = static_cast<double>(em.evaluated) / (static_cast<double>(m * n_) * em.iterations);
  result.mean_node_move = (t_ - x_).rowwise().norm().mean();
  if (std::sqrt(em.sigma2) > options_.max_final_sigma || result.mean_node_move > options_.max_mean_node_move) {
    result.status = RegistrationStatus::kDiverged;
    return result;
  }
  result.nodes = t_.rowwise() + centroid_;
  return result;
}

}  // namespace ropetrack::registration
