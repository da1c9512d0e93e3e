#include "rope_physics.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace ropetrack::synthetic::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMinAxialCompliance = 1e-8;  // 1/N: EA <= 1e8 N (a 1 cm steel wire has 1.6e7 N)

std::string number(double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round-trip form
  return std::string(buffer, result.ptr);
}

bool fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// Checks lo <= v <= hi (finite) and names `field` on failure.
bool check_range(std::string* error, const char* field, double v, double lo, double hi, bool lo_open = false) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (ok) return true;
  return fail(error, std::string(field) + ": must be in " + (lo_open ? "(" : "[") + number(lo) + ", " + number(hi) +
                         "] (got " + number(v) + ")");
}

bool check_range_int(std::string* error, const char* field, int v, int lo, int hi) {
  if (v >= lo && v <= hi) return true;
  return fail(error, std::string(field) + ": must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                         "] (got " + std::to_string(v) + ")");
}

void check_dt(double dt) {
  if (!(std::isfinite(dt) && dt > 0)) throw std::invalid_argument("RopePhysics: dt must be finite and > 0");
}

}  // namespace

bool RopePhysicsParams::is_valid(std::string* error) const {
  return check_range(error, "length", length, 0.0, 1e3, true) && check_range(error, "radius", radius, 0.0, 1.0, true) &&
         check_range(error, "density", density, 0.0, 1e5, true) &&
         check_range_int(error, "particles", particles, 3, 100000) &&
         check_range_int(error, "substeps", substeps, 1, 10000) &&
         check_range(error, "bending_stiffness", bending_stiffness, 0.0, 1e6) &&
         check_range(error, "axial_compliance", axial_compliance, 0.0, 1e3) &&
         check_range(error, "damping", damping, 0.0, 1e3) && check_range(error, "gravity", gravity, 0.0, 1e3) &&
         check_range(error, "table_height", table_height, -1e6, 1e6) &&
         check_range(error, "static_friction", static_friction, 0.0, 10.0) &&
         check_range(error, "kinetic_friction", kinetic_friction, 0.0, 10.0) &&
         (kinetic_friction <= static_friction ||
          fail(error, "kinetic_friction: must be <= static_friction = " + number(static_friction) + " (got " +
                          number(kinetic_friction) + ")"));
}

RopePhysics::RopePhysics(const Eigen::MatrixX3d& centreline, const Params& params) : params_(params) {
  std::string error;
  if (!params_.is_valid(&error)) throw std::invalid_argument("RopePhysics: invalid params: " + error);
  if (centreline.rows() < 2) throw std::invalid_argument("RopePhysics: the centreline needs at least 2 points");
  if (!centreline.allFinite()) throw std::invalid_argument("RopePhysics: the centreline has non-finite points");

  const Eigen::Index m = centreline.rows();
  std::vector<double> cum(static_cast<size_t>(m), 0.0);  // arc length at each polyline point
  for (Eigen::Index k = 1; k < m; ++k)
    cum[static_cast<size_t>(k)] = cum[static_cast<size_t>(k - 1)] + (centreline.row(k) - centreline.row(k - 1)).norm();
  const double total = cum.back();
  const double length = params_.length;
  if (total < length * (1.0 - 1e-9))
    throw std::invalid_argument("RopePhysics: the centreline is " + number(total) + " m long, shorter than length " +
                                number(length) + " m");

  const int p = params_.particles;
  rest_ = length / (p - 1);
  x_.resize(3, p);
  Eigen::Index seg = 0;  // polyline segment [seg, seg+1] holding s
  for (int k = 0; k < p; ++k) {
    const double s = std::min(k == p - 1 ? length : k * rest_, total);
    while (seg + 2 < m && cum[static_cast<size_t>(seg + 1)] < s) ++seg;
    const double a = cum[static_cast<size_t>(seg)];
    const double b = cum[static_cast<size_t>(seg + 1)];
    const double t = b > a ? std::clamp((s - a) / (b - a), 0.0, 1.0) : 0.0;
    x_.col(k) = ((1.0 - t) * centreline.row(seg) + t * centreline.row(seg + 1)).transpose();
  }
  if (params_.table) {
    const double floor = params_.table_height + params_.radius;
    for (int k = 0; k < p; ++k) x_(2, k) = std::max(x_(2, k), floor);
  }
  v_.setZero(3, p);
  prev_ = x_;

  const double segment_mass = params_.density * kPi * params_.radius * params_.radius * rest_;
  w_free_.setConstant(p, 1.0 / segment_mass);
  w_free_(0) = w_free_(p - 1) = 2.0 / segment_mass;
  w_ = w_free_;

  n_.setZero(3, p - 1);
  diag_.setZero(p - 1);
  off_.setZero(p - 1);
  rhs_.setZero(p - 1);
  cp_.setZero(p - 1);
  lambda_.setZero(p - 1);
  w_grasp_ = w_free_;
  factored_w_.setConstant(p, -1.0);
  bend_d_.setZero(p - 2);
  bend_inv_d_.setZero(p - 2);
  bend_l1_.setZero(p - 2);
  bend_l2_.setZero(p - 2);
  bend_y_.setZero(3, p - 2);
}

