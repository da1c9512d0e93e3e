// The scripted scenes. World frame: table plane z = 0, x to the camera's right, y away from the
// camera; the camera looks from (0, −0.6, 0.88) at (0, 0.05, 0) (≈ 1.1 m, pitched ≈ 54° down), so
// the rope (midpoint near the origin, lying roughly along x) is well inside the 640 × 480 view.
// Times t are seconds after the background frames.
#include "scripts.hpp"

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#include "family_scenes.hpp"
#include "physics_scripts.hpp"
#include "props.hpp"

namespace ropetrack::synthetic::detail {
namespace {

struct Context {
  SceneOptions options;
  CameraPlacement camera;
  double length() const { return options.rope_length; }
  double radius() const { return options.rope_radius; }
};

using Curvature = std::function<double(double)>;

// A gentle curve: about 60° of net turning with a slight wave (min radius ≈ 0.3 m).
Curvature gentle(double length, double mean = 0.9, double wave = 1.6) {
  return [=](double s) { return mean + wave * std::sin(2.0 * M_PI * s / length); };
}

// Small drift of a resting rope: a couple of centimetres, periods of several seconds.
Eigen::Vector2d drift(double t, double amplitude_m) {
  if (t <= 0.0) return Eigen::Vector2d::Zero();
  return amplitude_m * Eigen::Vector2d(std::sin(2.0 * M_PI * t / 6.0), std::sin(2.0 * M_PI * t / 8.5));
}

// An axis-aligned hovering box (bottom at z_bottom) that hides `points` from the camera: its
// footprint holds where the camera rays to the points cross the plane z = z_bottom, plus margin.
Box cover_box(const std::vector<Eigen::Vector3d>& points, const CameraPlacement& camera, double z_bottom, double height,
              double margin, const Albedo& albedo) {
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  const Eigen::Vector3d& eye = camera.eye;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = eye + (p - eye) * (eye.z() - z_bottom) / (eye.z() - p.z());
    lo = lo.cwiseMin(q.head<2>());
    hi = hi.cwiseMax(q.head<2>());
  }
  lo.array() -= margin;
  hi.array() += margin;
  const Eigen::Vector2d c = 0.5 * (lo + hi);
  return make_box(Eigen::Vector3d(c.x(), c.y(), z_bottom + 0.5 * height),
                  Eigen::Vector3d(0.5 * (hi.x() - lo.x()), 0.5 * (hi.y() - lo.y()), 0.5 * height), 0.0, albedo);
}

std::vector<Eigen::Vector3d> arc_part(const Context& ctx, const RopeSpec& spec, double s0_frac, double s1_frac) {
  const int steps = 400;
  std::vector<Eigen::Vector3d> all = integrate_centreline(spec, ctx.length(), ctx.radius(), steps);
  std::vector<Eigen::Vector3d> part;
  for (int k = 0; k <= steps; ++k) {
    const double f = static_cast<double>(k) / steps;
    if (f >= s0_frac && f <= s1_frac) part.push_back(all[k]);
  }
  return part;
}

ScriptInfo still(const Context& ctx, const std::string& description, Curvature curvature, Eigen::Vector2d mid,
                 double heading, int frames) {
  RopeSpec spec;
  spec.curvature = std::move(curvature);
  spec.mid = mid;
  spec.mid_heading = heading;
  (void)ctx;
  return {description, frames, [spec](double) {
            WorldState w;
            w.rope_present = true;
            w.rope = spec;
            return w;
          }};
}

ScriptInfo scene_static(const Context& ctx) {
  return still(ctx, "a gently curved rope lying still on the table, no occlusion", gentle(ctx.length()), {0.0, 0.05},
               0.1, 150);
}

ScriptInfo scene_slow_motion(const Context& ctx) {
  const double L = ctx.length();
  return {"the rope slowly translates (±3 cm), turns and bends (node speeds below 5 cm/s), no occlusion", 300,
          [L](double t) {
            const double tt = std::max(t, 0.0);
            const double bend = 0.45 * std::sin(2.0 * M_PI * tt / 12.0);
            WorldState w;
            w.rope_present = true;
            w.rope.curvature = [L, bend](double s) {
              return 0.9 + 1.6 * std::sin(2.0 * M_PI * s / L) + bend * std::cos(2.0 * M_PI * s / L);
            };
            w.rope.mid = Eigen::Vector2d(0.03 * std::sin(2.0 * M_PI * tt / 10.0),
                                         0.05 + 0.03 * std::sin(2.0 * M_PI * tt / 14.0));
            w.rope.mid_heading = 0.1 + 0.06 * std::sin(2.0 * M_PI * tt / 16.0);
            return w;
          }};
}

ScriptInfo scene_arm_over(const Context& ctx) {
  RopeSpec rope;
  rope.curvature = gentle(ctx.length());
  rope.mid = {0.0, 0.05};
  rope.mid_heading = 0.1;
  return {
      "still rope; an arm (8x8x60 cm, 16-24 cm above the table) sweeps in from the right "
      "(t 1.5-3 s), covers the right half of the rope for 2 s and leaves (t 5-6.5 s)",
      240, [rope](double t) {
        WorldState w;
        w.rope_present = true;
        w.rope = rope;
        // Arm centre x: 1.3 m (out of view) → 0.3 m (its inner end over the rope's middle).
        const double in = smooth_step(1.5, 3.0, t) - smooth_step(5.0, 6.5, t);
        const double x = 1.3 - 1.0 * in;
        if (t > 1.5 && t < 6.5) w.boxes.push_back(make_box({x, -0.09, 0.20}, {0.30, 0.04, 0.04}, 0.0, kSleeveBlue));
        return w;
      }};
}

ScriptInfo scene_tip_occluded(const Context& ctx) {
  RopeSpec rope;
  rope.curvature = gentle(ctx.length());
  rope.mid = {0.0, 0.05};
  rope.mid_heading = 0.1;
  // Cover the last 20 % of the resting rope, with room for its 1-2 cm drift.
  const Box cover = cover_box(arc_part(ctx, rope, 0.8, 1.0), ctx.camera, 0.10, 0.06, 0.025, kOccluderGrey);
  return {
      "a box hovering 10 cm above the table hides the last 20 % of the rope (t 0.3-6.5 s) "
      "while the rope drifts by 1-2 cm",
      240, [rope, cover](double t) {
        WorldState w;
        w.rope_present = true;
        w.rope = rope;
        w.rope.mid += drift(t, 0.012);
        if (t >= 0.3 && t < 6.5) w.boxes.push_back(cover);
        return w;
      }};
}

ScriptInfo scene_hand_move(const Context& ctx) {
  const double L = ctx.length();
  const double r = ctx.radius();
  const Eigen::Vector2d base_mid(0.0, 0.0);
  const double heading = 0.05;
  return {
      "a hand comes in, grips the rope's middle, lifts it 4 cm, drags it 10 cm sideways (the "
      "rest of the rope follows on the table), puts it down and leaves",
      270, [=](double t) {
        WorldState w;
        w.rope_present = true;
        const double lateral = 0.10 * smooth_step(2.0, 5.5, t);
        const double lift = 0.04 * (smooth_step(1.3, 2.0, t) - smooth_step(5.5, 6.3, t));
        const double sigma = 0.1;
        // The held point moves by `lateral` along the normal; a Gaussian bulge in the
        // curvature (κ ≈ y'' of a Gaussian offset) keeps the ends roughly where they were.
        w.rope.curvature = [L, lateral, sigma](double s) {
          const double x = s - 0.5 * L;
          const double g = std::exp(-x * x / (2 * sigma * sigma));
          return 0.5 + 1.0 * std::sin(2.0 * M_PI * s / L) +
                 lateral * (x * x / std::pow(sigma, 4) - 1.0 / (sigma * sigma)) * g;
        };
        const Eigen::Vector2d normal(-std::sin(heading), std::cos(heading));
        w.rope.mid = base_mid + lateral * normal;
        w.rope.mid_heading = heading;
        w.rope.lift_height = lift;
        w.rope.lift_s = 0.5;
        w.rope.lift_half_width = 0.12;
        // The hand sits on the held point; it arrives from above the far side and leaves there.
        const double approach = 1.0 - smooth_step(0.0, 1.3, t);
        const double depart = smooth_step(6.3, 7.5, t);
        const Eigen::Vector3d grip(w.rope.mid.x(), w.rope.mid.y(), 2 * r + lift + 0.025);
        const Eigen::Vector3d hand = grip + (approach + depart) * Eigen::Vector3d(0, 0.5, 0.3);
        if (approach < 1.0 && depart < 1.0) {
          w.boxes.push_back(make_box(hand, {0.05, 0.045, 0.025}, heading, kGloveGrey));
          w.boxes.push_back(
              make_beam(hand + Eigen::Vector3d(0, 0.03, 0.02), Eigen::Vector3d(0, 0.6, 0.8), 0.45, 0.035, kSleeveBlue));
        }
        return w;
      }};
}

ScriptInfo scene_occluder_moveout(const Context& ctx) {
  RopeSpec rope;
  rope.curvature = gentle(ctx.length());
  rope.mid = {0.0, 0.08};
  rope.mid_heading = 0.1;
  const Box cover = cover_box(arc_part(ctx, rope, 0.35, 0.6), ctx.camera, 0.08, 0.06, 0.02, kOccluderGrey);
  return {
      "a still box hovering 8 cm above the table hides about 30 % of the rope's middle; from t 2.5 s "
      "to 6.5 s the rope slides 22 cm towards the camera, out from under it",
      270, [rope, cover](double t) {
        WorldState w;
        w.rope_present = true;
        w.rope = rope;
        w.rope.mid.y() -= 0.22 * smooth_step(2.5, 6.5, t);
        if (t >= 0.3) w.boxes.push_back(cover);
        return w;
      }};
}

ScriptInfo scene_shape_straight(const Context& ctx) {
  return still(
      ctx, "a straight rope, still, no occlusion (initialisation)", [](double) { return 0.0; }, {0.0, 0.05}, 0.15, 40);
}

ScriptInfo scene_shape_u(const Context& ctx) {
  const double L = ctx.length();
  // Plateau of half width a and cosine tapers of width b around the middle: ∫κ ds = K (2a + b) = π.
  const double a = 0.14 * L, b = 0.12 * L;
  const double K = M_PI / (2 * a + b);
  return still(
      ctx, "a U shape (bend radius ≈ 13 cm, opening away from the camera), still",
      [=](double s) {
        const double x = std::abs(s - 0.5 * L);
        if (x <= a) return K;
        if (x >= a + b) return 0.0;
        return K * 0.5 * (1.0 + std::cos(M_PI * (x - a) / b));
      },
      {0.0, -0.12}, 0.0, 40);
}

ScriptInfo scene_shape_s(const Context& ctx) {
  const double L = ctx.length();
  return still(
      ctx, "an S shape (two opposite bends, min radius ≈ 13 cm), still",
      [L](double s) { return 7.5 * std::sin(2.0 * M_PI * s / L); }, {0.0, 0.05}, -1.4, 40);
}

ScriptInfo scene_shape_spiral(const Context& ctx) {
  const double L = ctx.length();
  // Radius of curvature falling linearly from 21 cm to 9.5 cm: ∫κ ds = ln(R0/R1)/(R0−R1)·L ≈ 1.1
  // turns. (A 1.25-turn 1 m spiral cannot keep its 50-node polyline within 1 mm of 1 m: the chord
  // deficit Σ Δs³ / (24 R²) exceeds 1 mm for any radius profile with that much turning.)
  const double r0 = 0.21, r1 = 0.095;
  return still(
      ctx, "a spiral (1.1 turns, radius 21 cm falling to 9.5 cm, turns ≥ 4 cm apart), still",
      [=](double s) { return 1.0 / (r0 - (r0 - r1) * s / L); }, {0.02, 0.1}, 0.0, 40);
}

const Eigen::Vector3d kDistractorCentre(0.32, 0.36, 0.02);

ScriptInfo scene_distractor_static(const Context& ctx) {
  RopeSpec rope;
  rope.curvature = gentle(ctx.length());
  rope.mid = {-0.05, -0.02};
  rope.mid_heading = 0.1;
  const Box red = make_box(kDistractorCentre, {0.03, 0.03, 0.02}, 0.5, kDistractorRed, true);
  return {
      "a red 6x6x4 cm box stands on the table from the start (also in the background frames); "
      "the rope is placed after the background capture and lies still",
      150, [rope, red](double t) {
        WorldState w;
        w.rope_present = true;
        w.rope = rope;
        w.rope.mid += drift(t, 0.005);
        w.boxes.push_back(red);
        return w;
      }};
}

ScriptInfo scene_distractor_later(const Context& ctx) {
  RopeSpec rope;
  rope.curvature = gentle(ctx.length());
  rope.mid = {-0.05, -0.02};
  rope.mid_heading = 0.1;
  const Box red = make_box(kDistractorCentre, {0.03, 0.03, 0.02}, 0.5, kDistractorRed, false);
  return {
      "the rope lies still (slight drift); at t = 3 s a red 6x6x4 cm box is put down on the "
      "table away from the rope",
      240, [rope, red](double t) {
        WorldState w;
        w.rope_present = true;
        w.rope = rope;
        w.rope.mid += drift(t, 0.008);
        if (t >= 3.0) w.boxes.push_back(red);
        return w;
      }};
}

ScriptInfo scene_leave_return(const Context& ctx) {
  const double L = ctx.length();
  RopeSpec first;
  first.curvature = gentle(L);
  first.mid = {0.0, 0.05};
  first.mid_heading = 0.1;
  RopeSpec second;
  second.curvature = [L](double s) { return 7.0 * std::sin(2.0 * M_PI * s / L); };
  second.mid = {0.05, 0.12};
  second.mid_heading = -1.2;
  return {
      "a gently curved rope (t 0-3 s) is removed for 1 s (rope_present false), then comes back "
      "as an S shape elsewhere",
      270, [first, second](double t) {
        WorldState w;
        if (t < 3.0) {
          w.rope_present = true;
          w.rope = first;
          w.rope.mid += drift(t, 0.01);
        } else if (t >= 4.0) {
          w.rope_present = true;
          w.rope = second;
          w.rope.mid += drift(t - 4.0, 0.01);
        }
        return w;
      }};
}

struct Entry {
  const char* name;
  ScriptInfo (*make)(const Context&);
};

const Entry kScenes[] = {
    {"static", scene_static},
    {"slow_motion", scene_slow_motion},
    {"arm_over", scene_arm_over},
    {"tip_occluded", scene_tip_occluded},
    {"hand_move", scene_hand_move},
    {"occluder_moveout", scene_occluder_moveout},
    {"shape_straight", scene_shape_straight},
    {"shape_u", scene_shape_u},
    {"shape_s", scene_shape_s},
    {"shape_spiral", scene_shape_spiral},
    {"distractor_static", scene_distractor_static},
    {"distractor_later", scene_distractor_later},
    {"leave_return", scene_leave_return},
};

}  // namespace

Eigen::Isometry3d look_at(const CameraPlacement& placement) {
  const Eigen::Vector3d z = (placement.target - placement.eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = placement.eye;
  return pose;
}

std::vector<std::string> script_names() {
  std::vector<std::string> names;
  for (const Entry& e : kScenes) names.emplace_back(e.name);
  for (std::string& name : physics_script_names()) names.push_back(std::move(name));
  return names;
}

ScriptInfo make_script(const std::string& name, const SceneOptions& options, const CameraPlacement& camera) {
  for (const Entry& e : kScenes)
    if (name == e.name) return e.make(Context{options, camera});
  if (is_physics_script(name)) return make_physics_scene(name, options, camera).info;
  if (is_family_scene(name)) return make_family_script(name, options, camera);
  std::string list;
  for (const std::string& known : script_names()) list += (list.empty() ? "" : ", ") + known;
  throw std::invalid_argument("unknown synthetic scene '" + name + "' (known: " + list + ")");
}

}  // namespace ropetrack::synthetic::detail
