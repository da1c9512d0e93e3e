// Spline resampling and Ceres inextensibility refinement (paper III.B; see postprocess.hpp).
#include "ropetrack/estimator/registration/postprocess.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>

namespace ropetrack::registration {
namespace {

// Natural cubic spline through points P_i at parameters t_i (chord length), per coordinate.
struct CubicSpline {
  std::vector<double> t;
  Eigen::MatrixX3d p, m;  // values and second derivatives at the knots

  explicit CubicSpline(const Eigen::MatrixX3d& points) {
    // Knots: drop points coincident with their predecessor (zero-length chord).
    std::vector<Eigen::Index> keep{0};
    for (Eigen::Index i = 1; i < points.rows(); ++i)
      if ((points.row(i) - points.row(keep.back())).norm() > 1e-9) keep.push_back(i);
    const auto n = static_cast<Eigen::Index>(keep.size());
    p.resize(n, 3);
    t.assign(static_cast<size_t>(n), 0.0);
    for (Eigen::Index i = 0; i < n; ++i) p.row(i) = points.row(keep[static_cast<size_t>(i)]);
    for (Eigen::Index i = 1; i < n; ++i)
      t[static_cast<size_t>(i)] = t[static_cast<size_t>(i - 1)] + (p.row(i) - p.row(i - 1)).norm();
    m.setZero(n, 3);
    if (n < 3) return;
    // Tridiagonal system (Thomas algorithm) for the interior second derivatives.
    std::vector<double> diag(static_cast<size_t>(n), 0.0), upper(static_cast<size_t>(n), 0.0);
    Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(n, 3);
    for (Eigen::Index i = 1; i + 1 < n; ++i) {
      const double h0 = h(i - 1), h1 = h(i);
      diag[static_cast<size_t>(i)] = 2.0 * (h0 + h1);
      upper[static_cast<size_t>(i)] = h1;
      rhs.row(i) = 6.0 * ((p.row(i + 1) - p.row(i)) / h1 - (p.row(i) - p.row(i - 1)) / h0);
    }
    // Forward sweep (lower coefficient of row i is h(i−1)); row 1 has M_0 = 0.
    for (Eigen::Index i = 2; i + 1 < n; ++i) {
      const double factor = h(i - 1) / diag[static_cast<size_t>(i - 1)];
      diag[static_cast<size_t>(i)] -= factor * upper[static_cast<size_t>(i - 1)];
      rhs.row(i) -= factor * rhs.row(i - 1);
    }
    for (Eigen::Index i = n - 2; i >= 1; --i) {
      Eigen::RowVector3d value = rhs.row(i);
      if (i + 1 < n - 1) value -= upper[static_cast<size_t>(i)] * m.row(i + 1);
      m.row(i) = value / diag[static_cast<size_t>(i)];
    }
  }
  double h(Eigen::Index i) const { return t[static_cast<size_t>(i + 1)] - t[static_cast<size_t>(i)]; }
  Eigen::Index segments() const { return p.rows() - 1; }
  // Position on segment i at local parameter u ∈ [0, h_i].
  Eigen::RowVector3d eval(Eigen::Index i, double u) const {
    const double hi = h(i), a = (hi - u) / hi, b = u / hi;
    return a * p.row(i) + b * p.row(i + 1) +
           ((a * a * a - a) * m.row(i) + (b * b * b - b) * m.row(i + 1)) * (hi * hi / 6.0);
  }
};

// Analytic residuals (cheaper than autodiff for these tiny blocks).
class SegmentLengthCost final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  SegmentLengthCost(const double* length, double weight) : length_(length), weight_(weight) {}
  bool Evaluate(double const* const* x, double* r, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> a(x[0]), b(x[1]);
    const Eigen::Vector3d d = b - a;
    const double norm = std::max(d.norm(), 1e-12);
    r[0] = weight_ * (norm - *length_);
    const Eigen::Vector3d grad = weight_ * d / norm;
    if (jacobians) {
      for (int b = 0; b < 2; ++b) {
        if (!jacobians[b]) continue;
        Eigen::Map<Eigen::RowVector3d> jacobian(jacobians[b]);
        jacobian = (b == 0 ? -1.0 : 1.0) * grad.transpose();
      }
    }
    return true;
  }

