// The physics scenes: a RopePhysics rope (XPBD, bending stiffness, inextensible, table friction)
// moved by hands that grasp material points. Each scene is a choreography: the rope's starting
// centreline, the hands (which point each grasps, when, along which path its held point moves)
// and other boxes. Everything is simulated once, when the scene is made.
//
// World frame as in scripts.cpp: table z = 0, x to the camera's right, y away from it; times t in
// seconds after the background frames. Hand paths are smooth: positions are quintic smooth steps
// between rests, and motions at a stated speed ramp their speed up and down with smooth steps
// (Cruise), so the acceleration is continuous.
#include "physics_scripts.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "physics_staging.hpp"
#include "props.hpp"

namespace ropetrack::synthetic::detail {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

RopeSpec gentle_spec(double length, const Vec2& mid, double heading) {
  RopeSpec spec;
  spec.curvature = [length](double s) { return 0.9 + 1.6 * std::sin(2.0 * M_PI * s / length); };
  spec.mid = mid;
  spec.mid_heading = heading;
  return spec;
}

// ---------------------------------------------------------------------------------------------
// The scenes.

/// One end dragged along a 0.8 m arc at `speed`, lifted 1.5 cm off the table.
Staged scene_drag(const Ctx& c, double speed, const char* description, int frames) {
  Staged st = stage(c, gentle_spec(c.length(), {0.05, -0.05}, 0.1), description, frames);
  Hand hand;
  hand.s = 0.0;
  hand.t_grasp = 1.0;
  hand.approach = 1.0;
  hand.arm = Vec3(-0.35, 0.45, 0.82).normalized();
  const Cruise drag{1.4, 0.8, speed, 0.6};
  const double lower = drag.end();
  hand.t_release = lower + 0.4;
  // Sets off from the end outwards (turned 0.4 rad to the right of the rope's own direction there),
  // turning right: the rope is towed along the curve.
  const double heading = rope_heading(st.rope, 0) + M_PI - 0.4;
  const double kappa = -2.0;
  hand.yaw = heading;
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = arc(p0.head<2>(), heading, kappa, drag.at(t));
    return Vec3(xy.x(), xy.y(), p0.z() + 0.015 * bump(t, 1.0, 1.4, lower, lower + 0.4));
  };
  st.hands.push_back(hand);
  return st;
}

Staged scene_drag_slow(const Ctx& c) {
  return scene_drag(c, 0.15,
                    "physics: a hand drags one end along a 0.8 m arc (radius 0.5 m) at 0.15 m/s, 1.5 cm off the "
                    "table; the rest of the rope follows with table friction",
                    285);
}

Staged scene_drag_fast(const Ctx& c) {
  return scene_drag(c, 0.3,
                    "physics: a hand drags one end along a 0.8 m arc (radius 0.5 m) at 0.3 m/s, 1.5 cm off the "
                    "table; the rest of the rope follows with table friction",
                    205);
}

Staged scene_pull_fast(const Ctx& c) {
  RopeSpec spec;
  const double L = c.length();
  spec.curvature = [L](double s) { return 6.0 * std::sin(2.0 * M_PI * s / L); };
  spec.mid = {-0.15, 0.0};
  spec.mid_heading = 0.0;
  Staged st = stage(c, spec,
                    "physics: an S-shaped rope; a hand grabs one end and pulls it 0.5 m in 1 s (smooth step, peak "
                    "0.94 m/s), 1 cm off the table, then lets go",
                    160);
  Hand hand;
  hand.s = c.length();
  hand.t_grasp = 0.8;
  hand.approach = 0.8;
  hand.arm = Vec3(0.4, 0.35, 0.85).normalized();
  const Vec2 dir(0.8, 0.6);  // to the right and away from the camera
  hand.yaw = std::atan2(dir.y(), dir.x());
  hand.t_release = 2.9;
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = p0.head<2>() + 0.5 * smooth_step(1.1, 2.1, t) * dir;
    return Vec3(xy.x(), xy.y(), p0.z() + 0.01 * bump(t, 0.8, 1.1, 2.6, 2.9));
  };
  st.hands.push_back(hand);
  return st;
}

