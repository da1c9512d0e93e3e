#include "ropetrack/estimator/tracker/end_anchor.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ropetrack::tracker {

PixelEvidence ImageEvidence::at(const Eigen::Vector3d& p) const {
  if (!rope_mask || !raw_foreground || !(p.z() > 0) || !p.allFinite()) return PixelEvidence::kUnknown;
  const Eigen::Vector2d uv = intrinsics.project(p);
  const long u = std::lround(uv.x()), v = std::lround(uv.y());
  const int w = window_px;
  if (u - w < 0 || v - w < 0 || u + w >= rope_mask->cols || v + w >= rope_mask->rows) return PixelEvidence::kUnknown;
  // Rope pixels anywhere in the window: rope. Otherwise the majority decides, so that a few
  // pixels of depth noise in the raw (uneroded) foreground do not hide empty table.
  int foreground = 0;
  for (long y = v - w; y <= v + w; ++y) {
    const uint8_t* rope = rope_mask->ptr<uint8_t>(static_cast<int>(y));
    const uint8_t* fg = raw_foreground->ptr<uint8_t>(static_cast<int>(y));
    for (long x = u - w; x <= u + w; ++x) {
      if (rope[x]) return PixelEvidence::kRope;
      foreground += fg[x] != 0;
    }
  }
  return 2 * foreground > (2 * w + 1) * (2 * w + 1) ? PixelEvidence::kHidden : PixelEvidence::kFree;
}

namespace {

/// A polyline with its arc length: projection of points to arc length, and points at any arc
/// length, continued along the end segments' directions beyond [0, length].
class ArcLine {
 public:
  explicit ArcLine(Eigen::MatrixX3d nodes) : nodes_(std::move(nodes)), s_(static_cast<size_t>(nodes_.rows()), 0.0) {
    for (Eigen::Index i = 1; i < nodes_.rows(); ++i)
      s_[static_cast<size_t>(i)] = s_[static_cast<size_t>(i - 1)] + (nodes_.row(i) - nodes_.row(i - 1)).norm();
  }
  double length() const { return s_.back(); }

  /// Arc length of the nearest point on the line, and the distance to it.
  std::pair<double, double> project(const Eigen::Vector3d& p) const {
    double best_d2 = INFINITY, best_s = 0;
    for (Eigen::Index i = 0; i + 1 < nodes_.rows(); ++i) {
      const Eigen::Vector3d a = nodes_.row(i).transpose();
      const Eigen::Vector3d ab = nodes_.row(i + 1).transpose() - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const double d2 = (a + t * ab - p).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best_s = s_[static_cast<size_t>(i)] + t * std::sqrt(len2);
      }
    }
    return {best_s, std::sqrt(best_d2)};
  }

  Eigen::Vector3d at(double s) const {
    const Eigen::Index n = nodes_.rows();
    Eigen::Index seg = 0;
    if (s >= s_.back()) {
      seg = n - 2;
    } else if (s > 0) {
      seg = static_cast<Eigen::Index>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()) - 1;
      seg = std::clamp<Eigen::Index>(seg, 0, n - 2);
    }
    const double len = s_[static_cast<size_t>(seg + 1)] - s_[static_cast<size_t>(seg)];
    const double t = len > 0 ? (s - s_[static_cast<size_t>(seg)]) / len : 0.0;  // beyond the ends: t < 0 or > 1
    return ((1 - t) * nodes_.row(seg) + t * nodes_.row(seg + 1)).transpose();
  }

 private:
  Eigen::MatrixX3d nodes_;
  std::vector<double> s_;
};

/// Share of the points `at(d)`, d = from, from + 5 mm, ... ≤ to, that show empty table, among
/// those the image says anything about; -1 when it says nothing.
template <class PointAt>
double free_share(const PointAt& at, double from, double to, const ImageEvidence& image) {
  constexpr double kStep = 0.005;
  int known = 0, free = 0;
  for (double d = from; d <= to + 1e-12; d += kStep) {
    const PixelEvidence e = image.at(at(d));
    if (e == PixelEvidence::kUnknown) continue;
    ++known;
    free += e == PixelEvidence::kFree;
  }
  return known == 0 ? -1.0 : static_cast<double>(free) / known;
}

/// The same along the line's arc length between `from` and `to` (either order).
double free_share(const ArcLine& line, double from, double to, const ImageEvidence& image) {
  return free_share([&](double s) { return line.at(s); }, std::min(from, to), std::max(from, to), image);
}