 private:
  const double* length_;
  double weight_;
};

// r = A (x − x̂): A = w_n (I − t tᵀ) + w_t t tᵀ with the input chain's tangent t, so nodes may
// slide along the rope (to take up length) more freely than they may leave it.
class DataCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  DataCost(const double* target, const double* weight_matrix) : target_(target), a_(weight_matrix) {}
  bool Evaluate(double const* const* x, double* r, double** jacobians) const override {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> a(a_);
    const Eigen::Vector3d d = Eigen::Map<const Eigen::Vector3d>(x[0]) - Eigen::Map<const Eigen::Vector3d>(target_);
    Eigen::Map<Eigen::Vector3d> residual(r);
    residual = a * d;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> jacobian(jacobians[0]);
      jacobian = a;
    }
    return true;
  }

 private:
  const double* target_;
  const double* a_;
};

// r = w ((x_{i−1} − 2x_i + x_{i+1}) − (the same of the input)): penalises zig-zag the refinement
// would add, not the rope's own curvature.
class SecondDifferenceCost final : public ceres::SizedCostFunction<3, 3, 3, 3> {
 public:
  SecondDifferenceCost(const double* target, double weight) : target_(target), weight_(weight) {}
  bool Evaluate(double const* const* x, double* r, double** jacobians) const override {
    for (int c = 0; c < 3; ++c) r[c] = weight_ * (x[0][c] - 2.0 * x[1][c] + x[2][c] - target_[c]);
    if (jacobians) {
      const double factor[3] = {weight_, -2.0 * weight_, weight_};
      for (int b = 0; b < 3; ++b)
        if (jacobians[b]) {
          Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> jacobian(jacobians[b]);
          jacobian = factor[b] * Eigen::Matrix3d::Identity();
        }
    }
    return true;
  }

 private:
  const double* target_;
  double weight_;
};

// r = w ((1 − f) x_k + f x_{k+1} − g): a point held by a gripper stays at it (point_pin.hpp).
class PinCost final : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  PinCost(const PointPin& pin, double weight) : pin_(pin), weight_(weight) {}
  bool Evaluate(double const* const* x, double* r, double** jacobians) const override {
    const double c0 = 1.0 - pin_.fraction, c1 = pin_.fraction;
    for (int c = 0; c < 3; ++c) r[c] = weight_ * (c0 * x[0][c] + c1 * x[1][c] - pin_.position[c]);
    if (jacobians) {
      const double factor[2] = {weight_ * c0, weight_ * c1};
      for (int b = 0; b < 2; ++b)
        if (jacobians[b]) {
          Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> jacobian(jacobians[b]);
          jacobian = factor[b] * Eigen::Matrix3d::Identity();
        }
    }
    return true;
  }

 private:
  PointPin pin_;
  double weight_;
};

}  // namespace

double polyline_length(const Eigen::MatrixX3d& nodes) {
  double length = 0;
  for (Eigen::Index i = 1; i < nodes.rows(); ++i) length += (nodes.row(i) - nodes.row(i - 1)).norm();
  return length;
}

Eigen::MatrixX3d resample_equal_arc_length(const Eigen::MatrixX3d& nodes, int n, int samples_per_segment) {
  if (n < 2 || nodes.rows() < 2 || !nodes.allFinite()) return {};
  const CubicSpline spline(nodes);
  if (spline.segments() < 1) return {};
  samples_per_segment = std::max(1, samples_per_segment);
  // Arc length table over the spline sampled at `samples_per_segment` points per segment.
  const Eigen::Index segments = spline.segments();
  const Eigen::Index samples = segments * samples_per_segment + 1;
  std::vector<double> arc(static_cast<size_t>(samples), 0.0);
  Eigen::RowVector3d previous = spline.p.row(0);
  for (Eigen::Index s = 1; s < samples; ++s) {
    const Eigen::Index seg = std::min((s - 1) / samples_per_segment, segments - 1);
    const double u = spline.h(seg) * static_cast<double>(s - seg * samples_per_segment) / samples_per_segment;
    const Eigen::RowVector3d point = spline.eval(seg, u);
    arc[static_cast<size_t>(s)] = arc[static_cast<size_t>(s - 1)] + (point - previous).norm();
    previous = point;
  }
  const double total = arc.back();
  Eigen::MatrixX3d out(n, 3);
  out.row(0) = spline.p.row(0);
  out.row(n - 1) = spline.p.row(spline.p.rows() - 1);
  Eigen::Index s = 1;
  for (int j = 1; j + 1 < n; ++j) {
    const double target = total * j / (n - 1);
    while (s + 1 < samples && arc[static_cast<size_t>(s)] < target) ++s;
    // Linear in the spline parameter between samples s−1 and s (then evaluated on the spline).
    const double a0 = arc[static_cast<size_t>(s - 1)], a1 = arc[static_cast<size_t>(s)];
    const double f = a1 > a0 ? std::clamp((target - a0) / (a1 - a0), 0.0, 1.0) : 0.0;
    const double global = (static_cast<double>(s - 1) + f) / samples_per_segment;  // in segments
    const Eigen::Index seg = std::min(static_cast<Eigen::Index>(global), segments - 1);
    out.row(j) = spline.eval(seg, (global - static_cast<double>(seg)) * spline.h(seg));
  }
  return out;
}

