#pragma once
// Structure Preserved Registration (Tang & Tomizuka, IJRR 2022; equations in docs/spr.md):
// Coherent Point Drift with a Gaussian motion-coherence kernel G (global prior) and the MLLE
// matrix Φ (local prior), warm-started from the previous rope state.
//
// Notation as in docs/spr.md: Y = observed cloud (N points × 3), X = template nodes (M × 3, the prior),
// T = X + G·W = registered nodes. Units: metres throughout. There is no scale normalisation (so
// β and σ² are in metres / m², λ and τ in 1/m², independent of the rope's shape); internally all
// coordinates are translated by the prior's centroid (exact: SPR is translation invariant) only to
// keep the σ² update free of cancellation.
#include <string>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ropetrack/estimator/params.hpp"
#include "ropetrack/estimator/registration/point_pin.hpp"
#include "ropetrack/estimator/registration/status.hpp"

namespace ropetrack::registration {

/// How the first σ² of a registration is chosen (docs/spr.md "Set-up").
enum class Sigma2Init : int {
  kAllPairs = 0,  ///< Σ‖y−x‖²/(MND) over all pairs, as plain SPR (right for a cold start)
  kNearestNode = 1,  ///< warm start: mean squared distance of each point to its nearest node / D
};
constexpr std::array<EnumName<Sigma2Init>, 2> enum_names(Sigma2Init) {
  return {{{Sigma2Init::kAllPairs, "all_pairs"}, {Sigma2Init::kNearestNode, "nearest_node"}}};
}
inline const char* to_string(Sigma2Init mode) { return enum_name(mode); }

struct SprOptions {
  double beta = 0.1;  ///< coherence kernel width β, m
  double lambda = 1e6;  ///< coherence weight λ0, 1/m²
  double tau = 1e6;  ///< MLLE weight τ0, 1/m²
  /// λ_k = λ0·a^k, τ_k = τ0·a^k (k = iteration in the frame). 1 (off) by default: over a
  /// warm-started frame, annealing weakens the structure priors exactly when parts are hidden
  /// (the raw segments grow uneven); 0.95–0.97 suits cold starts.
  double anneal = 1.0;
  int mlle_neighbours = 6;  ///< k of MLLE
  int mlle_dimension = 1;  ///< intrinsic dimension d of MLLE
  bool mlle_chain_neighbours = true;  ///< neighbours by index along the rope (else Euclidean kNN)
  /// false: the local prior is τ/2·tr(TᵀΦT) exactly as in plain SPR (with d = 1 it also pulls a curved
  /// template straighter); true: τ/2·tr((T−X)ᵀΦ(T−X)), penalising only the change of local
  /// structure (the M-step's −τσ²ΦX term is dropped).
  bool mlle_relative = true;
  double outlier_weight = 0.1;  ///< w of the uniform outlier component
  /// Extension to plain SPR (docs/spr.md "Deviations from plain SPR"): each node gets this many virtual cloud points at
  /// its prior position (P1 += μ, PY += μX in the M-step; not in the σ² update). Nodes the cloud supports (P1 ≈ N/M,
  /// tens of points) hardly feel it; nodes hidden from the camera (P1 ≈ 0) stay where the prior
  /// put them instead of being dragged and rotated by the coherence of the visible part. 0: plain SPR.
  double prior_anchor_points = 0.0;
  /// Extension to plain SPR (docs/spr.md "Held points"): a point held by a gripper (PointPin)
  /// counts as this many virtual cloud points at the gripper, shared by the two nodes around it
  /// (the M-step gets μ_p·c·cᵀ beside d(P1), c the pin's interpolation weights). A node of a seen
  /// rope explains tens of points, so the gripper outweighs the cloud only where it holds the rope.
  double pin_points = 200.0;
  /// Extension to plain SPR (docs/spr.md "Deviations from plain SPR"): the cloud is the rope's visible surface, whose
  /// centroid lies 2r/π in front of the axis (r = rope radius; 3.2 mm for r = 5 mm). Cloud points are moved this far
  /// along their viewing rays (camera at the origin) before registering, so nodes land on the
  /// axis. 0: plain SPR.
  /// Not a config key: the tracker corrects the cloud for the radius itself, so it and
  /// `ropetrack register` run with 0; the default suits a caller of SPR alone on a surface cloud.
  double surface_offset = 0.0032;
  int max_iterations = 30;  ///< EM iterations per call
  int min_iterations = 2;  ///< never stop before this many
  /// Stop when |ΔL/L| < tolerance (objective L of docs/spr.md). In metres L is dominated by
  /// (N_P·D/2)·log σ² (|L| ~ 10⁴), so 1e-4 would stop a sliding rope after 3-4 iterations.
  double tolerance = 1e-5;
  double max_node_step = 1e-4;  ///< also stop when no node moved more than this in one iteration, m (0: off)
  Sigma2Init sigma2_init_mode = Sigma2Init::kNearestNode;
  double sigma2_init_min = 1e-6;  ///< floor of the initial σ², m²
  double sigma2_min = 1e-8;  ///< stop when σ² falls below this, m² (docs/spr.md)
  double e_step_epsilon = 1e-4;  ///< E-step skips P_mn terms provably below this (0: dense, exact)
  int min_points = 20;  ///< fewer finite cloud points: kTooFewPoints
  double single_blob_ratio = 0.15;  ///< cloud bounding-box diagonal < ratio × prior's: kSingleBlob
  double max_prior_distance = 0.1;  ///< median point-to-nearest-prior-node distance above this: kDiverged, m
  double max_final_sigma = 0.03;  ///< final σ above this: kDiverged, m
  double max_mean_node_move = 0.15;  ///< mean node displacement from the prior above this: kDiverged, m