double RopePhysics::mass() const { return params_.density * kPi * params_.radius * params_.radius * params_.length; }

Eigen::Vector3d RopePhysics::point_at(double s) const {
  const double length = params_.length;
  if (!(s >= -1e-12 * length && s <= length * (1 + 1e-12)))
    throw std::invalid_argument("RopePhysics::point_at: s = " + number(s) + " is outside [0, length]");
  const int p = particle_count();
  const double u = std::clamp(s / rest_, 0.0, static_cast<double>(p - 1));
  const int i = std::min(static_cast<int>(std::floor(u)), p - 2);
  const double t = u - i;
  return (1.0 - t) * x_.col(i) + t * x_.col(i + 1);
}

Eigen::MatrixX3d RopePhysics::material_points(int n) const {
  if (n < 2) throw std::invalid_argument("RopePhysics::material_points: n must be >= 2");
  Eigen::MatrixX3d out(n, 3);
  for (int k = 0; k < n; ++k)
    out.row(k) = point_at(k == n - 1 ? params_.length : k * params_.length / (n - 1)).transpose();
  return out;
}

double RopePhysics::current_length() const {
  double sum = 0;
  for (Eigen::Index j = 0; j + 1 < x_.cols(); ++j) sum += (x_.col(j + 1) - x_.col(j)).norm();
  return sum;
}

double RopePhysics::max_segment_strain() const {
  double worst = 0;
  for (Eigen::Index j = 0; j + 1 < x_.cols(); ++j)
    worst = std::max(worst, std::fabs((x_.col(j + 1) - x_.col(j)).norm() / rest_ - 1.0));
  return worst;
}

const RopePhysics::Grasp& RopePhysics::find(int id) const {
  for (const Grasp& g : grasps_)
    if (g.id == id) return g;
  throw std::invalid_argument("RopePhysics: unknown grasp id " + std::to_string(id));
}

RopePhysics::Grasp& RopePhysics::find(int id) {
  return const_cast<Grasp&>(static_cast<const RopePhysics&>(*this).find(id));
}

int RopePhysics::grasp(double s, const Eigen::Vector3d& target) {
  const double length = params_.length;
  if (!(s >= -1e-12 * length && s <= length * (1 + 1e-12)))
    throw std::invalid_argument("RopePhysics::grasp: s = " + number(s) + " is outside [0, length]");
  if (!target.allFinite()) throw std::invalid_argument("RopePhysics::grasp: non-finite target");
  const int particle = std::clamp(static_cast<int>(std::floor(s / rest_ + 0.5)), 0, particle_count() - 1);
  for (const Grasp& g : grasps_)
    if (g.particle == particle)
      throw std::invalid_argument("RopePhysics::grasp: particle " + std::to_string(particle) +
                                  " is already held by grasp " + std::to_string(g.id));
  grasps_.push_back(Grasp{next_id_, particle, x_.col(particle), target});
  return next_id_++;
}

void RopePhysics::move_grasp(int id, const Eigen::Vector3d& target) {
  if (!target.allFinite()) throw std::invalid_argument("RopePhysics::move_grasp: non-finite target");
  find(id).to = target;
}

void RopePhysics::release(int id) {
  const Grasp& g = find(id);
  grasps_.erase(grasps_.begin() + (&g - grasps_.data()));
}

void RopePhysics::release_all() { grasps_.clear(); }

bool RopePhysics::has_grasp(int id) const {
  return std::any_of(grasps_.begin(), grasps_.end(), [id](const Grasp& g) { return g.id == id; });
}

double RopePhysics::grasp_arc_length(int id) const {
  const int particle = find(id).particle;
  return particle == particle_count() - 1 ? params_.length : particle * rest_;
}

int RopePhysics::grasp_particle(int id) const { return find(id).particle; }

void RopePhysics::step(double dt) {
  check_dt(dt);
  const int n = params_.substeps;
  const double h = dt / n;
  const double decay = std::exp(-params_.damping * h);
  w_grasp_ = w_free_;
  kinematic_.clear();
  for (const Grasp& g : grasps_) {
    w_grasp_(g.particle) = 0.0;
    kinematic_.push_back(g.particle);
  }
  std::sort(kinematic_.begin(), kinematic_.end());
  for (int k = 1; k <= n; ++k) substep(h, static_cast<double>(k) / n, decay);
  for (Grasp& g : grasps_) g.from = g.to;
  time_ += dt;
}