/// Moves every node of the rope as it is now `slide` along it (+: towards the last node), unless
/// the rope continued past the end it moves towards is seen as empty table. True when moved.
bool slide_along(Eigen::MatrixX3d& nodes, double slide, const ImageEvidence& image, const EndAnchorOptions& options) {
  const ArcLine rope(nodes);
  const double length = rope.length();
  const double share =
      slide > 0 ? free_share(rope, length, length + slide, image) : free_share(rope, slide, 0.0, image);
  if (share >= options.free_fraction) return false;
  const double spacing = length / static_cast<double>(nodes.rows() - 1);
  for (Eigen::Index k = 0; k < nodes.rows(); ++k)
    nodes.row(k) = rope.at(static_cast<double>(k) * spacing + slide).transpose();
  return true;
}

/// Neither end seen as an end: a slide along the rope changes nothing the camera sees, so the nodes keep
/// the prior's places. The prior's node k projects onto the registered rope at σ_k; the nodes
/// move by the mean of σ_k − s_k, as far as the seen stretch [s_min, s_max] stays covered and
/// the rope continued past its end is not seen as empty table.
void hold_prior_places(Eigen::MatrixX3d& nodes, const Eigen::MatrixX3d& prior, double s_min, double s_max,
                       const ImageEvidence& image, const EndAnchorOptions& options, EndSlide& out) {
  const ArcLine rope(nodes);
  const double length = rope.length();
  const double spacing = length / static_cast<double>(nodes.rows() - 1);
  double sum = 0;
  for (Eigen::Index k = 0; k < prior.rows(); ++k)
    sum += rope.project(prior.row(k).transpose()).first - static_cast<double>(k) * spacing;
  double slide = sum / static_cast<double>(prior.rows());
  // Node 0 may not move into the seen rope, nor the last node back from its end.
  slide = std::clamp(slide, s_max - length, s_min);
  slide = std::clamp(slide, -options.max_slide, options.max_slide);
  if (std::abs(slide) < 1e-4 || !slide_along(nodes, slide, image, options)) return;
  out.slide = slide;
  out.held = true;
}

}  // namespace