  template <class V>
  void visit(V& v) {
    v("beta", beta, "coherence kernel width beta, m", 1e-3, 10.0);
    v("lambda", lambda, "motion-coherence weight lambda0, 1/m^2", 0.0, 1e9);
    v("tau", tau, "MLLE local-structure weight tau0, 1/m^2 (0: plain deformable CPD)", 0.0, 1e12);
    v("anneal", anneal, "per-iteration annealing factor a of lambda and tau", 0.5, 1.0);
    v("mlle_neighbours", mlle_neighbours, "MLLE neighbour count k", 2, 30);
    v("mlle_dimension", mlle_dimension, "MLLE intrinsic dimension d (1 for a rope)", 1, 3);
    v("mlle_chain_neighbours", mlle_chain_neighbours, "MLLE neighbours by index along the rope (else Euclidean)", false,
      true);
    v("mlle_relative", mlle_relative, "MLLE prior on the change T-X instead of T (false: exactly plain SPR)", false,
      true);
    v("prior_anchor_points", prior_anchor_points, "virtual points per node at its prior position (0: plain SPR)", 0.0,
      1e6);
    v("pin_points", pin_points, "virtual cloud points a point held by a gripper counts as", 0.0, 1e6);
    v("outlier_weight", outlier_weight, "outlier weight w of the uniform component", 0.0, 0.99);
    v("max_iterations", max_iterations, "EM iterations per frame, at most", 1, 10000);
    v("min_iterations", min_iterations, "EM iterations per frame, at least", 1, 10000);
    v("tolerance", tolerance, "stop when the relative objective change |dL/L| is below this", 0.0, 1.0);
    v("max_node_step", max_node_step, "stop when no node moves more than this in an iteration, m (0: off)", 0.0, 1.0);
    v("sigma2_init_mode", sigma2_init_mode, "initial sigma^2: all_pairs (plain SPR) or nearest_node (warm start)");
    v("sigma2_init_min", sigma2_init_min, "floor of the initial sigma^2, m^2", 1e-12, 1.0);
    v("sigma2_min", sigma2_min, "stop when sigma^2 is below this, m^2", 0.0, 1.0);
    v("e_step_epsilon", e_step_epsilon, "E-step skips posteriors provably below this (0: dense)", 0.0, 0.1);
    v("min_points", min_points, "fewer finite cloud points give too_few_points", 1, 1000000);
    v("single_blob_ratio", single_blob_ratio, "cloud bbox diagonal below ratio x prior's gives single_blob", 0.0, 1.0);
    v("max_prior_distance", max_prior_distance, "median point distance to the prior above this gives diverged, m", 1e-3,
      100.0);
    v("max_final_sigma", max_final_sigma, "final sigma above this gives diverged, m", 1e-4, 100.0);
    v("max_mean_node_move", max_mean_node_move, "mean node move from the prior above this gives diverged, m", 1e-3,
      100.0);
  }
  bool check_fields(std::string* error) const;
  bool is_valid(std::string* error = nullptr) const { return validate_options(*this, error); }
};

/// Sufficient statistics of one E-step (docs/spr.md "E-step").
struct EStepSums {
  Eigen::VectorXd p1;  ///< P·1 (M)
  Eigen::VectorXd pt1;  ///< Pᵀ·1 (entries [0, N) valid; the buffer keeps its capacity)
  Eigen::MatrixX3d py;  ///< P·Y (M × 3)
  double np = 0;  ///< N_P = Σ P1
  double neg_log_likelihood = 0;  ///< Σ_n −log(Σ_m exp(−‖y_n−t_m‖²/2σ²) + c)
  long evaluated_terms = 0;  ///< exp() evaluations (≤ M·N); the cutoff's saving
};

/// The E-step, the hot loop. No allocation after the first call with given sizes.
///
/// Cutoff: for point n with nearest node at squared distance d²_min, a term with
/// d²_mn > d²_min + 2σ²·ln(1/ε) has P_mn < ε·exp(−d²_min/2σ²)/(Σ_k … + c) ≤ ε, so it is skipped;
/// each skipped posterior is below ε, the error in P1_m is below ε·(number of points skipping m)
/// and in each denominator below M·ε relative. ε = 0 evaluates every term (dense, exact).
///
/// Candidate lists (exact, not a further approximation): a full scan also records, per point, the
/// nodes within √(d²_min + 2σ²ln(1/ε)) + `margin`. A later call with `reuse_candidates` on the same
/// cloud evaluates only those, which provably contain every node that passes the cutoff as long as
/// no node moved more than margin/2 since the scan and the cutoff has not grown; otherwise it
/// rescans. The terms evaluated, and their order, are the same as a full scan's: same result.
///
/// Visibility (docs/spr.md "Hidden nodes"): with `hidden_nodes` (M flags) and `seen_points` (N
/// flags), a hidden node takes no part in explaining a seen point; recovered points (flag 0) are
/// explained by every node. Either null: every node explains every point.
class SprEStep {
 public:
  /// `cloud` N×3, `nodes` M×3, both in the same (centred) frame.
  const EStepSums& run(const Eigen::Ref<const Eigen::MatrixX3d>& cloud, const Eigen::MatrixX3d& nodes, double sigma2,
                       double outlier_weight, double epsilon, bool reuse_candidates = false,
                       const uint8_t* hidden_nodes = nullptr, const uint8_t* seen_points = nullptr);
  const EStepSums& sums() const { return sums_; }
  /// Full scans done (the rest of the calls used candidate lists).
  long full_scans() const { return full_scans_; }