double RopePhysics::settle(int frames, double dt) {
  if (!grasps_.empty()) throw std::logic_error("RopePhysics::settle: release all grasps first");
  if (frames < 0) throw std::invalid_argument("RopePhysics::settle: frames must be >= 0");
  check_dt(dt);
  for (int f = 0; f < frames; ++f) step(dt);
  return std::sqrt(v_.colwise().squaredNorm().maxCoeff());
}

void RopePhysics::substep(double h, double frac, double decay) {
  prev_ = x_;
  const int p = particle_count();
  for (int i = 0; i < p; ++i) {
    if (w_grasp_(i) == 0.0) continue;
    v_.col(i) *= decay;
    v_(2, i) -= h * params_.gravity;
    x_.col(i) += h * v_.col(i);
  }
  for (const Grasp& g : grasps_) x_.col(g.particle) = g.from + frac * (g.to - g.from);
  // Taut runs: between two consecutive grasped particles a < b at least as far apart as the rope between
  // them, (b-a)*l, no inextensible shape exists; the run is laid straight and evenly spaced between the
  // hands and is kinematic in this substep (it stretches uniformly instead of ringing).
  w_ = w_grasp_;
  bool taut = false;
  for (size_t k = 1; k < kinematic_.size(); ++k) {
    const int a = kinematic_[k - 1], b = kinematic_[k];
    if (b - a < 2 || (x_.col(b) - x_.col(a)).norm() < (b - a) * rest_) continue;
    taut = true;
    for (int i = a + 1; i < b; ++i) {
      x_.col(i) = x_.col(a) + (static_cast<double>(i - a) / (b - a)) * (x_.col(b) - x_.col(a));
      w_(i) = 0.0;
    }
  }
  if (taut) ++taut_substeps_;
  if (params_.bending_stiffness > 0) {
    if (h != factored_h_ || (w_.array() != factored_w_.array()).any()) {
      factor_bending(h);
      factored_h_ = h;
      factored_w_ = w_;
    }
    solve_bending();
  }
  solve_stretch(h);
  if (params_.table) solve_table();
  v_ = (x_ - prev_) / h;
}

void RopePhysics::factor_bending(double h) {
  // Constraints C_c = (x_{c-1} - 2 x_c + x_{c+1}) / l, c = 1..P-2 (row c-1), the same for each axis, with
  // constant gradients (1, -2, 1)/l: B = G W G^T + alpha~ I is pentadiagonal and depends only on w_ and h.
  // LDL^T: B = L D L^T with unit lower L of bandwidth 2 (l1_(r) = L(r, r-1), l2_(r) = L(r, r-2)).
  const int m = particle_count() - 2;
  const double k = 1.0 / (rest_ * rest_);
  const double alpha = rest_ / params_.bending_stiffness / (h * h);  // alpha~ = (l/EI)/h^2
  for (int r = 0; r < m; ++r) {
    const int c = r + 1;  // centre particle
    const double b0 = (w_(c - 1) + 4.0 * w_(c) + w_(c + 1)) * k + alpha;
    const double b1 = -2.0 * (w_(c) + w_(c + 1)) * k;  // B(r, r+1)
    const double b2 = w_(c + 1) * k;  // B(r, r+2)
    double d = b0;
    if (r >= 1) d -= bend_l1_(r) * bend_l1_(r) * bend_d_(r - 1);
    if (r >= 2) d -= bend_l2_(r) * bend_l2_(r) * bend_d_(r - 2);
    bend_d_(r) = d;
    bend_inv_d_(r) = 1.0 / d;
    if (r + 1 < m) bend_l1_(r + 1) = (b1 - (r >= 1 ? bend_l2_(r + 1) * bend_l1_(r) * bend_d_(r - 1) : 0.0)) / d;
    if (r + 2 < m) bend_l2_(r + 2) = b2 / d;
  }
}

