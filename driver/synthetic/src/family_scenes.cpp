// Scene families drawn at random (family_scenes.hpp): per seed, a rope (shape, length, radius,
// colour), a look (lighting, depth noise), and a choreography of the family (hands, paths, speeds,
// props), simulated by the physics scenes' staging (physics_staging.hpp) and checked; a draw that
// fails a check is drawn again from the same generator.
//
// World frame as in scripts.cpp: table z = 0, x to the camera's right, y away from it; the
// camera at (0, -0.6, 0.88) m sees the table from y = -0.41 m (near edge, 1 m wide) to y = 0.99 m
// (far edge, 2 m wide). Times t in seconds after the background frames.
#include "family_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <utility>

#include "physics_staging.hpp"
#include "props.hpp"
#include "ropetrack/formats/printf.hpp"

namespace ropetrack::synthetic::detail {
using ropetrack::formats::printf_string;

namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

constexpr int kMaxAttempts = 60;  // draws of one scene before giving up
constexpr int kMinScriptFrames = 140;  // 150 frames with the 10 background frames
constexpr int kMaxScriptFrames = 240;  // 250
constexpr double kMaxRopeSpeed = 3.0;  // m/s: a faster particle is a simulation artefact (redrawn)
constexpr double kInViewShare = 0.95;  // of the frames with all of the rope in the image
constexpr double kViewMargin = 10.0;  // px kept free around the rope for the in-view check
constexpr double kApart = 0.12;  // m along the rope: pieces this far apart must not touch
constexpr double kStartClearance = 0.03;  // m between such pieces in the starting shape (plan view)
constexpr int kClearFrames = 10;  // the first frames show all of the rope, nothing over it

// ---------------------------------------------------------------------------------------------
// Draws: std::mt19937_64 (fully specified by the standard) and our own transforms of its output
// (std::uniform_real_distribution and std::normal_distribution differ between libraries).

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  /// Each coordinate uniform in [lo, hi), drawn in order x, y (, z).
  Vec2 uniform(const Vec2& lo, const Vec2& hi) {
    const double x = uniform(lo.x(), hi.x());
    return {x, uniform(lo.y(), hi.y())};
  }
  Vec3 uniform(const Vec3& lo, const Vec3& hi) {
    const Vec2 xy = uniform(Vec2(lo.head<2>()), Vec2(hi.head<2>()));
    return {xy.x(), xy.y(), uniform(lo.z(), hi.z())};
  }
  double sign() { return chance(0.5) ? 1.0 : -1.0; }
  /// Standard normal (Box-Muller).
  double normal() {
    const double u = 1.0 - uniform();  // (0, 1]
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * uniform());
  }
  template <class T>
  const T& pick(const std::vector<T>& options) {
    return options[std::min(options.size() - 1, static_cast<size_t>(uniform() * static_cast<double>(options.size())))];
  }

 private:
  std::mt19937_64 engine_;
};

uint64_t family_seed(const std::string& family, unsigned seed) {
  uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a of the family's name, then the seed mixed in
  for (const char ch : family) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ull;
  uint64_t state = h ^ (static_cast<uint64_t>(seed) * 0x9E3779B97F4A7C15ull);
  return splitmix64(state);
}

double round_to(double v, double step) { return std::round(v / step) * step; }

Vec2 direction(double heading) { return {std::cos(heading), std::sin(heading)}; }
Vec2 normal_of(double heading) { return {-std::sin(heading), std::cos(heading)}; }

/// Unit vector of an arm seen from the hand: azimuth in the table plane, elevation above it.
Vec3 arm_direction(double azimuth, double elevation) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

/// An arm at `azimuth` turned by up to ±spread, at an elevation in [lo, hi) rad.
Vec3 draw_arm_direction(Rng& rng, double azimuth, double spread, double lo, double hi) {
  const double a = azimuth + rng.uniform(-spread, spread);
  return arm_direction(a, rng.uniform(lo, hi));
}

// ---------------------------------------------------------------------------------------------
// What the camera sees, as the renderer decides it (the draws use the 640 x 480 camera whatever
// size is asked for, so that a seed is the same scene at every size).

struct Viewer {
  Eigen::Isometry3d world_to_camera;
  CameraIntrinsics k;
  Vec3 eye;
  explicit Viewer(const CameraPlacement& c)
      : world_to_camera(look_at(c).inverse()), k(scene_intrinsics(640, 480)), eye(c.eye) {}
  bool sees(const Vec3& p, double margin) const { return in_image(k, world_to_camera * p, margin); }
  bool sees_all(const Eigen::Matrix3Xd& x, double margin) const {
    for (Eigen::Index i = 0; i < x.cols(); ++i)
      if (!sees(x.col(i), margin)) return false;
    return true;
  }
  bool sees_any(const Box& box) const {  // a 5 x 5 x 2 grid over the box
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        for (int l = 0; l < 2; ++l) {
          const Vec3 local((i / 2.0 - 1.0) * box.half.x(), (j / 2.0 - 1.0) * box.half.y(),
                           (2.0 * l - 1.0) * box.half.z());
          if (sees(box.centre + box.axes * local, 0.0)) return true;
        }
    return false;
  }
  // Does the box block the segment from the eye to p (the truth's node_occluded test)?
  bool blocked(const Box& box, const Vec3& p) const {
    const Vec3 o = box.axes.transpose() * (eye - box.centre);
    const Vec3 d = box.axes.transpose() * (p - eye);
    double t_enter, t_exit;
    int axis;
    return ray_slab(o, d, box.half, t_enter, t_exit, axis) && t_enter < 1.0 - 1e-9 && t_exit > 0.0;
  }
  // Share of the rope's centreline hidden by the world's boxes (241 material samples).
  double hidden(const Eigen::Matrix3Xd& particles, const std::vector<Box>& boxes) const {
    if (boxes.empty()) return 0.0;
    const std::vector<Vec3> samples = sample_material_centreline(particles, 240);
    int count = 0;
    for (const Vec3& p : samples)
      count += std::any_of(boxes.begin(), boxes.end(), [&](const Box& b) { return blocked(b, p); }) ? 1 : 0;
    return static_cast<double>(count) / static_cast<double>(samples.size());
  }
};

// ---------------------------------------------------------------------------------------------
// Geometry checks of a rope (particles, one per column).

double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a < 1e-18 && e < 1e-18) return r.norm();
  if (a < 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e < 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

/// Smallest distance between two segments of the rope at least `gap` segments apart; `planar`:
/// in the table plane (z ignored).
double closest_apart(Eigen::Matrix3Xd x, int gap, bool planar) {
  if (planar) x.row(2).setZero();
  const Eigen::Index m = x.cols() - 1;
  double best = 1e9;
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = i + gap; j < m; ++j) {
      // Segments are at most a few centimetres long: skip pairs that cannot be the closest.
      if ((x.col(i) - x.col(j)).norm() > best + 0.1) continue;
      best = std::min(best, segment_distance(x.col(i), x.col(i + 1), x.col(j), x.col(j + 1)));
    }
  return best;
}

// ---------------------------------------------------------------------------------------------
// The rope: its shape (a curvature function of arc length) and where it lies.

struct Shape {
  std::string kind;
  std::function<double(double)> curvature;
};