  double margin = 0.01;  ///< candidate margin, m

 private:
  EStepSums sums_;
  Eigen::ArrayXd tx_, ty_, tz_, d2_, e_;
  Eigen::ArrayXd hx_, hy_, hz_;  // the nodes with the hidden ones moved out of reach (seen points)
  std::vector<int> active_;
  // Candidate lists in CSR form, the nodes and the cutoff they were built for.
  std::vector<int> candidate_offsets_, candidates_;
  Eigen::MatrixX3d scan_nodes_;
  double scan_cutoff_ = 0;
  long full_scans_ = 0;
};

struct SprResult {
  Eigen::MatrixX3d nodes;  ///< registered nodes T (M × 3, metres, caller's frame)
  int iterations = 0;  ///< EM iterations run
  double sigma2 = 0;  ///< final σ², m²
  double objective = 0;  ///< final objective L of docs/spr.md
  double mean_node_move = 0;  ///< mean ‖T − X‖, m
  double e_step_term_fraction = 0;  ///< evaluated / (M·N·iterations): what the cutoff kept
  int dropped_points = 0;  ///< non-finite cloud points ignored
  RegistrationStatus status = RegistrationStatus::kOk;
};

/// Which nodes the image shows hidden, and which cloud points were seen this frame (not recovered);
/// see SprEStep. Empty vectors: no visibility information.
struct SprVisibility {
  std::vector<uint8_t> hidden_nodes;  ///< per prior node: 1 = something in front of it hides it
  std::vector<uint8_t> seen_points;  ///< per cloud point: 1 = seen this frame, 0 = recovered
};

/// SPR on one frame. Keeps its buffers between calls (no per-frame allocation at fixed sizes).
class SprRegistration {
 public:
  explicit SprRegistration(SprOptions options = {});
  const SprOptions& options() const { return options_; }

