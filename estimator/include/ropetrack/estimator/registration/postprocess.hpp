#pragma once
// Shape post-processing after SPR (paper III.B): a cubic spline through the registered nodes
// resampled to equal arc length (removes zig-zag), then a Ceres least-squares refinement that makes
// every segment exactly L/(N−1) long while staying close to the resampled nodes and smooth.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "ropetrack/estimator/params.hpp"
#include "ropetrack/estimator/registration/point_pin.hpp"
#include "ropetrack/estimator/registration/status.hpp"

namespace ropetrack::registration {

/// The Ceres linear solver of the refinement.
enum class LinearSolver : int {
  kSparseNormalCholesky = 0,  ///< the default; dense normal Cholesky where no sparse library is built in
  kDenseNormalCholesky = 1,
  kDenseQr = 2,
};
constexpr std::array<EnumName<LinearSolver>, 3> enum_names(LinearSolver) {
  return {{{LinearSolver::kSparseNormalCholesky, "sparse_normal_cholesky"},
           {LinearSolver::kDenseNormalCholesky, "dense_normal_cholesky"},
           {LinearSolver::kDenseQr, "dense_qr"}}};
}
inline const char* to_string(LinearSolver solver) { return enum_name(solver); }

struct PostprocessOptions {
  bool enabled = true;  ///< false: the tracker uses SPR's raw nodes
  /// L, m; 0: the length from initialisation / the caller. Not a config key: set from `rope.length`.
  double rope_length = 0.0;
  double data_weight = 1.0;  ///< weight of the node's deviation across the rope
  double tangential_weight = 0.05;  ///< weight of its deviation along the rope (lets length redistribute)
  double length_weight = 100.0;  ///< weight of (‖x_{i+1} − x_i‖ − L/(N−1))
  double smooth_weight = 1.0;  ///< weight of the change of the second difference x_{i−1} − 2x_i + x_{i+1}
  int max_iterations = 5;  ///< Ceres iterations, at most (the exact projection follows)
  double function_tolerance = 1e-6;  ///< Ceres stops when the cost changes by less than this (relative)
  /// Levenberg–Marquardt's first trust-region radius. Large: the first steps are Gauss–Newton
  /// steps, right for this small, nearly linear problem started at the resampled nodes (see
  /// postprocess.cpp); Ceres' default (1e4) damps them so much that 5 iterations never converge.
  double initial_trust_region = 1e8;
  /// Weight of a held point's distance from its gripper (point_pin.hpp; data_weight is 1): the
  /// refinement keeps a held point within a fraction of a millimetre of the gripper.
  double pin_weight = 30.0;
  LinearSolver linear_solver = LinearSolver::kSparseNormalCholesky;
  int spline_samples_per_segment = 8;  ///< arc length integration resolution of the spline
  double length_tolerance = 1e-4;  ///< segments off by more than this after refinement: kPostprocessFailed, m

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "spline resampling + inextensibility refinement after SPR", false, true);
    v("data_weight", data_weight, "Ceres weight of staying at the resampled nodes (across the rope)", 1e-6, 1e6);
    v("tangential_weight", tangential_weight, "Ceres weight of staying at the resampled nodes along the rope", 0.0,
      1e6);
    v("length_weight", length_weight, "Ceres weight of segment length = L/(N-1)", 1e-3, 1e9);
    v("smooth_weight", smooth_weight, "Ceres weight of changing the second difference (no added zig-zag)", 0.0, 1e6);
    v("max_iterations", max_iterations, "Ceres iterations, at most", 1, 1000);
    v("function_tolerance", function_tolerance, "Ceres relative cost-change tolerance", 1e-16, 1e-1);
    v("initial_trust_region", initial_trust_region,
      "Levenberg-Marquardt's initial trust-region radius (large: Gauss-Newton steps first)", 1.0, 1e16);
    v("pin_weight", pin_weight, "Ceres weight of a point held by a gripper staying at the gripper", 0.0, 1e6);
    v("linear_solver", linear_solver, "Ceres linear solver: sparse_normal_cholesky, dense_normal_cholesky or dense_qr");
    v("spline_samples_per_segment", spline_samples_per_segment, "arc length samples per spline segment", 1, 1000);
    v("length_tolerance", length_tolerance, "largest accepted segment length error after refinement, m", 1e-9, 0.1);
  }
  bool is_valid(std::string* error = nullptr) const { return validate_options(*this, error); }
};

/// Arc length of the polyline through `nodes`, m.
double polyline_length(const Eigen::MatrixX3d& nodes);

/// Natural cubic spline through `nodes` (chord-length parameter), sampled at `n` points equally
/// spaced in arc length (first and last points = first and last nodes). Non-finite or fewer than 2
/// nodes: returns an empty matrix.
Eigen::MatrixX3d resample_equal_arc_length(const Eigen::MatrixX3d& nodes, int n, int samples_per_segment = 8);

struct RefineResult {
  Eigen::MatrixX3d nodes;  ///< every segment exactly `length/(n−1)` (to rounding)
  double max_move = 0;  ///< largest ‖refined − input‖, m
  double mean_move = 0;  ///< mean ‖refined − input‖, m
  double max_length_error = 0;  ///< largest |segment − L/(N−1)| after refinement, m
  int ceres_iterations = 0;
  RegistrationStatus status = RegistrationStatus::kOk;
};

/// Ceres refinement. Keeps the problem structure between calls with the same node count (the
/// residual blocks read targets and the segment length from buffers updated in place).
class InextensibleRefiner {
 public:
  explicit InextensibleRefiner(PostprocessOptions options = {});
  ~InextensibleRefiner();
  InextensibleRefiner(InextensibleRefiner&&) noexcept;
  InextensibleRefiner& operator=(InextensibleRefiner&&) noexcept;

  /// Refines `nodes` (N × 3) to a chain of total length `length` (m). With `pins`, each held
  /// point is kept at its gripper (pins that do not fit: kPostprocessFailed).
  RefineResult refine(const Eigen::MatrixX3d& nodes, double length, const std::vector<PointPin>* pins = nullptr);

 private:
  struct Impl;
  PostprocessOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// Moves every node `offset` metres further along its viewing ray from the camera origin.
Eigen::MatrixX3d push_along_view_rays(const Eigen::MatrixX3d& nodes, double offset);

/// One-shot convenience around InextensibleRefiner.
RefineResult refine_inextensible(const Eigen::MatrixX3d& nodes, double length, const PostprocessOptions& options = {},
                                 const std::vector<PointPin>* pins = nullptr);

}  // namespace ropetrack::registration