/// One of `kinds` (straight, arc, u, s, loop; "gentle": an arc of at most 70 degrees), drawn.
Shape draw_shape(Rng& rng, double L, const std::vector<std::string>& kinds) {
  Shape shape;
  shape.kind = rng.pick(kinds);
  const double side = rng.sign();
  // A wave on top of every shape: up to 0.5 1/m, one to three periods along the rope.
  const double wave = rng.uniform(0.0, 0.5), periods = std::floor(rng.uniform(1.0, 4.0)),
               phase = rng.uniform(0.0, 2 * M_PI);
  const auto wavy = [=](double s) { return wave * std::sin(2.0 * M_PI * periods * s / L + phase); };
  if (shape.kind == "straight") {
    shape.curvature = wavy;
  } else if (shape.kind == "arc" || shape.kind == "gentle") {
    const double turn = shape.kind == "arc" ? rng.uniform(0.8, 2.8) : rng.uniform(0.2, 1.2);  // rad in all
    shape.kind = "arc";
    shape.curvature = [=](double s) { return side * turn / L + 0.5 * wavy(s); };
  } else if (shape.kind == "u") {
    const double turn = rng.uniform(2.7, 3.4), at = rng.uniform(0.4, 0.6) * L, width = rng.uniform(0.05, 0.12);
    shape.curvature = [=](double s) {
      const double x = (s - at) / width;
      return side * turn * std::exp(-0.5 * x * x) / (width * std::sqrt(2.0 * M_PI)) + 0.3 * wavy(s);
    };
  } else if (shape.kind == "s") {
    const double swing = rng.uniform(1.0, 2.4), shift = rng.uniform(-0.4, 0.4);  // largest heading change, rad
    const double amplitude = swing * M_PI / L;
    shape.curvature = [=](double s) { return side * amplitude * std::sin(2.0 * M_PI * s / L + shift); };
  } else {  // "loop": an open loop, 220-290 degrees, its curvature rising or falling along it
    const double turn = rng.uniform(3.8, 5.0), taper = rng.uniform(-0.6, 0.6);
    shape.curvature = [=](double s) { return side * turn / L * (1.0 + taper * (2.0 * s / L - 1.0)); };
  }
  return shape;
}

Eigen::Matrix3Xd to_columns(const std::vector<Vec3>& points) {
  Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = points[i];
  return x;
}

// ---------------------------------------------------------------------------------------------
// A draft: one draw of a family's scene before it is simulated and checked.

struct Draft {
  explicit Draft(Staged staged, std::string kind) : st(std::move(staged)), shape(std::move(kind)) {}
  Staged st;
  std::string shape;
  std::string what;  ///< what happens, for the description
  int hands = 0;
  double end = 0;  ///< s: the last motion ends (the scene then rests a while)
  double max_hidden = 0.6;  ///< a draw hiding more of the rope in a frame is drawn again
  std::vector<std::pair<std::string, double>> values;
  /// The family's own check of the simulated scene (may add measures to `values`); false: redraw.
  /// A check may redraw what does not move the rope (grasp_occluded's arm) and set `rerun`.
  std::function<bool(const PhysicsScene&, const Viewer&, Draft&)> check;
  bool rerun = false;
};

/// What a family draws against: the rope's context (length, radius), the camera, the rope's colour.
struct Env {
  Ctx c;
  Viewer view;
  Albedo rope_colour;
};

struct Layout {
  Vec2 centre_lo{-0.12, -0.05}, centre_hi{0.12, 0.25};  ///< where the shape's bounding-box centre goes
  double heading_lo = 0, heading_hi = 2 * M_PI;  ///< tangent at the middle of the rope
};

/// Thrown by a family's draw that cannot go on with what was drawn before (e.g. no shape of the
/// drawn length fits): the whole scene is drawn again.
struct Redraw {};

/// Draws a shape and lays it on the table within the view, not crossing or touching itself, and
/// settles it. Throws Redraw when no shape fits in 200 draws (not seen for these ranges).
Draft lay_rope(Rng& rng, const Env& e, const std::vector<std::string>& kinds, const Layout& layout = {}) {
  const Ctx& c = e.c;
  const Viewer& view = e.view;
  const double L = c.length();
  for (int attempt = 0; attempt < 200; ++attempt) {
    const Shape shape = draw_shape(rng, L, kinds);
    RopeSpec spec;
    spec.curvature = shape.curvature;
    spec.mid_heading = rng.uniform(layout.heading_lo, layout.heading_hi);
    const Vec2 centre = rng.uniform(layout.centre_lo, layout.centre_hi);
    Eigen::Matrix3Xd x = to_columns(integrate_centreline(spec, L, c.radius(), 160));
    const Vec2 lo = x.topRows<2>().rowwise().minCoeff(), hi = x.topRows<2>().rowwise().maxCoeff();
    spec.mid = centre - 0.5 * (lo + hi);
    x.topRows<2>().colwise() += spec.mid;
    const int gap = static_cast<int>(std::ceil(kApart / (L / 160)));
    if (!view.sees_all(x, 2 * kViewMargin) || closest_apart(x, gap, true) < kStartClearance) continue;
    return Draft(stage(c, spec, "", 0), shape.kind);
  }
  throw Redraw{};
}

/// Azimuth of an arm reaching in from outside the rope: from the rope's centre through `at`,
/// turned by up to ±0.8 rad.
double outward_azimuth(Rng& rng, const RopePhysics& rope, const Vec3& at) {
  const Vec3 centre = rope.positions().rowwise().mean();
  const Vec2 out = (at - centre).head<2>();
  const double base = out.norm() > 1e-6 ? std::atan2(out.y(), out.x()) : rng.uniform(0.0, 2 * M_PI);
  return base + rng.uniform(-0.8, 0.8);
}

/// A hand gripping the point at arc length s from above, its arm reaching in from outside.
Hand gripping_hand(Rng& rng, const RopePhysics& rope, double s, double t_grasp) {
  Hand hand;
  hand.s = s;
  hand.t_grasp = t_grasp;
  hand.approach = rng.uniform(0.6, std::min(1.0, t_grasp - 0.1));
  hand.leave = rng.uniform(0.6, 1.0);
  hand.arm = draw_arm_direction(rng, outward_azimuth(rng, rope, rope.point_at(s)), 0.0, 0.8, 1.2);
  hand.yaw = rng.uniform(0.0, M_PI);
  return hand;
}

/// Adds one of the hands that act one after another; returns when the next one takes the rope
/// (0.3-0.8 s after this one lets go).
double add_in_turn(Draft& d, Hand hand, Rng& rng) {
  d.end = hand.t_release + hand.leave;
  const double next = hand.t_release + rng.uniform(0.3, 0.8);
  d.st.hands.push_back(std::move(hand));
  return next;
}

std::string numbered(const char* key, int h) { return key + std::string("_") + std::to_string(h + 1); }

/// Heading pointing away from the rope at an end (s = 0: against the rope's direction).
double outward_heading(const RopePhysics& rope, bool first_end) {
  const int i = first_end ? 0 : rope.particle_count() - 1;
  return rope_heading(rope, i) + (first_end ? M_PI : 0.0);
}

const std::vector<std::string> kAllShapes = {"straight", "arc", "u", "s", "loop"};

// ---------------------------------------------------------------------------------------------
// The families.

/// An end grasped, slightly lifted and dragged along a curve at 0.05-0.6 m/s.
Draft family_drag(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  Draft d = lay_rope(rng, e, kAllShapes);
  const RopePhysics& rope = d.st.rope;
  const bool first = rng.chance(0.5);
  Hand hand = gripping_hand(rng, rope, first ? 0.0 : c.length(), rng.uniform(0.8, 1.4));
  const double heading = outward_heading(rope, first) + rng.uniform(-1.0, 1.0);
  const double kappa = std::clamp(1.2 * rng.normal(), -3.0, 3.0);
  const double speed = rng.uniform(0.05, 0.6), lift = rng.uniform(0.005, 0.03), ramp = rng.uniform(0.3, 0.6);
  const double t_grasp = hand.t_grasp, t_up = t_grasp + 0.35;
  const double distance = std::min(rng.uniform(0.2, 0.8), speed * (6.0 - t_up - ramp));
  const Cruise drag{t_up, distance, speed, ramp};
  const double lower = drag.end();
  hand.t_release = lower + 0.35;
  hand.yaw = heading;
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = arc(p0.head<2>(), heading, kappa, drag.at(t));
    return Vec3(xy.x(), xy.y(), p0.z() + lift * bump(t, t_grasp, t_up, lower, lower + 0.3));
  };
  d.st.hands.push_back(hand);
  d.hands = 1;
  d.end = hand.t_release + hand.leave;
  d.values = {{"speed", speed}, {"distance", distance}, {"drag_lift", lift}, {"path_curvature", kappa}};
  d.what = printf_string("an end dragged %.2f m at %.2f m/s along a curve (%.1f 1/m), %.1f cm off the table", distance,
                         speed, kappa, 100 * lift);
  return d;
}

