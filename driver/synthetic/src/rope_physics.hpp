#pragma once
// Position-based (XPBD) rope simulator with kinematic grasps, the motion model of the synthetic scenes.
//
// It is deliberately a different physical model from the tracker's (a Bullet capsule chain under feedback
// linearization), so that a scene does not judge the tracker against its own model.
//
// World frame: z up, SI units. The rope is a chain of P particles equally spaced by arc length, joined by
// P-1 segments of rest length l = L/(P-1). Particle masses are lumped from the linear density
// rho*pi*r^2 (end particles get half a segment, the others a full one). One step() is one frame; it runs
// `substeps` XPBD substeps of one constraint pass each (Macklin, Mueller, Chentanez: "XPBD: position-based
// simulation of compliant constrained dynamics", 2016; Macklin et al.: "Small steps in physics simulation",
// 2019):
//   predict:  v <- v*exp(-damping*h) + h*g;  x <- x_prev + h*v                    (free particles)
//   grasps:   a grasped particle is kinematic (inverse mass 0) and set to its target, interpolated
//             linearly over the substeps of the frame from the previous target to the new one
//   taut:     between two consecutive grasped particles a < b with |x_b - x_a| >= (b-a)*l (hands at least
//             as far apart as the rope between them: no inextensible shape exists) the particles are laid
//             straight and evenly spaced and are kinematic for the substep (counted by taut_substeps())
//   bending:  vector constraints C_i = (x_{i-1} - 2 x_i + x_{i+1}) / l at the P-2 inner particles
//             (|C_i| = 2 sin(theta_i/2) ~ theta_i, the turning angle), compliance alpha = l / EI, so the
//             energy is EI/(2l) |C_i|^2 ~ (EI/2) kappa^2 l. Their gradients are constant, so one XPBD
//             iteration of all of them together, (G W G^T + alpha~) lambda = -C, is solved exactly with a
//             pentadiagonal LDL^T, re-factorised when h or the kinematic set changes (a Gauss-Seidel
//             sweep with alternating direction went unstable for EI >~ 2e-3 at 30 substeps; a one-way
//             sweep is lopsided)
//   stretch:  C_j = |x_{j+1} - x_j| - l for all segments at once: one linearised (Newton) step solved
//             exactly with the tridiagonal system (J W J^T + alpha~) lambda = -C (Thomas algorithm),
//             compliance alpha = l / EA (default 1/EA = 0: inextensible; at least 1e-8 1/N internally)
//   table:    z >= table_height + r; the normal correction d = (table_height + r) - z drives Coulomb
//             friction: the substep's tangential displacement t = (x - x_prev)_xy is cancelled if
//             |t| < mu_s*d, else shortened by mu_k*d
//   velocity: v <- (x - x_prev) / h
// alpha~ = alpha / h^2 in every constraint; lambda starts at 0 in every substep (one iteration), so the
// XPBD alpha~*lambda term vanishes. Order within a substep: predict, grasps, taut runs, bending, stretch,
// table.
// At static equilibrium this gives exactly C = -alpha*F (Hooke with compliance alpha) for both springs.
// Everything is deterministic: same inputs, same binary, bit-identical outputs (no threads, no clocks,
// no randomness, fixed evaluation order). No I/O.
//
// Grasps snap to the nearest particle (round half up); see grasp().
//
// Not modelled: self-contact and rope-rope contact (a folded rope passes through itself), obstacles other
// than the infinite table, twist/torsion, a rest curvature (the rest shape is straight), the grasp's
// orientation (a grasp is a point pivot; two grasps on neighbouring particles clamp the tangent), and
// rolling; friction is isotropic and acts only on free particles (grasped ones are held by the hand, also
// below the table). Hands further apart than the rope allows stretch it (no tearing, no slipping grip).
// A rope held very nearly taut (slack below ~1e-4 of the held length) rings by about 1 mm: the tension
// there exceeds what one linearised stretch solve per substep handles without overshoot.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ropetrack::synthetic::detail {

