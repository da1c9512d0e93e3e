// Staging a physics scene (physics_staging.hpp): the settled rope, hand paths, the hands'
// boxes, and the run that simulates the whole choreography once.
#include "physics_staging.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

#include "props.hpp"

namespace ropetrack::synthetic::detail {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

// ∫_0^τ smooth_step(0, ramp, x) dx.
double ramp_integral(double tau, double ramp) {
  if (tau <= 0.0) return 0.0;
  if (tau >= ramp) return tau - 0.5 * ramp;
  const double x = tau / ramp;
  return ramp * x * x * x * x * (x * (x - 3.0) + 2.5);
}

}  // namespace

Staged stage(const Ctx& c, const RopeSpec& spec, std::string description, int frames) {
  const std::vector<Vec3> points = integrate_centreline(spec, c.length(), c.radius(), kInitialSteps);
  Eigen::MatrixX3d centreline(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t k = 0; k < points.size(); ++k) centreline.row(static_cast<Eigen::Index>(k)) = points[k].transpose();
  RopePhysicsParams params;
  params.length = c.length();
  params.radius = c.radius();
  Staged st{std::move(description), frames, RopePhysics(centreline, params), 0.0, {}, {}};
  st.settle_speed = st.rope.settle(kSettleFrames, 1.0 / c.options.fps);
  return st;
}

double Cruise::at(double t) const {
  return speed * (ramp_integral(t - t0, ramp) - ramp_integral(t - (t0 + distance / speed), ramp));
}

Vec2 arc(const Vec2& from, double heading, double kappa, double s) {
  if (std::abs(kappa) < 1e-12) return from + s * Vec2(std::cos(heading), std::sin(heading));
  return from +
         Vec2(std::sin(heading + kappa * s) - std::sin(heading), std::cos(heading) - std::cos(heading + kappa * s)) /
             kappa;
}

double bump(double t, double up0, double up1, double down0, double down1) {
  return smooth_step(up0, up1, t) - smooth_step(down0, down1, t);
}

Vec3 through(const std::vector<Waypoint>& w, double t) {
  if (t <= w.front().t) return w.front().p;
  for (size_t k = 1; k < w.size(); ++k)
    if (t < w[k].t) return w[k - 1].p + smooth_step(w[k - 1].t, w[k].t, t) * (w[k].p - w[k - 1].p);
  return w.back().p;
}

double heading_of(const Vec3& d) { return std::atan2(d.y(), d.x()); }

double rope_heading(const RopePhysics& rope, int i) {
  const Eigen::Matrix3Xd& x = rope.positions();
  const int a = std::max(0, i - 1), b = std::min(rope.particle_count() - 1, i + 1);
  return heading_of(x.col(b) - x.col(a));
}

int particle_at(const RopePhysics& rope, double s) {
  return std::clamp(static_cast<int>(std::floor(s / rope.segment_length() + 0.5)), 0, rope.particle_count() - 1);
}

void draw_hand(const Hand& hand, const Vec3& q, const Vec3& offset, double radius, std::vector<Box>& boxes) {
  if (!hand.push) {
    const Vec3 glove = q + Vec3(0, 0, radius + kGloveHalf.z()) + offset;
    boxes.push_back(make_box(glove, kGloveHalf, hand.yaw, kGloveGrey));
    boxes.push_back(make_beam(glove + Vec3(0, 0, kGloveHalf.z()), hand.arm, hand.forearm, hand.sleeve, kSleeveBlue));
    return;
  }
  const Vec3 dir(hand.push_dir.x(), hand.push_dir.y(), 0.0);
  const double yaw = std::atan2(dir.y(), dir.x());
  const Vec3 finger = Vec3(q.x(), q.y(), kFingerHalf.z()) - (radius + kFingerHalf.x()) * dir + offset;
  boxes.push_back(make_box(finger, kFingerHalf, yaw, kGloveGrey));
  const Vec3 palm = finger - (kGloveHalf.x() - kFingerHalf.x()) * dir + Vec3(0, 0, kFingerHalf.z() + kGloveHalf.z());
  boxes.push_back(make_box(palm, kGloveHalf, yaw, kGloveGrey));
  boxes.push_back(make_beam(palm + Vec3(0, 0, kGloveHalf.z()), hand.arm, hand.forearm, hand.sleeve, kSleeveBlue));
}