/// An end (then, with a second hand, the other end) pulled fast: a smooth step, peak up to 1 m/s.
Draft family_pull(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  Draft d = lay_rope(rng, e, kAllShapes);
  const RopePhysics& rope = d.st.rope;
  const bool first = rng.chance(0.5);
  d.hands = rng.chance(0.35) ? 2 : 1;
  double t_grasp = rng.uniform(0.8, 1.3), previous = 0, peak_max = 0;
  for (int h = 0; h < d.hands; ++h) {
    const bool end = h == 0 ? first : !first;
    Hand hand = gripping_hand(rng, rope, end ? 0.0 : c.length(), t_grasp);
    // The second pull goes back roughly the way the first came: the rope lies along it by then.
    const double heading = (h == 0 ? outward_heading(rope, end) : previous + M_PI) + rng.uniform(-1.0, 1.0);
    const double distance = rng.uniform(0.15, 0.6);
    const double duration = std::max(0.4, 1.875 * distance / rng.uniform(0.4, 1.0));  // peak of the quintic: 15/8
    const double peak = 1.875 * distance / duration, lift = rng.uniform(0.0, 0.02);
    const double t1 = t_grasp + 0.3, t2 = t1 + duration, t3 = t2 + rng.uniform(0.2, 0.5);
    hand.t_release = t3 + 0.3;
    hand.yaw = heading;
    const Vec2 dir = direction(heading);
    hand.path = [=](double t, const Vec3& p0) {
      const Vec2 xy = p0.head<2>() + distance * smooth_step(t1, t2, t) * dir;
      return Vec3(xy.x(), xy.y(), p0.z() + lift * bump(t, t1 - 0.3, t1, t3, t3 + 0.3));
    };
    t_grasp = add_in_turn(d, hand, rng);
    d.values.push_back({numbered("pull_distance", h), distance});
    d.values.push_back({numbered("pull_peak_speed", h), peak});
    d.what +=
        printf_string("%san end pulled %.2f m in %.2f s (peak %.2f m/s)", h ? ", then " : "", distance, duration, peak);
    peak_max = std::max(peak_max, peak);
    previous = heading;
  }
  d.values.push_back({"peak_speed", peak_max});
  return d;
}

/// A point (or two, one per hand) lifted up to 0.4 m, carried, laid down.
Draft family_lift(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  Layout layout;
  layout.centre_lo = {-0.12, -0.1};
  layout.centre_hi = {0.12, 0.15};
  Draft d = lay_rope(rng, e, kAllShapes, layout);
  const RopePhysics& rope = d.st.rope;
  const double L = c.length();
  d.hands = rng.chance(0.35) ? 2 : 1;
  std::vector<double> s = {rng.uniform(0.1, 0.9) * L};
  if (d.hands == 2) s = {rng.uniform(0.0, 0.3) * L, rng.uniform(0.7, 1.0) * L};
  const double height = rng.uniform(0.05, 0.4);
  const double t_grasp = rng.uniform(0.8, 1.3);
  const double t_up = t_grasp + std::max(rng.uniform(0.5, 1.2), 1.875 * height / 0.9);
  const double azimuth = rng.uniform(0.0, 2 * M_PI), speed = rng.uniform(0.1, 0.5), ramp = rng.uniform(0.3, 0.5);
  const double distance = std::min(rng.uniform(0.05, 0.4), speed * 2.5);
  const Cruise carry{t_up, distance, speed, ramp};
  const double t_down = carry.end() + std::max(rng.uniform(0.6, 1.2), 1.875 * height / 0.9);
  const Vec2 dir = direction(azimuth);
  // Two hands come closer while lifting (the rope between them hangs, never taut), and spread
  // again while laying it down, moving it sideways so that it lands as a curve, not on itself.
  Vec2 gather = Vec2::Zero(), sideways = Vec2::Zero();
  if (d.hands == 2) {
    const Vec3 a = rope.point_at(s[0]), b = rope.point_at(s[1]);
    const double chord = (b - a).head<2>().norm(), along = s[1] - s[0];
    const double apart = std::min(chord, rng.uniform(0.45, 0.75) * along);
    gather = 0.5 * (chord - apart) * (b - a).head<2>().normalized();
    const double shift = rng.sign();
    sideways = shift * rng.uniform(0.05, 0.15) * normal_of(std::atan2(b.y() - a.y(), b.x() - a.x()));
    d.values.push_back({"hands_apart", apart});
  }
  for (int h = 0; h < d.hands; ++h) {
    Hand hand = gripping_hand(rng, rope, s[static_cast<size_t>(h)], t_grasp);
    hand.t_release = t_down + 0.2;
    const Vec2 in = h == 0 ? gather : Vec2(-gather);
    hand.path = [=](double t, const Vec3& p0) {
      const double up = smooth_step(t_grasp, t_up, t), down = smooth_step(carry.end(), t_down, t);
      const Vec2 xy = p0.head<2>() + carry.at(t) * dir + (up - down) * in + down * sideways;
      return Vec3(xy.x(), xy.y(), p0.z() + height * (up - down));
    };
    d.st.hands.push_back(hand);
    d.end = std::max(d.end, hand.t_release + hand.leave);
  }
  d.values.push_back({"height", height});
  d.values.push_back({"carry_distance", distance});
  d.values.push_back({"carry_speed", speed});
  d.what = printf_string("%s lifted %.2f m, carried %.2f m at %.2f m/s, laid down",
                         d.hands == 2 ? "two points" : "a point", height, distance, speed);
  return d;
}

