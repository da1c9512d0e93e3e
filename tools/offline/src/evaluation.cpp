#include "ropetrack/offline/evaluation.hpp"

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "ropetrack/estimator/polyline.hpp"
#include "ropetrack/estimator/statistics.hpp"
#include "ropetrack/formats/input_file.hpp"

namespace ropetrack::offline {
using ropetrack::formats::input_file_problem;
using ropetrack::formats::TrackFrame;

namespace {

double mean_node_distance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return (a - b).rowwise().norm().mean();
}

ErrorSummary summarise(const std::vector<double>& e) {
  ErrorSummary s;
  s.frames = static_cast<int>(e.size());
  if (e.empty()) return s;
  double sum = 0;
  int u1 = 0, u2 = 0;
  for (double v : e) {
    sum += v;
    u1 += v < 0.01;
    u2 += v < 0.02;
  }
  s.mean = sum / static_cast<double>(e.size());
  s.median = percentile(e, 0.5);
  s.p95 = percentile(e, 0.95);
  s.max = *std::max_element(e.begin(), e.end());
  s.under_1cm = u1 / static_cast<double>(e.size());
  s.under_2cm = u2 / static_cast<double>(e.size());
  return s;
}

// Mean over nodes of (track − truth) · the truth's unit tangent there (central differences,
// one-sided at the ends).
double tangential_error(const Eigen::MatrixX3d& track, const Eigen::MatrixX3d& truth) {
  const Eigen::Index n = truth.rows();
  double sum = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index a = std::max<Eigen::Index>(k - 1, 0), b = std::min<Eigen::Index>(k + 1, n - 1);
    const Eigen::Vector3d tangent = (truth.row(b) - truth.row(a)).transpose();
    const double norm = tangent.norm();
    if (norm > 0) sum += (track.row(k) - truth.row(k)).dot(tangent.transpose()) / norm;
  }
  return sum / static_cast<double>(n);
}

}  // namespace

Eigen::MatrixX3d resample_polyline(const Eigen::MatrixX3d& nodes, int n) {
  Eigen::MatrixX3d out(n, 3);
  const Eigen::Index m = nodes.rows();
  std::vector<double> s(static_cast<size_t>(m), 0.0);
  for (Eigen::Index i = 1; i < m; ++i)
    s[static_cast<size_t>(i)] = s[static_cast<size_t>(i - 1)] + (nodes.row(i) - nodes.row(i - 1)).norm();
  const double total = s.back();
  Eigen::Index seg = 0;
  for (int k = 0; k < n; ++k) {
    const double target = n == 1 ? 0 : total * k / (n - 1);
    while (seg + 2 < m && s[static_cast<size_t>(seg + 1)] < target) ++seg;
    const double len = s[static_cast<size_t>(seg + 1)] - s[static_cast<size_t>(seg)];
    const double t = len > 0 ? std::clamp((target - s[static_cast<size_t>(seg)]) / len, 0.0, 1.0) : 0.0;
    out.row(k) = (1 - t) * nodes.row(seg) + t * nodes.row(seg + 1);
  }
  return out;
}