PhysicsScene run(Staged st, const Ctx& c) {
  const double fps = c.options.fps;
  const double dt = 1.0 / fps;
  const int total = c.options.frames > 0 ? c.options.frames : st.frames;
  const int n = std::max(1, total - c.options.background_frames);
  RopePhysics& rope = st.rope;

  PhysicsScene out;
  out.settle_speed = st.settle_speed;
  out.grasps.resize(st.hands.size());
  std::vector<int> ids(st.hands.size(), -1);
  std::vector<bool> done(st.hands.size(), false);
  std::vector<bool> grasped(st.hands.size(), false);
  std::vector<Vec3> p0(st.hands.size(), Vec3::Zero());
  out.particles.reserve(static_cast<size_t>(n));
  out.particles.push_back(rope.positions());
  for (int j = 1; j < n; ++j) {
    const double t_prev = (j - 1) * dt, t = j * dt;
    for (size_t h = 0; h < st.hands.size(); ++h) {
      const Hand& hand = st.hands[h];
      GraspRecord& record = out.grasps[h];
      if (done[h]) continue;
      if (!grasped[h] && t_prev >= hand.t_grasp - 1e-9) {
        ids[h] = rope.grasp(hand.s, rope.point_at(hand.s));
        grasped[h] = true;
        p0[h] = rope.positions().col(rope.grasp_particle(ids[h]));
        record.s = rope.grasp_arc_length(ids[h]);
        record.push = hand.push;
        record.grasp_frame = j - 1;
        record.target.push_back(p0[h]);
      }
      if (!grasped[h]) continue;
      if (t_prev >= hand.t_release - 1e-9) {
        rope.release(ids[h]);
        done[h] = true;
        record.release_frame = j - 1;
        continue;
      }
      const Vec3 target = hand.path(t, p0[h]);
      rope.move_grasp(ids[h], target);
      record.target.push_back(target);
    }
    rope.step(dt);
    out.particles.push_back(rope.positions());
  }
  for (size_t h = 0; h < st.hands.size(); ++h)
    if (grasped[h] && !done[h]) out.grasps[h].release_frame = n - 1;
  out.taut_substeps = rope.taut_substeps();

  auto states = std::make_shared<std::vector<WorldState>>(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double t = j * dt;
    WorldState& w = (*states)[static_cast<size_t>(j)];
    w.rope_present = true;
    w.centreline = out.particles[static_cast<size_t>(j)];
    for (size_t h = 0; h < st.hands.size(); ++h) {
      if (!grasped[h]) continue;
      const Hand& hand = st.hands[h];
      const GraspRecord& record = out.grasps[h];
      const double tg = record.grasp_frame * dt, tr = record.release_frame * dt;
      // The hand's gripper goes where the hand is drawn: its centre point on the held point,
      // closed while it holds it.
      const auto gripper = [&](const Vec3& at, bool closed) {
        w.grippers.push_back({static_cast<int>(h), closed && !hand.push, at});
      };
      if (j < record.grasp_frame) {
        if (t >= tg - hand.approach) {
          const Vec3 offset = hand.reach * (1.0 - smooth_step(tg - hand.approach, tg, t)) * hand.arm;
          draw_hand(hand, record.target.front(), offset, c.radius(), w.boxes);
          gripper(record.target.front() + offset, false);
        }
      } else if (j <= record.release_frame) {
        const Vec3& held = record.target[static_cast<size_t>(j - record.grasp_frame)];
        draw_hand(hand, held, Vec3::Zero(), c.radius(), w.boxes);
        gripper(held, j < record.release_frame);
      } else if (t <= tr + hand.leave) {
        const Vec3 offset = hand.reach * smooth_step(tr, tr + hand.leave, t) * hand.arm;
        draw_hand(hand, record.target.back(), offset, c.radius(), w.boxes);
        gripper(record.target.back() + offset, false);
      }
    }
    if (st.props)
      for (Box& box : st.props(t)) w.boxes.push_back(std::move(box));
  }
  out.info.description = st.description;
  out.info.frames = st.frames;
  out.info.script = [states, fps](double t) {
    const long last = static_cast<long>(states->size()) - 1;
    const long j = std::clamp(std::lround(t * fps), 0L, last);
    return (*states)[static_cast<size_t>(j)];
  };
  return out;
}

}  // namespace ropetrack::synthetic::detail