/// Two hands fold the rope: both ends swung forward on arcs into a U, or one end held while the
/// other is carried over beside it.
Draft family_fold(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  Draft d = lay_rope(rng, e, {"straight", "gentle"});
  const RopePhysics& rope = d.st.rope;
  const double L = c.length();
  const double s0 = rng.uniform(0.0, 0.06) * L, s1 = L - rng.uniform(0.0, 0.06) * L;
  const Vec3 a = rope.point_at(s0), b = rope.point_at(s1);
  const Vec2 u = (b - a).head<2>().normalized(), mid = 0.5 * (a + b).head<2>();
  const Vec2 n = rng.sign() * Vec2(-u.y(), u.x());
  const double width = rng.uniform(0.1, 0.3), lift = rng.uniform(0.01, 0.03);
  const double t_grasp = rng.uniform(0.8, 1.3), t0 = t_grasp + 0.3, t1 = t0 + rng.uniform(2.5, 4.5);
  const bool one_sided = rng.chance(0.5);
  const double a_n = std::atan2(n.y(), n.x());
  d.hands = 2;
  for (int side = 0; side < 2; ++side) {
    Hand hand = gripping_hand(rng, rope, side == 0 ? s0 : s1, t_grasp);
    hand.t_release = t1 + 0.4;
    const Vec2 end = (side == 0 ? a : b).head<2>();
    if (one_sided && side == 0) {  // holds its end, a little lifted
      hand.path = [=](double t, const Vec3& p0) {
        return Vec3(p0.x(), p0.y(), p0.z() + lift * bump(t, t_grasp, t0, t1, t1 + 0.4));
      };
    } else if (one_sided) {
      // About the point beside the middle, half a turn, the radius shrinking so that the end comes
      // down beside the other with some slack (0.6 width back along the rope).
      const Vec2 pivot = mid + 0.5 * width * n;
      const Vec2 target = a.head<2>() + width * n + 0.6 * width * u;
      const double r0 = (end - pivot).norm(), r1 = (target - pivot).norm();
      const double phi0 = std::atan2(end.y() - pivot.y(), end.x() - pivot.x());
      // The way round over the n side: counter-clockwise when n is u turned left.
      double total = std::remainder(std::atan2(target.y() - pivot.y(), target.x() - pivot.x()) - phi0, 2 * M_PI);
      const bool left = u.x() * n.y() - u.y() * n.x() > 0;
      if (left && total < 0) total += 2 * M_PI;
      if (!left && total > 0) total -= 2 * M_PI;
      const double high = rng.uniform(0.03, 0.08);
      hand.path = [=](double t, const Vec3& p0) {
        const double f = smooth_step(t0, t1, t);
        const Vec2 xy = pivot + (r0 + (r1 - r0) * f) * direction(phi0 + total * f);
        return Vec3(xy.x(), xy.y(), p0.z() + high * bump(t, t_grasp, t0, t1, t1 + 0.4));
      };
    } else {
      // About a pivot width/2 from the middle towards this end, to point along n (phys_fold_u).
      const Vec2 pivot = mid + (side == 0 ? -0.5 : 0.5) * width * u;
      const double radius = (end - pivot).norm();
      const double phi0 = std::atan2(end.y() - pivot.y(), end.x() - pivot.x());
      const double turn = std::remainder(a_n - phi0, 2 * M_PI);
      hand.path = [=](double t, const Vec3& p0) {
        const Vec2 xy = pivot + radius * direction(phi0 + turn * smooth_step(t0, t1, t));
        return Vec3(xy.x(), xy.y(), p0.z() + lift * bump(t, t_grasp, t0, t1, t1 + 0.4));
      };
    }
    d.st.hands.push_back(hand);
    d.end = std::max(d.end, hand.t_release + hand.leave);
  }
  d.values = {{"fold_width", width}, {"fold_time", t1 - t0}, {"one_sided", one_sided ? 1.0 : 0.0}};
  d.what = printf_string("two hands fold it %s, %.0f cm apart, in %.1f s",
                         one_sided ? "in half (one end carried over)" : "into a U", 100 * width, t1 - t0);
  // Folded: the ends end up within reach of each other.
  d.check = [width](const PhysicsScene& ps, const Viewer&, Draft& self) {
    const Eigen::Matrix3Xd& x = ps.particles.back();
    const double ends = (x.col(0) - x.col(x.cols() - 1)).head<2>().norm();
    self.values.push_back({"ends_apart", ends});
    return ends <= width + 0.2;
  };
  return d;
}

/// A finger pushes the rope sideways (with a second hand, a second push elsewhere after it).
Draft family_push(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  Draft d = lay_rope(rng, e, kAllShapes);
  const RopePhysics& rope = d.st.rope;
  const double L = c.length();
  d.hands = rng.chance(0.3) ? 2 : 1;
  double t_grasp = rng.uniform(0.8, 1.3), s_first = -1, fastest = 0;
  for (int h = 0; h < d.hands; ++h) {
    double s = rng.uniform(0.2, 0.8) * L;
    for (int k = 0; k < 20 && s_first >= 0 && std::abs(s - s_first) < 0.25 * L; ++k) s = rng.uniform(0.2, 0.8) * L;
    s_first = s;
    const double heading = rope_heading(rope, particle_at(rope, s));
    double push_heading = heading + (rng.chance(0.5) ? 0.5 : -0.5) * M_PI;  // across the rope, to either side
    push_heading += rng.uniform(-0.4, 0.4);
    const double speed = rng.uniform(0.03, 0.3), ramp = rng.uniform(0.3, 0.5);
    const double distance = std::min(rng.uniform(0.05, 0.3), speed * (4.0 - ramp));
    Hand hand;
    hand.s = s;
    hand.push = true;
    hand.t_grasp = t_grasp;
    hand.approach = rng.uniform(0.6, std::min(1.0, t_grasp - 0.1));
    hand.leave = rng.uniform(0.6, 1.0);
    hand.push_dir = direction(push_heading);
    hand.arm = draw_arm_direction(rng, push_heading + M_PI, 0.6, 0.8, 1.15);
    const Cruise push{t_grasp, distance, speed, ramp};
    hand.t_release = push.end();
    const Vec2 dir = hand.push_dir;
    hand.path = [=](double t, const Vec3& p0) {
      const Vec2 xy = p0.head<2>() + push.at(t) * dir;
      return Vec3(xy.x(), xy.y(), p0.z());
    };
    t_grasp = add_in_turn(d, hand, rng);
    d.values.push_back({numbered("push_distance", h), distance});
    d.values.push_back({numbered("push_speed", h), speed});
    d.what += printf_string("%spushed %.2f m at %.2f m/s at %.0f %% of its length", h ? ", then " : "", distance, speed,
                            100 * s / L);
    fastest = std::max(fastest, speed);
  }
  d.values.push_back({"speed", fastest});
  return d;
}