/// Model parameters; every default is the documented one. Checked by is_valid(); the constructor throws
/// std::invalid_argument with the same message if it fails.
struct RopePhysicsParams {
  double length = 1.0;  ///< rope length L, m
  double radius = 0.005;  ///< rope radius r (particles rest at z = table_height + r), m
  double density = 1500.0;  ///< material density, kg/m^3 (linear density rho*pi*r^2)
  int particles = 81;  ///< particle count P, >= 3
  int substeps = 30;  ///< XPBD substeps per step() call (one constraint pass each)
  double bending_stiffness = 5e-4;  ///< bending stiffness EI, N*m^2 (0: a limp chain)
  double axial_compliance = 0.0;  ///< 1/EA, 1/N (0: inextensible, in effect 1e-8, i.e. EA = 1e8 N)
  double damping = 0.5;  ///< velocity damping rate, 1/s (free particles)
  double gravity = 9.81;  ///< gravitational acceleration along -z, m/s^2
  bool table = true;  ///< an infinite table plane z = table_height is present
  double table_height = 0.0;  ///< m
  double static_friction = 0.5;  ///< mu_s, table contact
  double kinetic_friction = 0.4;  ///< mu_k, table contact, <= mu_s

  /// False, with `*error` (if given) naming the first bad field, e.g. "particles: must be in [3, 100000] (got 2)".
  bool is_valid(std::string* error = nullptr) const;
};

/// The table's position-based Coulomb rule for one particle and substep: `tangential` is the particle's
/// tangential displacement over the substep, `normal_correction` (>= 0) how far the contact pushed it out
/// of the table. Returns the tangential displacement it keeps: none if |t| < mu_s*d (sticking), else t
/// shortened by mu_k*d (sliding; never reversed).
Eigen::Vector2d friction_displacement(const Eigen::Vector2d& tangential, double normal_correction, double mu_s,
                                      double mu_k);

class RopePhysics {
 public:
  using Params = RopePhysicsParams;

  /// `centreline`: a polyline (one point per row, world frame, at least 2 rows). The rope occupies its
  /// first `params.length` metres, resampled by arc length into `params.particles` particles (particle k at
  /// s = k*l along the polyline; where the polyline has corners the chord is slightly shorter than l).
  /// Particles below the table (z < table_height + r) are lifted onto it. Velocities start at zero.
  /// Throws std::invalid_argument for invalid params, fewer than 2 rows, non-finite points, or a polyline
  /// shorter than L (relative tolerance 1e-9).
  explicit RopePhysics(const Eigen::MatrixX3d& centreline, const Params& params = Params());

  const Params& params() const { return params_; }
  int particle_count() const { return static_cast<int>(x_.cols()); }
  double segment_length() const { return rest_; }  ///< rest length l = L/(P-1), m
  double mass() const;  ///< total mass, kg
  double time() const { return time_; }  ///< sum of the dt of all step() calls, s

  /// Particle positions / velocities, one column per particle (3 x P), index 0 at s = 0.
  const Eigen::Matrix3Xd& positions() const { return x_; }
  const Eigen::Matrix3Xd& velocities() const { return v_; }

  /// Material point at arc length s in [0, L] (linear between particles); throws std::invalid_argument
  /// outside (relative tolerance 1e-12) or for NaN.
  Eigen::Vector3d point_at(double s) const;
  /// n >= 2 material points at s = k*L/(n-1), k = 0..n-1, one per row: row k is the same piece of rope in
  /// every frame. Throws std::invalid_argument for n < 2.
  Eigen::MatrixX3d material_points(int n) const;
  /// Current centreline length (sum of segment lengths), m.
  double current_length() const;
  /// Largest |segment length / l - 1| over all segments.
  double max_segment_strain() const;
  /// Substeps (since construction) in which two grasps were at least as far apart as the rope between
  /// them, so that run was laid straight and stretched (see step()). A sensible scene keeps this at 0.
  long taut_substeps() const { return taut_substeps_; }