EndSlide anchor_ends(Eigen::MatrixX3d& nodes, const Eigen::MatrixX3d& support, const ImageEvidence& image,
                     const EndAnchorOptions& options, const Eigen::MatrixX3d* prior) {
  EndSlide out;
  if (!options.enabled || nodes.rows() < 2 || support.rows() == 0) return out;
  const ArcLine line(nodes);
  const double length = line.length();
  double s_min = INFINITY, s_max = -INFINITY;
  for (Eigen::Index p = 0; p < support.rows(); ++p) {
    const auto [s, d] = line.project(support.row(p).transpose());
    if (d > options.support_distance) continue;
    s_min = std::min(s_min, s);
    s_max = std::max(s_max, s);
  }
  if (!(s_max >= s_min)) return out;
  out.overhang_first = s_min;
  out.overhang_last = length - s_max;
  auto contradicted = [&](double overhang, double from, double to) {
    if (overhang <= options.tolerance) return false;
    // The first `tolerance` past the cloud's end is left out: the rope's own end cap is there.
    const double share = from < to ? free_share(line, from + options.tolerance, to, image)
                                   : free_share(line, to, from - options.tolerance, image);
    return share >= options.free_fraction;
  };
  // An end the camera sees as an end: the cloud reaches it and the table is seen just past it
  // (not the image border, nor a hand over it).
  constexpr double kBeyond = 0.02;
  out.first_seen = out.overhang_first <= options.tolerance &&
                   free_share(line, -options.tolerance - kBeyond, -options.tolerance, image) >= options.free_fraction;
  out.last_seen = out.overhang_last <= options.tolerance &&
                  free_share(line, length + options.tolerance, length + options.tolerance + kBeyond, image) >=
                      options.free_fraction;
  out.first_contradicted = contradicted(out.overhang_first, s_min, 0.0);
  out.last_contradicted = contradicted(out.overhang_last, s_max, length);
  // A contradicted overhang may only be bent the wrong way (the hidden end of a rope held by a
  // hand, shaped by coherence alone): continued straight from where the cloud ends, along the
  // seen rope's direction there, it may lie where something hides it. Then that is its shape.
  // Nothing but a hand holds a hidden end up: past the held_length a hand may hold (straight on),
  // the rope falls to the table at 45° or steeper and lies on it, never rising or sinking into it
  // (a rope lifted by a point under a forearm: its hidden end ran on straight into the air).
  const double h = length / static_cast<double>(nodes.rows() - 1);
  auto straighten = [&](bool last) {
    const double s_end = last ? s_max : s_min;
    const double back = std::min(options.tangent_length, last ? s_end : length - s_end);
    if (back <= 0) return false;
    const Eigen::Vector3d p_end = line.at(s_end);
    const Eigen::Vector3d tangent = (p_end - line.at(last ? s_end - back : s_end + back)).normalized();
    const double reach = last ? length - s_end : s_end;
    // Past `held` on a known table: fall along the flat direction `along` from `start` (table
    // frame) by `drop` at slope sin = `down`, then lie.
    const double held = options.held_length;
    bool falls = false;
    Eigen::Vector3d start = Eigen::Vector3d::Zero();
    Eigen::Vector2d along = Eigen::Vector2d::Zero();
    double drop = 0, down = 1, fall_arc = 0;
    Eigen::Isometry3d from_table = Eigen::Isometry3d::Identity();
    if (image.camera_to_table && reach > held) {
      const Eigen::Vector3d t = image.camera_to_table->linear() * tangent;
      const Eigen::Vector2d flat(t.x(), t.y());
      if (flat.norm() > 1e-6) {
        falls = true;
        start = *image.camera_to_table * (p_end + held * tangent);
        along = flat.normalized();
        drop = std::max(0.0, start.z() - image.rest_height);  // height to fall
        down = std::max(std::sqrt(0.5), -t.z());  // sin of the slope
        fall_arc = drop / down;
        from_table = image.camera_to_table->inverse();
      }
    }
    const auto straight = [&](double d) -> Eigen::Vector3d {
      if (!falls || d <= held) return p_end + d * tangent;
      const double falling = std::min(d - held, fall_arc), lying = d - held - falling;
      const double flat_run = falling * std::sqrt(1.0 - down * down) + lying;
      const Eigen::Vector3d q(start.x() + flat_run * along.x(), start.y() + flat_run * along.y(),
                              start.z() - std::min(drop, falling * down));
      return from_table * q;
    };
    if (free_share(straight, options.tolerance, reach, image) >= options.free_fraction) return false;
    for (Eigen::Index k = 0; k < nodes.rows(); ++k) {
      const double beyond = last ? static_cast<double>(k) * h - s_end : s_end - static_cast<double>(k) * h;
      if (beyond > 0) nodes.row(k) = straight(beyond).transpose();
    }
    return true;
  };
  const bool all_hidden = options.straighten_hidden;
  // A hidden end longer than a hand and forearm cover lies under something larger (a board): it
  // keeps the shape the registration's coherence gives it (straightened, a U under a board lost
  // its bend and flipped).
  const double max_hidden = options.max_straightened;  // m
  if ((out.first_contradicted ||
       (all_hidden && out.overhang_first > options.tolerance && out.overhang_first <= max_hidden)) &&
      straighten(false)) {
    out.first_contradicted = false;
    out.straightened_first = true;
  }
  if ((out.last_contradicted ||
       (all_hidden && out.overhang_last > options.tolerance && out.overhang_last <= max_hidden)) &&
      straighten(true)) {
    out.last_contradicted = false;
    out.straightened_last = true;
  }
  if (!out.first_contradicted && !out.last_contradicted && options.hold_when_hidden && prior &&
      prior->rows() == nodes.rows() && !out.first_seen && !out.last_seen) {
    hold_prior_places(nodes, *prior, s_min, s_max, image, options, out);
    return out;
  }
  if (out.first_contradicted == out.last_contradicted) return out;  // neither, or the length is wrong
  // The overhang moves to the other end: node 0 goes to s_min (a slide towards the last node, +),
  // or the last node to s_max (−). The rope continued past the other end must not be contradicted.
  const double slide = out.first_contradicted ? std::min(out.overhang_first, options.max_slide)
                                              : -std::min(out.overhang_last, options.max_slide);
  // Along the rope as it is now: the other end may just have been straightened.
  if (slide_along(nodes, slide, image, options)) out.slide = slide;
  return out;
}

}  // namespace ropetrack::tracker