/// A board hovering over the rope hides a drawn share of it (0-100 %) while a hand moves the rope
/// under it, then leaves.
Draft family_cover(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  const Viewer& view = e.view;
  Draft d = lay_rope(rng, e, kAllShapes);
  d.max_hidden = 1.0;
  const RopePhysics& rope = d.st.rope;
  const double cover = rng.uniform(0.0, 1.0);
  const double z_bottom = rng.uniform(0.12, 0.3), thickness = rng.uniform(0.015, 0.04);
  // The board slides in along -u from the right, the far side or the left (not from the camera).
  const double azimuth = rng.uniform(-M_PI / 6, 7 * M_PI / 6);
  const Vec2 u = direction(azimuth), v = normal_of(azimuth);
  // Where the camera's rays to the rope cross the board's underside, in the board's axes: the
  // board hides the points with a >= edge.
  const Eigen::Matrix3Xd& x = rope.positions();
  std::vector<double> a(static_cast<size_t>(x.cols())), b(a.size());
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const Vec3 p = x.col(i);
    const Vec3 q = view.eye + (p - view.eye) * (view.eye.z() - z_bottom) / (view.eye.z() - p.z());
    a[static_cast<size_t>(i)] = q.head<2>().dot(u);
    b[static_cast<size_t>(i)] = q.head<2>().dot(v);
  }
  std::vector<double> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  const double a_min = sorted.front(), a_max = sorted.back();
  double edge;
  if (cover < 0.02)
    edge = a_max + 0.03;
  else if (cover > 0.98)
    edge = a_min - 0.03;
  else
    edge = sorted[std::min(sorted.size() - 1, static_cast<size_t>((1.0 - cover) * static_cast<double>(sorted.size())))];
  const double far = std::max(a_max + 0.08, edge + 0.25);
  const double b_lo = *std::min_element(b.begin(), b.end()) - 0.06, b_hi = *std::max_element(b.begin(), b.end()) + 0.06;
  const Vec2 centre_xy = 0.5 * (edge + far) * u + 0.5 * (b_lo + b_hi) * v;
  const Albedo grey = rng.uniform(Vec3(110, 100, 90), Vec3(180, 150, 120));  // greys to blue-greys (BGR)
  Box board = make_box(Vec3(centre_xy.x(), centre_xy.y(), z_bottom + 0.5 * thickness),
                       Vec3(0.5 * (far - edge), 0.5 * (b_hi - b_lo), 0.5 * thickness), azimuth, grey);
  // Out of view before it comes in and after it leaves: the distance along u that takes it out.
  double away = 0.3;
  for (Box moved = board; away < 4.0; away += 0.1) {
    moved.centre = board.centre + away * Vec3(u.x(), u.y(), 0.0);
    if (!view.sees_any(moved)) break;
  }
  const double board_speed = rng.uniform(1.2, 2.5);  // peak, m/s
  const double t_in0 = rng.uniform(0.3, 0.8), t_in1 = t_in0 + std::max(0.8, 1.875 * away / board_speed);
  // The hand takes the rope, preferably a hidden part of it, as the board arrives, and moves it.
  std::vector<double> hidden_s;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] >= edge) hidden_s.push_back(static_cast<double>(i) * rope.segment_length());
  const double s = !hidden_s.empty() && rng.chance(0.7) ? rng.pick(hidden_s) : rng.uniform(0.0, c.length());
  Hand hand = gripping_hand(rng, rope, s, t_in1 - rng.uniform(0.0, 0.5));
  const double speed = rng.uniform(0.08, 0.25), distance = std::min(rng.uniform(0.05, 0.25), speed * 2.0);
  const double heading = rng.uniform(0.0, 2 * M_PI), lift = rng.uniform(0.005, 0.03), ramp = rng.uniform(0.3, 0.5);
  const double t_grasp = hand.t_grasp, t_move = t_grasp + 0.3;
  const Cruise move{t_move, distance, speed, ramp};
  hand.t_release = move.end() + 0.3;
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = p0.head<2>() + move.at(t) * direction(heading);
    return Vec3(xy.x(), xy.y(), p0.z() + lift * bump(t, t_grasp, t_move, move.end(), move.end() + 0.3));
  };
  d.st.hands.push_back(hand);
  d.hands = 1;
  const double t_out0 = hand.t_release - rng.uniform(0.0, 0.4);
  const double exit_sign = rng.chance(0.5) ? 1.0 : -1.0;  // back the way it came, or on over the rope
  double exit_away = away;
  if (exit_sign < 0)
    for (Box moved = board; exit_away < 6.0; exit_away += 0.1) {
      moved.centre = board.centre - exit_away * Vec3(u.x(), u.y(), 0.0);
      if (!view.sees_any(moved)) break;
    }
  const double t_out1 = t_out0 + std::max(0.8, 1.875 * exit_away / board_speed);
  const Vec3 axis(u.x(), u.y(), 0.0);
  d.st.props = [=](double t) {
    std::vector<Box> boxes;
    if (t < t_in0 || t > t_out1) return boxes;
    Box at = board;
    at.centre += away * (1.0 - smooth_step(t_in0, t_in1, t)) * axis +
                 exit_sign * exit_away * smooth_step(t_out0, t_out1, t) * axis;
    boxes.push_back(at);
    return boxes;
  };
  d.end = std::max(t_out1, hand.t_release + hand.leave) + 0.8;  // time to see the rope again
  d.values = {{"cover", cover},
              {"board_height", z_bottom},
              {"board_speed", board_speed},
              {"move_distance", distance},
              {"move_speed", speed}};
  d.what = printf_string("a board %.0f cm up hides %.0f %% of it while a hand moves it %.2f m at %.2f m/s, then leaves",
                         100 * z_bottom, 100 * cover, distance, speed);
  // The board hides about the drawn share when it is in place (the rope moves under it).
  d.check = [t_in1, t_out0, cover](const PhysicsScene& ps, const Viewer& view, Draft& self) {
    const WorldState w = ps.info.script(t_in1);
    const double hidden = view.hidden(w.centreline, w.boxes);
    self.values.push_back({"hidden_in_place", hidden});
    return t_out0 > t_in1 && std::abs(hidden - cover) < 0.15;
  };
  return d;
}

/// The middle grasped and moved with the hand and a forearm lying over the rope hiding 30-60 %.
Draft family_grasp_occluded(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  Layout layout;  // the rope's middle runs towards the camera, where the forearm comes from
  layout.heading_lo = 0.5 * M_PI - 0.9;
  layout.heading_hi = 0.5 * M_PI + 0.9;
  layout.centre_lo = {-0.12, 0.0};
  layout.centre_hi = {0.12, 0.3};
  Draft d = lay_rope(rng, e, {"straight", "gentle", "s"}, layout);
  d.max_hidden = 0.65;
  const RopePhysics& rope = d.st.rope;
  const double s = rng.uniform(0.35, 0.65) * c.length();
  Hand hand = gripping_hand(rng, rope, s, rng.uniform(0.8, 1.3));
  const double lift = rng.uniform(0.01, 0.06), speed = rng.uniform(0.05, 0.3), ramp = rng.uniform(0.3, 0.5);
  const double distance = std::min(rng.uniform(0.08, 0.3), speed * 2.0), heading = rng.uniform(0.0, 2 * M_PI);
  const double t_grasp = hand.t_grasp, t_move = t_grasp + 0.4;
  const Cruise move{t_move, distance, speed, ramp};
  const double t_release = std::max(move.end(), t_grasp + rng.uniform(2.5, 3.5)) + 0.4, t_lower = t_release - 0.4;
  hand.t_release = t_release;
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = p0.head<2>() + move.at(t) * direction(heading);
    return Vec3(xy.x(), xy.y(), p0.z() + lift * bump(t, t_grasp, t_move, t_lower, t_release));
  };
  // The forearm along the rope towards the camera, low: long and thick enough to hide 30-60 %
  // (drawn again in check() until it does).
  const double tangent = rope_heading(rope, particle_at(rope, s));
  const double towards_camera = std::sin(tangent) > 0 ? tangent + M_PI : tangent;
  const auto draw_arm = [towards_camera](Rng& r, Hand& h) {
    h.arm = draw_arm_direction(r, towards_camera, 0.5, 0.17, 0.6);
    h.forearm = r.uniform(0.45, 0.65);
    h.sleeve = r.uniform(0.035, 0.055);
  };
  draw_arm(rng, hand);
  d.st.hands.push_back(hand);
  d.hands = 1;
  d.end = hand.t_release + hand.leave;
  d.values = {{"move_distance", distance}, {"move_speed", speed}, {"grasp_lift", lift}};
  d.what = printf_string("the middle (%.0f %%) grasped, lifted %.1f cm and moved %.2f m at %.2f m/s under the forearm",
                         100 * s / c.length(), 100 * lift, distance, speed);
  // The hand and forearm hide 30-60 % (the median over the frames of the hold, and at most 65 %
  // in any): the arm is drawn again, on the simulated rope, until they do.
  auto arm_rng = std::make_shared<Rng>(static_cast<uint64_t>(rng.uniform() * 0x1.0p53));
  d.check = [arm_rng, draw_arm](const PhysicsScene& ps, const Viewer& view, Draft& self) {
    Hand& h = self.st.hands.front();
    const GraspRecord& g = ps.grasps.front();
    for (int attempt = 0; attempt < 40; ++attempt) {
      if (attempt > 0) draw_arm(*arm_rng, h);
      std::vector<double> shares;
      double most = 0;
      for (int j = g.grasp_frame; j <= g.release_frame; j += 2) {
        std::vector<Box> boxes;
        draw_hand(h, g.target[static_cast<size_t>(j - g.grasp_frame)], Vec3::Zero(), self.st.rope.params().radius,
                  boxes);
        shares.push_back(view.hidden(ps.particles[static_cast<size_t>(j)], boxes));
        most = std::max(most, shares.back());
      }
      std::nth_element(shares.begin(), shares.begin() + static_cast<long>(shares.size() / 2), shares.end());
      const double median = shares[shares.size() / 2];
      if (median >= 0.3 && median <= 0.6 && most <= self.max_hidden) {
        self.rerun = attempt > 0;
        self.values.push_back({"hidden_hold", median});
        self.values.push_back({"forearm_length", h.forearm});
        return true;
      }
    }
    return false;
  };
  return d;
}

/// The gap between a box standing on the table and the rope's surface, m (plan view).
double box_gap(const Box& box, const Eigen::Matrix3Xd& x, double radius) {
  double best = 1e9;
  const Eigen::Matrix2d to_box = box.axes.topLeftCorner<2, 2>().transpose();
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const Vec2 p = to_box * (x.col(i) - box.centre).head<2>();
    best = std::min(best, (p.cwiseAbs() - box.half.head<2>()).cwiseMax(0.0).norm());
  }
  return best - radius;
}