Staged scene_lift_middle(const Ctx& c) {
  Staged st = stage(c, gentle_spec(c.length(), {0.0, -0.05}, 0.1),
                    "physics: a hand grips the middle, lifts it 3.5 cm, carries it 0.3 m away from the camera at "
                    "0.1 m/s (the rest follows on the table), puts it down and leaves; its forearm, reaching in "
                    "from the camera's side, hides the gripped part",
                    250);
  Hand hand;
  hand.s = 0.5 * c.length();
  hand.t_grasp = 1.3;
  hand.approach = 1.0;
  hand.arm = Vec3(0.3, -0.55, 0.78).normalized();
  const int mid = particle_at(st.rope, hand.s);
  const double heading = rope_heading(st.rope, mid);
  const Vec2 normal(-std::sin(heading), std::cos(heading));
  hand.yaw = heading;
  const Cruise move{1.9, 0.3, 0.1, 0.6};
  const double lower = move.end();
  hand.t_release = lower + 0.6;
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = p0.head<2>() + move.at(t) * normal;
    return Vec3(xy.x(), xy.y(), p0.z() + 0.035 * bump(t, 1.3, 1.9, lower, lower + 0.6));
  };
  st.hands.push_back(hand);
  return st;
}

Staged scene_fold_u(const Ctx& c) {
  RopeSpec spec;
  spec.curvature = [](double) { return 0.6; };  // a slight bend (chord 0.985 m), opening away
  spec.mid = {0.0, -0.15};
  spec.mid_heading = 0.0;
  Staged st = stage(c, spec,
                    "physics: a slightly bent rope; two hands take the ends, lift them 2 cm and swing them forward "
                    "on arcs of radius 0.37 m (4 s, peak 0.27 m/s) to 24 cm apart, folding the rope into a U, then "
                    "let go",
                    250);
  const double t_fold0 = 1.6, t_fold1 = 5.6;
  for (int side = 0; side < 2; ++side) {
    Hand hand;
    hand.s = side == 0 ? 0.0 : c.length();
    hand.t_grasp = 1.3;
    hand.approach = 1.0;
    hand.t_release = 6.0;
    hand.arm = Vec3(side == 0 ? -0.5 : 0.5, 0.2, 0.85).normalized();
    const Vec3 end = st.rope.positions().col(side == 0 ? 0 : st.rope.particle_count() - 1);
    // Pivot 12 cm from the middle towards this end; the end swings about it to straight ahead (+y).
    const Vec2 pivot(side == 0 ? -0.12 : 0.12, end.y());
    const double radius = (end.head<2>() - pivot).norm();
    const double a0 = std::atan2(end.y() - pivot.y(), end.x() - pivot.x());
    const double a1 = 0.5 * M_PI;
    hand.yaw = 0.0;
    hand.path = [=](double t, const Vec3& p0) {
      const double a = a0 + (a1 - a0) * smooth_step(t_fold0, t_fold1, t);
      const Vec2 xy = pivot + radius * Vec2(std::cos(a), std::sin(a));
      return Vec3(xy.x(), xy.y(), p0.z() + 0.02 * bump(t, 1.3, 1.6, 5.6, 6.0));
    };
    st.hands.push_back(hand);
  }
  return st;
}