  /// Grasps the material point at arc length s in [0, L] and returns its id (ids count up from 0, never
  /// reused). The grasp snaps to the nearest particle (round half up); grasp_arc_length() gives the
  /// snapped s, at most l/2 from the requested one. Why snap: the grasped particle becomes kinematic
  /// (inverse mass 0), so it sits exactly on its target and the stretch and bending solves correct only
  /// its free neighbours. Pinning a point between two particles would need a weighted point constraint
  /// that fights the stretch solve (mm-level errors under tension) or a rigidly oriented segment.
  /// The particle moves from where it is to `target` over the next step() (linearly over its substeps);
  /// pass point_at(s) as the first target for a pickup without a jerk. Throws std::invalid_argument for s
  /// outside [0, L], a non-finite target, or a particle that is already grasped.
  int grasp(double s, const Eigen::Vector3d& target);
  /// New target of a grasp, reached at the end of the next step(); the substeps interpolate linearly from
  /// the previous target, so fast hand motions stay stable. Throws std::invalid_argument for an unknown id
  /// or a non-finite target.
  void move_grasp(int id, const Eigen::Vector3d& target);
  /// Lets go; the particle keeps the velocity of its last substep. Throws std::invalid_argument for an
  /// unknown id.
  void release(int id);
  void release_all();
  bool has_grasp(int id) const;
  int grasp_count() const { return static_cast<int>(grasps_.size()); }
  double grasp_arc_length(int id) const;  ///< snapped s of the grasped particle; throws for an unknown id
  int grasp_particle(int id) const;  ///< index of the grasped particle; throws for an unknown id

  /// Advances one frame of dt seconds (> 0, finite; typically 1/30) in params().substeps substeps.
  /// Throws std::invalid_argument for a bad dt.
  void step(double dt);
  /// Steps `frames` frames of dt with no grasp so that a laid-down rope comes to rest; returns the largest
  /// particle speed after the last frame (m/s). Throws std::logic_error if a grasp is active and
  /// std::invalid_argument for frames < 0 or a bad dt.
  double settle(int frames, double dt = 1.0 / 30.0);

 private:
  struct Grasp {
    int id;
    int particle;
    Eigen::Vector3d from;  ///< target at the start of the next step()
    Eigen::Vector3d to;  ///< target at its end
  };
  const Grasp& find(int id) const;
  Grasp& find(int id);
  void substep(double h, double frac, double decay);
  void factor_bending(double h);
  void solve_bending();
  void solve_stretch(double h);
  void solve_table();

  Params params_;
  double rest_ = 0;  ///< l
  Eigen::Matrix3Xd x_;  ///< positions
  Eigen::Matrix3Xd v_;  ///< velocities
  Eigen::Matrix3Xd prev_;  ///< positions at the start of the substep
  Eigen::VectorXd w_free_;  ///< inverse masses
  Eigen::VectorXd w_grasp_;  ///< inverse masses of this step (0 for grasped particles)
  Eigen::VectorXd w_;  ///< inverse masses of this substep (also 0 for taut runs)
  std::vector<int> kinematic_;  ///< grasped particles of this step, ascending
  std::vector<Grasp> grasps_;  ///< in id order
  int next_id_ = 0;
  double time_ = 0;
  long taut_substeps_ = 0;
  // Stretch-solve scratch (P-1 each).
  Eigen::Matrix3Xd n_;
  Eigen::VectorXd diag_, off_, rhs_, cp_, lambda_;
  // Bending solve (P-2 each): LDL^T factors of the pentadiagonal system, and the right-hand side / lambda.
  Eigen::VectorXd bend_d_, bend_inv_d_, bend_l1_, bend_l2_;
  Eigen::VectorXd factored_w_;  ///< the w_ and h the factors are for
  double factored_h_ = 0;
  Eigen::Matrix3Xd bend_y_;
};

}  // namespace ropetrack::synthetic::detail