/// A box of the rope's colour put down 5-15 cm beside the rope and slid along it by a hand, while
/// another hand pushes or drags the rope a little.
Draft family_distractor(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  Draft d = lay_rope(rng, e, kAllShapes);
  const RopePhysics& rope = d.st.rope;
  const double L = c.length(), r = c.radius();
  // The box, aligned with the rope where it stands; the gap is to the rope's surface.
  const Vec3 half = rng.uniform(Vec3(0.02, 0.02, 0.015), Vec3(0.05, 0.05, 0.03));
  const double s_box = rng.uniform(0.15, 0.85) * L;
  const double tangent = rope_heading(rope, particle_at(rope, s_box));
  const Vec2 side = rng.sign() * normal_of(tangent);
  const double gap = rng.uniform(0.05, 0.15);
  const Vec2 spot = rope.point_at(s_box).head<2>() + (gap + r + half.y()) * side;
  const Box placed = make_box(Vec3(spot.x(), spot.y(), half.z()), half, tangent, e.rope_colour);
  const bool from_start = rng.chance(0.25);  // on the table from the first (background) frame
  const double t_down = from_start ? 0.0 : rng.uniform(0.8, 2.0);
  const double t_slide = (from_start ? 1.0 : t_down) + rng.uniform(0.3, 0.8);
  const double slide_speed = rng.uniform(0.05, 0.2), slide_ramp = rng.uniform(0.3, 0.5);
  const Cruise slide{t_slide, std::min(rng.uniform(0.05, 0.25), slide_speed * 2.0), slide_speed, slide_ramp};
  const Vec2 along = rng.sign() * direction(tangent);
  const Vec3 carry_arm = draw_arm_direction(rng, std::atan2(side.y(), side.x()), 0.6, 0.8, 1.2);
  const double t_in0 = from_start ? t_slide - 0.8 : t_down - rng.uniform(0.8, 1.2), t_out = slide.end() + 0.8;
  const auto box_at = [=](double t) {
    Box box = placed;
    const Vec2 xy = spot + slide.at(t) * along;
    box.centre = Vec3(xy.x(), xy.y(), half.z());
    if (!from_start && t < t_down) box.centre += 0.8 * (1.0 - smooth_step(t_in0, t_down, t)) * carry_arm;
    return box;
  };
  d.st.props = [=](double t) {
    std::vector<Box> boxes;
    if (!from_start && t < t_in0) return boxes;
    Box box = box_at(t);
    box.prop = from_start;
    boxes.push_back(box);
    if (t >= t_in0 && t <= t_out) {  // the hand holding it: in with it (or to it), out after the slide
      const double in = from_start ? 0.8 * (1.0 - smooth_step(t_in0, t_slide, t)) : 0.0;
      const double out = 0.8 * smooth_step(slide.end(), t_out, t);
      const Vec3 glove = box.centre + Vec3(0, 0, half.z() + kGloveHalf.z()) + (in + out) * carry_arm;
      boxes.push_back(make_box(glove, kGloveHalf, tangent, kGloveGrey));
      boxes.push_back(
          make_beam(glove + Vec3(0, 0, kGloveHalf.z()), carry_arm, kForearmLength, kForearmHalfSection, kSleeveBlue));
    }
    return boxes;
  };
  // The rope moves a little: pushed at a point or dragged by an end, by another hand.
  Hand hand;
  const double t_rope = rng.uniform(std::max(0.8, t_down - 0.5), t_slide + 1.0);
  const double speed = rng.uniform(0.03, 0.12), ramp = rng.uniform(0.3, 0.5);
  const double distance = std::min(rng.uniform(0.03, 0.15), speed * 2.0);
  const bool push = rng.chance(0.5);
  double heading;
  if (push) {
    hand.s = rng.uniform(0.2, 0.8) * L;
    hand.push = true;
    heading = rope_heading(rope, particle_at(rope, hand.s)) + (rng.chance(0.5) ? 0.5 : -0.5) * M_PI;
    hand.push_dir = direction(heading);
    hand.arm = draw_arm_direction(rng, heading + M_PI, 0.6, 0.8, 1.15);
    hand.t_grasp = t_rope;
    hand.approach = rng.uniform(0.6, std::min(1.0, t_rope - 0.1));
    hand.leave = rng.uniform(0.6, 1.0);
  } else {
    const bool first = rng.chance(0.5);
    hand = gripping_hand(rng, rope, first ? 0.0 : L, t_rope);
    heading = outward_heading(rope, first) + rng.uniform(-0.8, 0.8);
  }
  const Cruise move{t_rope, distance, speed, ramp};
  hand.t_release = move.end();
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = p0.head<2>() + move.at(t) * direction(heading);
    return Vec3(xy.x(), xy.y(), p0.z());
  };
  d.st.hands.push_back(hand);
  d.hands = 1;
  d.end = std::max(t_out, hand.t_release + hand.leave);
  d.values = {{"gap", gap},
              {"slide_distance", slide.distance},
              {"slide_speed", slide_speed},
              {"rope_move", distance},
              {"on_table_from_start", from_start ? 1.0 : 0.0}};
  d.what = printf_string("a box of the rope's colour %s %.0f cm beside it and slid %.2f m along it; the rope %s %.2f m",
                         from_start ? "stands" : "is put down", 100 * gap, slide.distance,
                         push ? "pushed" : "dragged by an end", distance);
  // 5-15 cm from the rope whenever it stands on the table (within half a centimetre).
  d.check = [box_at, from_start, t_down, r](const PhysicsScene& ps, const Viewer&, Draft& self) {
    double lo = 1e9, hi = 0;
    for (size_t j = 0; j < ps.particles.size(); ++j) {
      const double t = static_cast<double>(j) / 30.0;
      if (!from_start && t < t_down) continue;
      const double g = box_gap(box_at(t), ps.particles[j], r);
      lo = std::min(lo, g);
      hi = std::max(hi, g);
    }
    self.values.push_back({"gap_min", lo});
    self.values.push_back({"gap_max", hi});
    return lo >= 0.045 && hi <= 0.155;
  };
  return d;
}