struct InextensibleRefiner::Impl {
  int n = 0;
  std::vector<double> params, targets, data_matrices, second_differences;
  double segment = 0;
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Options solver;

  void build(int nodes, const PostprocessOptions& options) {
    n = nodes;
    params.assign(static_cast<size_t>(3 * n), 0.0);
    targets.assign(static_cast<size_t>(3 * n), 0.0);
    data_matrices.assign(static_cast<size_t>(9 * n), 0.0);
    second_differences.assign(static_cast<size_t>(3 * n), 0.0);
    ceres::Problem::Options problem_options;
    problem_options.enable_fast_removal = false;
    problem = std::make_unique<ceres::Problem>(problem_options);
    double* x = params.data();
    for (int i = 0; i < n; ++i) problem->AddParameterBlock(x + 3 * i, 3);
    for (int i = 0; i < n; ++i)
      problem->AddResidualBlock(new DataCost(targets.data() + 3 * i, data_matrices.data() + 9 * i), nullptr, x + 3 * i);
    for (int i = 0; i + 1 < n; ++i)
      problem->AddResidualBlock(new SegmentLengthCost(&segment, options.length_weight), nullptr, x + 3 * i,
                                x + 3 * (i + 1));
    if (options.smooth_weight > 0)
      for (int i = 1; i + 1 < n; ++i)
        problem->AddResidualBlock(new SecondDifferenceCost(second_differences.data() + 3 * i, options.smooth_weight),
                                  nullptr, x + 3 * (i - 1), x + 3 * i, x + 3 * (i + 1));
    solver = ceres::Solver::Options();
    solver.minimizer_type = ceres::TRUST_REGION;
    solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    // The normal equations are banded (each node couples to ±2 neighbours): the sparse Cholesky
    // wins even at 150 unknowns (a tracker run on arm_over, callgrind: 1.27 G instructions in
    // refine() with it, 11.7 G with the dense normal Cholesky).
    if (options.linear_solver == LinearSolver::kSparseNormalCholesky &&
        ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
      solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    } else if (options.linear_solver == LinearSolver::kSparseNormalCholesky &&
               ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
      solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      solver.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    } else if (options.linear_solver == LinearSolver::kDenseQr) {
      solver.linear_solver_type = ceres::DENSE_QR;
    } else {
      solver.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    }
    solver.max_num_iterations = options.max_iterations;
    // The residuals are linear (data, second differences) or nearly so (segment lengths, whose
    // curvature over a step is |Δx|²/ℓ with steps of a fraction of a millimetre against ℓ = 2 cm),
    // and the start — the spline-resampled nodes — is close to the optimum, so Gauss–Newton steps
    // converge in about two iterations. Ceres' default radius (1e4) makes the first LM steps
    // heavily damped, so that the iteration cap, not convergence, would end the solve. With a
    // large radius it stops by function_tolerance after about two iterations, with the accuracy of
    // many damped iterations (docs/performance.md).
    solver.initial_trust_region_radius = options.initial_trust_region;
    solver.num_threads = 1;
    solver.logging_type = ceres::SILENT;
    solver.minimizer_progress_to_stdout = false;
    // The exact projection after the solve removes what a loose tolerance leaves.
    solver.function_tolerance = options.function_tolerance;
    solver.gradient_tolerance = 1e-14;
    solver.parameter_tolerance = 1e-10;
  }
};

InextensibleRefiner::InextensibleRefiner(PostprocessOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()) {}
InextensibleRefiner::~InextensibleRefiner() = default;
InextensibleRefiner::InextensibleRefiner(InextensibleRefiner&&) noexcept = default;
InextensibleRefiner& InextensibleRefiner::operator=(InextensibleRefiner&&) noexcept = default;