Staged scene_lift_away(const Ctx& c) {
  const double r = c.radius();
  Staged st = stage(c, gentle_spec(c.length(), {0.0, 0.0}, 0.1),
                    "physics: two hands take the ends, lift the rope 0.45 m (it hangs between them), carry it away "
                    "out of the camera's view (rope_present false while any of it is outside the image), bring it "
                    "back and lay it down along a new line, letting go of one end 5 cm up; the other hand swings "
                    "its end 120 degrees about a point 0.3 m in before letting go, leaving a J-shaped hook; hand "
                    "speeds peak at 1.1 m/s",
                    315);
  const int last = st.rope.particle_count() - 1;
  const Vec3 a0 = st.rope.positions().col(0), b0 = st.rope.positions().col(last);
  const Vec2 mid0 = 0.5 * (a0 + b0).head<2>();
  const Vec2 u0 = (b0 - a0).head<2>().normalized();
  // The new line: through c1, down to the right at -40 degrees.
  const Vec2 c1(0.075, 0.327);
  const Vec2 u1(std::cos(-40.0 * M_PI / 180.0), std::sin(-40.0 * M_PI / 180.0));
  const double t_grasp = 1.0, t_up = 2.0, t_away = 3.9, t_back0 = 4.3, t_back = 6.0, t_down = 7.6, t_hook = 9.1;
  const double half = 0.5 * c.length();
  // Laying a half down: the hand at height h is d = half - 0.7 h - 5 mm from the middle along the
  // line. Its half then runs straight along the table and up to the hand at about 55 degrees: d
  // between half - h (hanging straight down: the laid part would pass under the hand and fold)
  // and half - 0.41 h (hanging at 45 degrees with nothing on the table: taut).
  const auto lay = [=](double sx, double h) {
    const Vec2 xy = c1 + sx * (half - 0.7 * h - 0.005) * u1;
    return Vec3(xy.x(), xy.y(), r + h);
  };
  const double h_back = 0.3, h_down = 0.05;
  for (int side = 0; side < 2; ++side) {
    Hand hand;
    hand.s = side == 0 ? 0.0 : c.length();
    hand.t_grasp = t_grasp;
    hand.approach = 0.8;
    hand.t_release = side == 0 ? t_hook : t_down;
    hand.arm = Vec3(side == 0 ? -0.4 : 0.4, 0.4, 0.82).normalized();
    const double sx = side == 0 ? -1.0 : 1.0;
    // Up with the hands 0.88 m apart (the rope sagging about 0.2 m between them), away beyond the
    // top of the view, to where the hands come back from 0.75 m straight ahead (so that the rope
    // does not swing sideways on its way back), back above the new line with the rope's middle
    // touching the table, and down along `lay` to 5 cm.
    const Vec2 up = mid0 + sx * 0.44 * u0;
    const Vec3 back = lay(sx, h_back), down = lay(sx, h_down);
    const Vec3 away = back + Vec3(0.0, 0.75, 0.6 - back.z());
    const std::vector<Waypoint> w = {
        {t_grasp, Vec3::Zero()}, {t_up, Vec3(up.x(), up.y(), 0.45)}, {t_away, away}, {t_back0, away}, {t_back, back}};
    // Then the end s = 0 swings about the point 0.3 m along the line, 5 cm up (-120 degrees).
    const Vec2 pivot = down.head<2>() + 0.3 * u1;
    hand.path = [=](double t, const Vec3& p0) {
      if (t <= t_grasp) return p0;
      if (t < t_back) {
        std::vector<Waypoint> path = w;
        path.front().p = p0;
        return through(path, t);
      }
      if (t < t_down) return lay(sx, h_back + (h_down - h_back) * smooth_step(t_back, t_down, t));
      const double phi = -120.0 * M_PI / 180.0 * smooth_step(t_down, t_hook, t);
      const Vec2 xy = pivot + 0.3 * (Eigen::Rotation2Dd(phi) * (-u1));
      return Vec3(xy.x(), xy.y(), down.z());
    };
    st.hands.push_back(hand);
  }
  return st;
}

Staged scene_push_distractor(const Ctx& c) {
  Staged st = stage(c, gentle_spec(c.length(), {0.0, 0.0}, 0.1),
                    "physics: a finger pushes the rope's middle 12 cm sideways (away from the camera) at 0.05 m/s "
                    "while another hand puts a red 6x6x4 cm box (the rope's colour) down on the table 9 cm beside the "
                    "rope",
                    205);
  Hand hand;
  hand.s = 0.5 * c.length();
  hand.push = true;
  hand.t_grasp = 1.2;
  hand.approach = 1.0;
  hand.arm = Vec3(0.35, -0.45, 0.82).normalized();
  const double heading = rope_heading(st.rope, particle_at(st.rope, hand.s));
  const Vec2 normal(-std::sin(heading), std::cos(heading));
  hand.push_dir = normal;
  const Cruise push{1.2, 0.12, 0.05, 0.6};
  hand.t_release = push.end();
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = p0.head<2>() + push.at(t) * normal;
    return Vec3(xy.x(), xy.y(), p0.z());
  };
  st.hands.push_back(hand);
  // The red box: 9 cm beside the rope's point at s = 0.8 L on the far side, carried in from above by
  // a glove holding it and put down at t = 3.2 s; the hand leaves along its arm.
  const int k = particle_at(st.rope, 0.8 * c.length());
  const double hk = rope_heading(st.rope, k);
  const Vec3 at = st.rope.positions().col(k);
  const Vec2 spot = at.head<2>() + 0.09 * Vec2(-std::sin(hk), std::cos(hk));
  const Vec3 place(spot.x(), spot.y(), 0.02);
  const Vec3 carry_arm = Vec3(0.3, 0.5, 0.81).normalized();
  const double t_in0 = 2.0, t_down = 3.2, t_out = 4.0;
  st.props = [=](double t) {
    std::vector<Box> boxes;
    if (t < t_in0) return boxes;
    const Vec3 box = place + 0.8 * (1.0 - smooth_step(t_in0, t_down, t)) * carry_arm;
    boxes.push_back(make_box(box, {0.03, 0.03, 0.02}, 0.5, kDistractorRed));
    if (t <= t_out) {
      const Vec3 glove = (t < t_down ? box : place + 0.8 * smooth_step(t_down, t_out, t) * carry_arm) +
                         Vec3(0, 0, 0.02 + kGloveHalf.z());
      boxes.push_back(make_box(glove, kGloveHalf, 0.5, kGloveGrey));
      boxes.push_back(
          make_beam(glove + Vec3(0, 0, kGloveHalf.z()), carry_arm, kForearmLength, kForearmHalfSection, kSleeveBlue));
    }
    return boxes;
  };
  return st;
}