/// A still rope; hands hover over it and arms sweep over it.
Draft family_still(Rng& rng, const Env& e) {
  const Ctx& c = e.c;
  const Viewer& view = e.view;
  Draft d = lay_rope(rng, e, kAllShapes);
  const RopePhysics& rope = d.st.rope;
  const double L = c.length(), r = c.radius();
  struct Hover {
    Hand hand;
    Vec3 over;
    double t_in, t_out, amplitude, period_x, period_y, phase;
  };
  std::vector<Hover> hovers(rng.chance(0.5) ? 2 : 1);
  double end = 0;
  for (Hover& h : hovers) {
    const double s = rng.uniform(0.1, 0.9) * L;
    h.hand = gripping_hand(rng, rope, s, rng.uniform(0.8, 3.0));
    h.over = rope.point_at(s) + Vec3(0, 0, rng.uniform(0.05, 0.2));
    h.t_in = h.hand.t_grasp;
    h.t_out = h.t_in + rng.uniform(1.0, 3.0);
    h.amplitude = rng.uniform(0.02, 0.08);
    h.period_x = rng.uniform(1.5, 3.0);
    h.period_y = rng.uniform(1.5, 3.0);
    h.phase = rng.uniform(0.0, 2 * M_PI);
    end = std::max(end, h.t_out + h.hand.leave);
  }
  struct Sweep {
    Vec3 rest;  // the hand end of the arm when it is over the rope
    Vec3 axis;  // hand → elbow
    Vec3 from;  // offset out of view it comes from (and goes back to)
    double length, half, t0, t1, t2, t3;
  };
  std::vector<Sweep> sweeps(rng.chance(0.4) ? 2 : 1);
  for (Sweep& w : sweeps) {
    const Vec3 over = rope.point_at(rng.uniform(0.1, 0.9) * L);
    const double pointing = rng.uniform(0.0, 2 * M_PI);
    w.axis = arm_direction(pointing, rng.uniform(0.08, 0.35));
    w.rest = Vec3(over.x(), over.y(), rng.uniform(0.08, 0.3));
    w.length = rng.uniform(0.5, 0.7);
    w.half = rng.uniform(0.035, 0.055);
    const double turn = rng.sign();
    const Vec2 across = direction(pointing + turn * (0.5 * M_PI + rng.uniform(-0.3, 0.3)));
    // From where the whole arm is out of view.
    double away = 0.3;
    for (; away < 4.0; away += 0.1) {
      const Box arm =
          make_beam(w.rest + away * Vec3(across.x(), across.y(), 0.0), w.axis, w.length, w.half, kSleeveBlue);
      if (!view.sees_any(arm)) break;
    }
    w.from = away * Vec3(across.x(), across.y(), 0.0);
    const double duration = std::max(rng.uniform(0.8, 1.5), 1.875 * away / 1.0);  // peak 1 m/s
    w.t0 = rng.uniform(0.5, 2.5);
    w.t1 = w.t0 + duration;
    w.t2 = w.t1 + rng.uniform(0.5, 2.0);
    w.t3 = w.t2 + duration;
    end = std::max(end, w.t3);
  }
  d.st.props = [hovers, sweeps, r](double t) {
    std::vector<Box> boxes;
    for (const Hover& h : hovers) {
      const Hand& hand = h.hand;
      if (t < h.t_in - hand.approach || t > h.t_out + hand.leave) continue;
      const double f = std::min(t, h.t_out) - h.t_in;
      const Vec3 wobble(h.amplitude * std::sin(2 * M_PI * f / h.period_x + h.phase),
                        h.amplitude * std::sin(2 * M_PI * f / h.period_y), 0.0);
      const double out =
          (1.0 - smooth_step(h.t_in - hand.approach, h.t_in, t)) + smooth_step(h.t_out, h.t_out + hand.leave, t);
      draw_hand(hand, h.over + (t > h.t_in ? wobble : Vec3::Zero()), hand.reach * out * hand.arm, r, boxes);
    }
    for (const Sweep& w : sweeps) {
      if (t < w.t0 || t > w.t3) continue;
      const double out = 1.0 - smooth_step(w.t0, w.t1, t) + smooth_step(w.t2, w.t3, t);
      const Vec3 tip = w.rest + out * w.from;
      boxes.push_back(make_box(tip, kGloveHalf, std::atan2(w.axis.y(), w.axis.x()), kGloveGrey));
      boxes.push_back(make_beam(tip, w.axis, w.length, w.half, kSleeveBlue));
    }
    return boxes;
  };
  d.end = end;
  d.values = {{"hovering_hands", static_cast<double>(hovers.size())},
              {"sweeping_arms", static_cast<double>(sweeps.size())}};
  d.what = printf_string("the rope lies still; %zu hand%s hover%s over it, %zu arm%s sweep%s over it", hovers.size(),
                         hovers.size() > 1 ? "s" : "", hovers.size() > 1 ? "" : "s", sweeps.size(),
                         sweeps.size() > 1 ? "s" : "", sweeps.size() > 1 ? "" : "s");
  return d;
}

struct Family {
  const char* name;
  const char* description;
  Draft (*draw)(Rng&, const Env&);
};

const Family kFamilies[] = {
    {"drag", "an end grasped, lifted 0.5-3 cm and dragged 0.2-0.8 m along a curve at 0.05-0.6 m/s", family_drag},
    {"pull", "an end pulled 0.15-0.6 m fast (peak 0.4-1 m/s); with a second hand the other end pulled back after",
     family_pull},
    {"lift", "a point (or two, one per hand) lifted 0.05-0.4 m, carried 0.05-0.4 m at 0.1-0.5 m/s, laid down",
     family_lift},
    {"fold",
     "two hands fold the rope into a U (both ends swung forward) or in half (one end carried over), 10-30 cm "
     "apart",
     family_fold},
    {"push", "a finger pushes the rope 0.05-0.3 m sideways at 0.03-0.3 m/s; with a second hand a second push after",
     family_push},
    {"cover", "a board 12-30 cm up hides 0-100 % of the rope while a hand moves it under it, then leaves",
     family_cover},
    {"grasp_occluded", "the middle grasped and moved with the hand and forearm hiding 30-60 % of the rope",
     family_grasp_occluded},
    {"distractor",
     "a box of the rope's colour put down 5-15 cm beside the rope and slid along it; the rope pushed or "
     "dragged a little",
     family_distractor},
    {"still", "a still rope; one or two hands hover over it, one or two arms sweep over it", family_still},
};

const Family& find_family(const std::string& family, const std::string& input) {
  for (const Family& f : kFamilies)
    if (family == f.name) return f;
  std::string list;
  for (const Family& f : kFamilies) list += (list.empty() ? "" : ", ") + std::string(f.name);
  throw std::invalid_argument("unknown scene family '" + family + "' in '" + input + "' (families: " + list + ")");
}

// ---------------------------------------------------------------------------------------------
// The rope's look: a colour the default segmentation takes for rope (OpenCV hue 170..10, i.e.
// 340..20 degrees, saturation at least 120/255, value 50..255), drawn with margins, under drawn
// lighting levels; the depth noise level.

Albedo bgr_of_hsv(double hue_deg, double s, double v) {
  const double h = std::fmod(hue_deg + 360.0, 360.0) / 60.0;
  const double chroma = v * s, x = chroma * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = v - chroma;
  double r = 0, g = 0, b = 0;
  if (h < 1)
    r = chroma, g = x;
  else if (h < 2)
    r = x, g = chroma;
  else if (h < 3)
    g = chroma, b = x;
  else if (h < 4)
    g = x, b = chroma;
  else if (h < 5)
    r = x, b = chroma;
  else
    r = chroma, b = x;
  return 255.0 * Albedo(b + m, g + m, r + m);
}

void draw_look(Rng& rng, FamilyDraw& d) {
  d.hue_deg = rng.uniform(-12.0, 12.0);  // OpenCV hue within 6 of 0: 4 inside the 170..10 band
  d.saturation = rng.uniform(0.6, 0.92);  // 153..235 of 255 (the band starts at 120)
  d.brightness = rng.uniform(0.63, 0.9);  // 160..230 of 255
  d.look.rope = bgr_of_hsv(d.hue_deg, d.saturation, d.brightness);
  d.look.ambient = rng.uniform(0.4, 0.55);  // the darkest side: value 64 or more (the band starts at 50)
  d.look.diffuse = rng.uniform(0.35, 0.5);  // the brightest: at most 1.05 x 230, no clipping
  d.look.depth_sigma_mm = rng.uniform(1.0, 3.0);
}

// ---------------------------------------------------------------------------------------------
// Drawing and checking a whole scene.

struct Parsed {
  const Family* family;
  unsigned seed;
};