RefineResult InextensibleRefiner::refine(const Eigen::MatrixX3d& nodes, double length,
                                         const std::vector<PointPin>* pins) {
  RefineResult result;
  result.nodes = nodes;
  const auto n = static_cast<int>(nodes.rows());
  const bool pinned = pins && !pins->empty();
  if (n < 2 || !nodes.allFinite() || !(length > 0) || !std::isfinite(length) || !options_.is_valid() ||
      (pinned && !pins_fit(*pins, n))) {
    result.status = RegistrationStatus::kPostprocessFailed;
    return result;
  }
  Impl& impl = *impl_;
  if (impl.n != n || !impl.problem) impl.build(n, options_);
  impl.segment = length / (n - 1);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      impl.params[static_cast<size_t>(3 * i + c)] = impl.targets[static_cast<size_t>(3 * i + c)] = nodes(i, c);
  for (int i = 0; i < n; ++i) {
    const Eigen::RowVector3d chord = nodes.row(std::min(i + 1, n - 1)) - nodes.row(std::max(i - 1, 0));
    const Eigen::Vector3d t =
        chord.norm() > 0 ? Eigen::Vector3d(chord.transpose() / chord.norm()) : Eigen::Vector3d::Zero();
    const Eigen::Matrix3d tt = t * t.transpose();
    const Eigen::Matrix3d a =
        options_.data_weight * (Eigen::Matrix3d::Identity() - tt) + options_.tangential_weight * tt;
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(impl.data_matrices.data() + 9 * i) = a;
    if (i > 0 && i + 1 < n) {
      const Eigen::RowVector3d second = nodes.row(i - 1) - 2.0 * nodes.row(i) + nodes.row(i + 1);
      for (int c = 0; c < 3; ++c) impl.second_differences[static_cast<size_t>(3 * i + c)] = second[c];
    }
  }
  // Held points are residual blocks of this call only; the rest of the problem is kept.
  std::vector<ceres::ResidualBlockId> pin_blocks;
  if (pinned)
    for (const PointPin& pin : *pins)
      pin_blocks.push_back(impl.problem->AddResidualBlock(new PinCost(pin, options_.pin_weight), nullptr,
                                                          impl.params.data() + 3 * pin.node,
                                                          impl.params.data() + 3 * (pin.node + 1)));
  ceres::Solver::Summary summary;
  ceres::Solve(impl.solver, impl.problem.get(), &summary);
  for (ceres::ResidualBlockId block : pin_blocks) impl.problem->RemoveResidualBlock(block);
  result.ceres_iterations = static_cast<int>(summary.iterations.size());
  Eigen::MatrixX3d refined(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) refined(i, c) = impl.params[static_cast<size_t>(3 * i + c)];
  if (!refined.allFinite()) {
    result.status = RegistrationStatus::kPostprocessFailed;
    return result;
  }
  // The penalty leaves length errors of ~(other residuals)/length_weight²; an exact projection
  // from the middle node outwards (each node moved along its segment's direction) removes them.
  // With a held point, outwards from the node nearest it, which the projection keeps in place.
  const PointPin* first_pin = pinned ? &pins->front() : nullptr;
  const int middle = first_pin ? first_pin->node + (first_pin->fraction > 0.5 ? 1 : 0) : (n - 1) / 2;
  for (int i = middle + 1; i < n; ++i) {
    const Eigen::RowVector3d d = refined.row(i) - refined.row(i - 1);
    const double norm = d.norm();
    if (norm < 1e-12) {
      result.status = RegistrationStatus::kPostprocessFailed;
      return result;
    }
    refined.row(i) = refined.row(i - 1) + d * (impl.segment / norm);
  }
  for (int i = middle - 1; i >= 0; --i) {
    const Eigen::RowVector3d d = refined.row(i) - refined.row(i + 1);
    const double norm = d.norm();
    if (norm < 1e-12) {
      result.status = RegistrationStatus::kPostprocessFailed;
      return result;
    }
    refined.row(i) = refined.row(i + 1) + d * (impl.segment / norm);
  }
  for (int i = 0; i + 1 < n; ++i)
    result.max_length_error =
        std::max(result.max_length_error, std::abs((refined.row(i + 1) - refined.row(i)).norm() - impl.segment));
  const Eigen::VectorXd moves = (refined - nodes).rowwise().norm();
  result.max_move = moves.maxCoeff();
  result.mean_move = moves.mean();
  result.nodes = std::move(refined);
  if (result.max_length_error > options_.length_tolerance) result.status = RegistrationStatus::kPostprocessFailed;
  return result;
}

Eigen::MatrixX3d push_along_view_rays(const Eigen::MatrixX3d& nodes, double offset) {
  Eigen::MatrixX3d out = nodes;
  if (offset == 0) return out;
  for (Eigen::Index i = 0; i < out.rows(); ++i) {
    const double range = out.row(i).norm();
    if (range > 0) out.row(i) *= (range + offset) / range;
  }
  return out;
}

RefineResult refine_inextensible(const Eigen::MatrixX3d& nodes, double length, const PostprocessOptions& options,
                                 const std::vector<PointPin>* pins) {
  InextensibleRefiner refiner(options);
  return refiner.refine(nodes, length, pins);
}

}  // namespace ropetrack::registration