Evaluation evaluate_track(const std::vector<TrackFrame>& truth, const std::vector<TrackFrame>& track,
                          const std::vector<double>& occlusion, const std::vector<bool>& scored) {
  Evaluation ev;
  bool ordering_fixed = false, segment_reversed = false;
  double last_timestamp = 0;
  size_t j = 0;
  std::vector<double> node_occ, curve_occ;
  for (const auto& f : track) {
    while (j + 1 < truth.size() &&
           std::abs(truth[j + 1].timestamp - f.timestamp) <= std::abs(truth[j].timestamp - f.timestamp))
      ++j;
    if (truth.empty() || std::abs(truth[j].timestamp - f.timestamp) > 0.005 || f.nodes.rows() < 2) {
      ++ev.unmatched_frames;
      continue;
    }
    // A gap in the track (frames without a state: the tracker was LOST) starts a new track segment.
    // Its errors are scored in its own first frame's ordering, but a segment whose ordering differs
    // from the track's first one has turned node 0 around at the re-initialisation: every frame of
    // it counts as an order flip.
    if (ordering_fixed && f.timestamp - last_timestamp > 0.1) {
      ordering_fixed = false;
      ++ev.segments;
    }
    last_timestamp = f.timestamp;
    if (!scored.empty() && !(j < scored.size() && scored[j])) {
      ++ev.excluded_frames;
      continue;
    }
    const Eigen::MatrixX3d& t = truth[j].nodes;
    Eigen::MatrixX3d r = resample_polyline(f.nodes, static_cast<int>(t.rows()));
    if (!ordering_fixed) {
      segment_reversed = mean_node_distance(r.colwise().reverse(), t) < mean_node_distance(r, t);
      if (ev.segments == 1) ev.reversed = segment_reversed;
      ordering_fixed = true;
    }
    if (segment_reversed) r = r.colwise().reverse().eval();
    const double node = mean_node_distance(r, t);
    const bool flipped = (mean_node_distance(r.colwise().reverse(), t) < node) != (segment_reversed != ev.reversed);
    ev.order_flips += flipped ? 1 : 0;
    ev.flipped.push_back(flipped);
    ev.slip_along.push_back(tangential_error(r, t));
    double a = 0, b = 0;
    for (Eigen::Index i = 0; i < f.nodes.rows(); ++i) a += distance_to_polyline(f.nodes.row(i).transpose(), t);
    for (Eigen::Index i = 0; i < t.rows(); ++i) b += distance_to_polyline(t.row(i).transpose(), f.nodes);
    const double curve = 0.5 * (a / static_cast<double>(f.nodes.rows()) + b / static_cast<double>(t.rows()));
    const double occ = j < occlusion.size() ? occlusion[j] : 0.0;
    ++ev.matched_frames;
    ev.timestamps.push_back(f.timestamp);
    ev.node_error.push_back(node);
    ev.curve_error.push_back(curve);
    ev.occluded_fraction.push_back(occ);
    if (occ > 0.3) {
      node_occ.push_back(node);
      curve_occ.push_back(curve);
    }
  }
  ev.node = summarise(ev.node_error);
  ev.curve = summarise(ev.curve_error);
  ev.node_occluded = summarise(node_occ);
  ev.curve_occluded = summarise(curve_occ);
  std::vector<double> slip_magnitude;
  for (double v : ev.slip_along) slip_magnitude.push_back(std::abs(v));
  ev.slip = summarise(slip_magnitude);
  return ev;
}

std::vector<std::pair<double, double>> read_occlusion_file(const std::string& path) {
  std::vector<std::pair<double, double>> out;
  const std::string problem = input_file_problem(path);
  if (problem == "no such file") return out;
  if (!problem.empty()) throw std::runtime_error(path + ": " + problem);
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open occlusion file");
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double t = 0, f = 0;
    if (!(s >> t >> f) || !std::isfinite(t) || !std::isfinite(f)) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected 'timestamp fraction ...'");
    }
    out.emplace_back(t, f);
  }
  return out;
}

namespace {
// JSON has no NaN or Inf: such a value (none should reach here, the track reader refuses what
// would make one) is written as null, so the output always parses.
std::string json_number(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

std::string json_summary(const char* name, const ErrorSummary& s) {
  return std::string("\"") + name + "\": {\"frames\": " + std::to_string(s.frames) +
         ", \"mean_m\": " + json_number(s.mean, 6) + ", \"median_m\": " + json_number(s.median, 6) +
         ", \"p95_m\": " + json_number(s.p95, 6) + ", \"max_m\": " + json_number(s.max, 6) +
         ", \"under_1cm\": " + json_number(s.under_1cm, 4) + ", \"under_2cm\": " + json_number(s.under_2cm, 4) + "}";
}
}  // namespace

std::string evaluation_json(const Evaluation& ev, const std::string& indent) {
  const std::string in = indent + "  ";
  std::string out = "{\n";
  out += in + "\"matched_frames\": " + std::to_string(ev.matched_frames) + ",\n";
  out += in + "\"unmatched_frames\": " + std::to_string(ev.unmatched_frames) + ",\n";
  out += in + json_summary("node", ev.node) + ",\n";
  out += in + json_summary("curve", ev.curve) + ",\n";
  out += in + json_summary("node_occluded", ev.node_occluded) + ",\n";
  out += in + json_summary("curve_occluded", ev.curve_occluded) + ",\n";
  out += in + "\"order_flips\": " + std::to_string(ev.order_flips) + ",\n";
  out += in + json_summary("slip", ev.slip) + "\n";
  out += indent + "}";
  return out;
}

}  // namespace ropetrack::offline