Parsed parse(const std::string& name) {
  const std::string prefix = "family:";
  const size_t colon = name.find(':', prefix.size());
  if (name.rfind(prefix, 0) != 0 || colon == std::string::npos)
    throw std::invalid_argument("family scene '" + name + "': expected family:NAME:SEED, e.g. family:drag:7");
  const std::string family = name.substr(prefix.size(), colon - prefix.size());
  const std::string seed = name.substr(colon + 1);
  const Family& f = find_family(family, name);
  const bool digits = !seed.empty() && seed.size() <= 10 &&
                      std::all_of(seed.begin(), seed.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  if (!digits || std::stoull(seed) > 4294967295ull)
    throw std::invalid_argument("family scene '" + name + "': seed '" + seed +
                                "' is not a whole number in [0, 4294967295]");
  return {&f, static_cast<unsigned>(std::stoull(seed))};
}

// Measures and checks the simulated draft; false: draw again.
bool accept(const PhysicsScene& ps, const Viewer& view, Draft& draft, FamilyDraw& d, double fps) {
  if (ps.taut_substeps > 0) return false;
  const double r = draft.st.rope.params().radius;
  const int gap = static_cast<int>(std::ceil(kApart / draft.st.rope.segment_length()));
  const Eigen::Matrix3Xd& first = ps.particles.front();
  if (closest_apart(first, gap, true) < kStartClearance) return false;  // crosses or touches itself
  int in_view = 0;
  double closest = 1e9, fastest = 0;
  d.hidden_max = 0;
  for (size_t j = 0; j < ps.particles.size(); ++j) {
    const Eigen::Matrix3Xd& x = ps.particles[j];
    in_view += view.sees_all(x, kViewMargin) ? 1 : 0;
    if (j % 2 == 0) closest = std::min(closest, closest_apart(x, gap, false));
    if (j > 0) fastest = std::max(fastest, (x - ps.particles[j - 1]).colwise().norm().maxCoeff() * fps);
    if (d.hidden_max <= draft.max_hidden) {
      const WorldState w = ps.info.script(static_cast<double>(j) / fps);
      const double hidden = view.hidden(x, w.boxes);
      if (j < kClearFrames && hidden > 0) return false;  // the tracker starts from a clear view
      d.hidden_max = std::max(d.hidden_max, hidden);
    }
  }
  d.in_view = static_cast<double>(in_view) / static_cast<double>(ps.particles.size());
  d.closest = closest;
  d.hand_speed = d.lift = 0;
  for (const GraspRecord& g : ps.grasps)
    for (size_t k = 1; k < g.target.size(); ++k) {
      d.hand_speed = std::max(d.hand_speed, (g.target[k] - g.target[k - 1]).norm() * fps);
      d.lift = std::max(d.lift, g.target[k].z() - g.target.front().z());
    }
  const bool ends_in_view =
      view.sees_all(ps.particles.front(), kViewMargin) && view.sees_all(ps.particles.back(), kViewMargin);
  return d.in_view >= kInViewShare && ends_in_view && closest > 2.0 * r && fastest <= kMaxRopeSpeed &&
         d.hidden_max <= draft.max_hidden && d.hand_speed <= 1.0 + 1e-9;
}

std::string describe(const FamilyDraw& d, const std::string& what) {
  static const std::map<std::string, const char*> kShapeWords = {{"straight", "a straight"},
                                                                 {"arc", "an arc-shaped"},
                                                                 {"u", "a U-shaped"},
                                                                 {"s", "an S-shaped"},
                                                                 {"loop", "an open-loop"}};
  return printf_string("family %s, seed %u: %s rope %.3f m long, radius %.1f mm; %s", d.family.c_str(), d.seed,
                       kShapeWords.at(d.shape), d.length, 1e3 * d.radius, what.c_str());
}

}  // namespace

double FamilyDraw::at(const std::string& key) const {
  for (const auto& [name, value] : values)
    if (name == key) return value;
  throw std::out_of_range("family draw has no value '" + key + "'");
}

std::vector<std::string> family_names() {
  std::vector<std::string> names;
  for (const Family& f : kFamilies) names.emplace_back(f.name);
  return names;
}

std::string family_description(const std::string& family) {
  return find_family(family, "family:" + family).description;
}

bool is_family_scene(const std::string& name) { return name.rfind("family:", 0) == 0; }

FamilyScene make_family_scene(const std::string& name, const SceneOptions& options, const CameraPlacement& camera) {
  const Parsed parsed = parse(name);
  Rng rng(family_seed(parsed.family->name, parsed.seed));
  const Viewer view(camera);
  // Drawn and checked at the scenes' defaults (30 fps, 10 background frames), then run with the
  // options asked for.
  SceneOptions canonical;
  canonical.depth_noise = canonical.color_noise = false;
  for (int attempt = 1; attempt <= kMaxAttempts; ++attempt) {
    FamilyDraw d;
    d.family = parsed.family->name;
    d.seed = parsed.seed;
    d.attempts = attempt;
    d.length = round_to(rng.uniform(0.6, 1.5), 0.001);
    d.radius = round_to(rng.uniform(0.003, 0.008), 0.0001);
    draw_look(rng, d);
    Env env{Ctx{canonical, camera}, view, d.look.rope};
    Ctx& c = env.c;
    c.options.rope_length = d.length;
    c.options.rope_radius = d.radius;
    std::optional<Draft> drafted;
    try {
      drafted.emplace(parsed.family->draw(rng, env));
    } catch (const Redraw&) {
      continue;
    }
    Draft& draft = *drafted;
    d.shape = draft.shape;
    d.hands = draft.hands;
    const int script = static_cast<int>(std::ceil((draft.end + rng.uniform(0.8, 1.5)) * c.options.fps));
    if (script > kMaxScriptFrames) continue;
    d.frames = c.options.background_frames + std::max(script, kMinScriptFrames);
    draft.st.frames = d.frames;
    PhysicsScene ps = run(draft.st, c);
    if (!accept(ps, view, draft, d, c.options.fps)) continue;
    if (draft.check && !draft.check(ps, view, draft)) continue;
    if (draft.rerun) {  // measured again with what the check drew
      ps = run(draft.st, c);
      if (!accept(ps, view, draft, d, c.options.fps)) continue;
    }
    d.values = draft.values;
    // The scene as asked for: its own length (or options.frames) after options.background_frames.
    Ctx asked{options, camera};
    asked.options.rope_length = d.length;
    asked.options.rope_radius = d.radius;
    draft.st.frames = options.background_frames + (d.frames - c.options.background_frames);
    if (options.fps != c.options.fps || options.frames != 0 || options.background_frames != c.options.background_frames)
      ps = run(draft.st, asked);
    ps.info.description = describe(d, draft.what);
    ps.info.frames = draft.st.frames;
    return {std::move(ps), std::move(d)};
  }
  throw std::runtime_error("family scene '" + name + "': no draw passed the checks in " + std::to_string(kMaxAttempts) +
                           " attempts");
}

ScriptInfo make_family_script(const std::string& name, const SceneOptions& options, const CameraPlacement& camera) {
  FamilyScene scene = make_family_scene(name, options, camera);
  const FamilyDraw& d = scene.draw;
  ScriptInfo info = std::move(scene.physics.info);
  info.look = d.look;
  info.rope_length = d.length;
  info.rope_radius = d.radius;
  info.noise_seed = d.seed;
  const auto number = [](double v) { return printf_string("%.6g", v); };
  info.parameters = {
      {"family", d.family},
      {"seed", std::to_string(d.seed)},
      {"attempts", std::to_string(d.attempts)},
      {"shape", d.shape},
      {"length_m", number(d.length)},
      {"radius_m", number(d.radius)},
      {"colour_hsv", printf_string("%.1f deg, %.3f, %.3f", d.hue_deg, d.saturation, d.brightness)},
      {"colour_bgr", printf_string("%.0f, %.0f, %.0f", d.look.rope.x(), d.look.rope.y(), d.look.rope.z())},
      {"ambient", number(d.look.ambient)},
      {"diffuse", number(d.look.diffuse)},
      {"depth_sigma_mm_at_1m", number(d.look.depth_sigma_mm)},
      {"hands", std::to_string(d.hands)},
      {"hand_speed_m_s", number(d.hand_speed)},
      {"lift_m", number(d.lift)},
      {"hidden_max", number(d.hidden_max)},
      {"in_view", number(d.in_view)},
      {"frames", std::to_string(d.frames)}};
  for (const auto& [key, value] : d.values) info.parameters.emplace_back(key, number(value));
  return info;
}

}  // namespace ropetrack::synthetic::detail