void RopePhysics::solve_bending() {
  // One XPBD iteration (lambda = 0 at the start of the substep) of all bending constraints at once:
  // B lambda = -C, solved exactly; dx_i = w_i/l (lambda_{i-1} - 2 lambda_i + lambda_{i+1}) by centre index.
  const int m = particle_count() - 2;
  const double inv_l = 1.0 / rest_;
  for (int r = 0; r < m; ++r) {
    Eigen::Vector3d y = -(x_.col(r) - 2.0 * x_.col(r + 1) + x_.col(r + 2)) * inv_l;
    if (r >= 1) y -= bend_l1_(r) * bend_y_.col(r - 1);
    if (r >= 2) y -= bend_l2_(r) * bend_y_.col(r - 2);
    bend_y_.col(r) = y;
  }
  for (int r = m - 1; r >= 0; --r) {
    Eigen::Vector3d z = bend_y_.col(r) * bend_inv_d_(r);
    if (r + 1 < m) z -= bend_l1_(r + 1) * bend_y_.col(r + 1);
    if (r + 2 < m) z -= bend_l2_(r + 2) * bend_y_.col(r + 2);
    bend_y_.col(r) = z;  // now lambda of row r
  }
  const int p = particle_count();
  for (int i = 0; i < p; ++i) {
    if (w_(i) == 0.0) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();  // rows of the constraints centred at i-1, i, i+1
    if (i - 2 >= 0 && i - 2 < m) sum += bend_y_.col(i - 2);
    if (i - 1 >= 0 && i - 1 < m) sum -= 2.0 * bend_y_.col(i - 1);
    if (i < m) sum += bend_y_.col(i);
    x_.col(i) += (w_(i) * inv_l) * sum;
  }
}

void RopePhysics::solve_stretch(double h) {
  const int s = particle_count() - 1;
  // alpha~ = (l/EA)/h^2, with 1/EA at least kMinAxialCompliance, which keeps lambda finite in a
  // (nearly) inconsistent system such as a rope pulled taut between two hands.
  const double alpha = std::max(params_.axial_compliance, kMinAxialCompliance) * rest_ / (h * h);
  for (int j = 0; j < s; ++j) {
    const Eigen::Vector3d d = x_.col(j + 1) - x_.col(j);
    const double len = d.norm();
    n_.col(j) = len > 1e-12 * rest_ ? Eigen::Vector3d(d * (1.0 / len)) : Eigen::Vector3d::UnitX();
    rhs_(j) = -(len - rest_);
    diag_(j) = w_(j) + w_(j + 1) + alpha;
  }
  for (int j = 0; j + 1 < s; ++j) off_(j) = -w_(j + 1) * n_.col(j).dot(n_.col(j + 1));
  off_(s - 1) = 0;
  for (int j = 0; j < s; ++j)
    if (!(diag_(j) > 0)) {  // defensive (alpha~ > 0): an empty row keeps lambda = 0
      diag_(j) = 1;
      rhs_(j) = 0;
    }
  // Thomas algorithm for the symmetric positive (semi)definite tridiagonal system.
  for (int j = 0; j < s; ++j) {
    const double lower = j > 0 ? off_(j - 1) : 0.0;
    const double m = diag_(j) - (j > 0 ? lower * cp_(j - 1) : 0.0);
    if (!(m > 0)) {
      cp_(j) = 0;
      lambda_(j) = 0;
      continue;
    }
    const double inv_m = 1.0 / m;
    cp_(j) = off_(j) * inv_m;
    lambda_(j) = (rhs_(j) - (j > 0 ? lower * lambda_(j - 1) : 0.0)) * inv_m;
  }
  for (int j = s - 2; j >= 0; --j) lambda_(j) -= cp_(j) * lambda_(j + 1);
  // dx_i = w_i (lambda_{i-1} n_{i-1} - lambda_i n_i).
  for (int i = 0; i <= s; ++i) {
    if (w_(i) == 0.0) continue;
    Eigen::Vector3d dx = Eigen::Vector3d::Zero();
    if (i > 0) dx += lambda_(i - 1) * n_.col(i - 1);
    if (i < s) dx -= lambda_(i) * n_.col(i);
    x_.col(i) += w_(i) * dx;
  }
}

Eigen::Vector2d friction_displacement(const Eigen::Vector2d& tangential, double normal_correction, double mu_s,
                                      double mu_k) {
  const double t = tangential.norm();
  if (t < mu_s * normal_correction) return Eigen::Vector2d::Zero();  // static: stick
  if (!(t > 0)) return tangential;
  return (1.0 - std::min(1.0, mu_k * normal_correction / t)) * tangential;  // kinetic: shorten by mu_k * d
}

void RopePhysics::solve_table() {
  const double floor = params_.table_height + params_.radius;
  const double mu_s = params_.static_friction, mu_k = params_.kinetic_friction;
  const int p = particle_count();
  for (int i = 0; i < p; ++i) {
    if (w_(i) == 0.0 || x_(2, i) >= floor) continue;
    const double d = floor - x_(2, i);  // normal correction
    x_(2, i) = floor;
    const Eigen::Vector2d kept = friction_displacement(x_.col(i).head<2>() - prev_.col(i).head<2>(), d, mu_s, mu_k);
    x_.col(i).head<2>() = prev_.col(i).head<2>() + kept;
  }
}

}  // namespace ropetrack::synthetic::detail