  /// Registers `prior_nodes` (X, the previous rope state, M × 3) to `cloud` (Y, N × 3). On any
  /// status but kOk, `nodes` holds the prior unchanged.
  /// With `visibility`, hidden nodes do not explain seen points (sizes must match the cloud's and
  /// the prior's, else kInvalidOptions).
  /// With `pins` (PointPin, caller's frame), each held point is pulled to its place; pins that
  /// do not fit the prior give kInvalidOptions. No pins: plain arithmetic, bit for bit.
  SprResult register_nodes(const Eigen::MatrixX3d& cloud, const Eigen::MatrixX3d& prior_nodes,
                           const SprVisibility* visibility = nullptr, const std::vector<PointPin>* pins = nullptr);

 private:
  // The steps of register_nodes (docs/spr.md "Set-up", "E-step", "M-step").
  struct EmState {
    double sigma2 = 0, lambda = 0, tau = 0, objective_prev = 0;
    long evaluated = 0;
    int iterations = 0;
  };
  enum class EmOutcome { kContinue, kConverged, kDiverged };
  /// Centres the cloud on the prior's centroid into y_ (non-finite points dropped); x_ = prior.
  RegistrationStatus prepare(const Eigen::MatrixX3d& cloud, const Eigen::MatrixX3d& prior_nodes,
                             const SprVisibility* visibility, SprResult& result);
  /// Nearest-node distances: the divergence test before registering, and the initial σ².
  RegistrationStatus precheck(double& sigma2);
  /// The priors of the template, fixed within the frame: kernel G and MLLE Φ.
  void build_priors();
  /// One EM iteration (E-step, objective, M-step, σ²) and the stopping tests.
  EmOutcome em_iteration(int it, EmState& em, SprResult& result);

  SprOptions options_;
  Eigen::Index n_ = 0;  // valid rows of y_ this frame
  Eigen::RowVector3d centroid_ = Eigen::RowVector3d::Zero();
  SprEStep e_step_;
  Eigen::MatrixX3d y_;  // cloud buffer, capacity rows; [0, N) valid
  std::vector<uint8_t> seen_, hidden_;  // visibility of y_'s rows and the nodes (empty: none)
  std::vector<PointPin> pins_;  // this frame's held points, centred like y_
  Eigen::MatrixX3d t_minus_x_;
  Eigen::VectorXd p1_anchored_;
  Eigen::ArrayXd sx_, sy_, sz_;
  Eigen::MatrixX3d x_, t_, w_, rhs_, phi_x_, t_prev_;
  Eigen::MatrixXd g_, phi_, phi_g_, a_;
  std::vector<double> nearest_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

/// Status of a node chain used as prior or input: kInvalidNodes when non-finite, fewer than
/// `min_nodes`, or two nodes closer than `min_separation` (m); kOk otherwise.
RegistrationStatus check_nodes(const Eigen::MatrixX3d& nodes, int min_nodes = 3, double min_separation = 1e-6);

}  // namespace ropetrack::registration