Staged scene_drag_occluder(const Ctx& c) {
  Staged st = stage(c, gentle_spec(c.length(), {0.0, 0.0}, 0.1),
                    "physics: a hand drags one end 0.35 m at 0.08 m/s while a box (24x30x5 cm, 15 cm up) crosses "
                    "the view at 0.53 m/s, hiding the rope's middle for about 1 s",
                    235);
  Hand hand;
  hand.s = c.length();
  hand.t_grasp = 1.0;
  hand.approach = 1.0;
  hand.arm = Vec3(0.45, 0.35, 0.82).normalized();
  const Cruise drag{1.0, 0.35, 0.08, 0.5};
  hand.t_release = drag.end() + 0.2;
  const double heading = rope_heading(st.rope, st.rope.particle_count() - 1) + 0.5 * M_PI;
  hand.yaw = heading;
  hand.path = [=](double t, const Vec3& p0) {
    const Vec2 xy = arc(p0.head<2>(), heading, 0.0, drag.at(t));
    return Vec3(xy.x(), xy.y(), p0.z());
  };
  st.hands.push_back(hand);
  const double t0 = 1.5, t1 = 6.0;
  st.props = [=](double t) {
    std::vector<Box> boxes;
    if (t < t0 || t > t1) return boxes;
    const double x = -1.2 + 2.4 * (t - t0) / (t1 - t0);
    boxes.push_back(make_box({x, 0.05, 0.15}, {0.12, 0.15, 0.025}, 0.0, kOccluderGrey));
    return boxes;
  };
  return st;
}

struct Entry {
  const char* name;
  Staged (*make)(const Ctx&);
};

const Entry kPhysicsScenes[] = {
    {"phys_drag_slow", scene_drag_slow},
    {"phys_drag_fast", scene_drag_fast},
    {"phys_pull_fast", scene_pull_fast},
    {"phys_lift_middle", scene_lift_middle},
    {"phys_fold_u", scene_fold_u},
    {"phys_lift_away", scene_lift_away},
    {"phys_push_distractor", scene_push_distractor},
    {"phys_drag_occluder", scene_drag_occluder},
};

}  // namespace

std::vector<std::string> physics_script_names() {
  std::vector<std::string> names;
  for (const Entry& e : kPhysicsScenes) names.emplace_back(e.name);
  return names;
}

bool is_physics_script(const std::string& name) {
  return std::any_of(std::begin(kPhysicsScenes), std::end(kPhysicsScenes),
                     [&name](const Entry& e) { return name == e.name; });
}

PhysicsScene make_physics_scene(const std::string& name, const SceneOptions& options, const CameraPlacement& camera) {
  for (const Entry& e : kPhysicsScenes)
    if (name == e.name) {
      const Ctx c{options, camera};
      return run(e.make(c), c);
    }
  throw std::invalid_argument("unknown physics scene '" + name + "'");
}

}  // namespace ropetrack::synthetic::detail
