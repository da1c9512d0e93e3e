#include "ropetrack/offline/family_accuracy.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <stdexcept>
#include <thread>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/statistics.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/offline/track_text.hpp"
#include "ropetrack/formats/printf.hpp"
#include "ropetrack/synthetic/scene.hpp"

namespace ropetrack::offline {
using ropetrack::formats::printf_string;
using ropetrack::formats::TrackFrame;
using ropetrack::formats::utime_to_seconds;

namespace {

bool whole_number(const std::string& s, unsigned& value) {
  if (s.empty() || s.size() > 10 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  const unsigned long long v = std::stoull(s);
  if (v > std::numeric_limits<unsigned>::max()) return false;
  value = static_cast<unsigned>(v);
  return true;
}

// The better of the two node orders' mean node error, both resampled to the truth's nodes.
double either_order_error(const Eigen::MatrixX3d& nodes, const Eigen::MatrixX3d& truth) {
  const Eigen::MatrixX3d r = resample_polyline(nodes, static_cast<int>(truth.rows()));
  const double forward = (r - truth).rowwise().norm().mean();
  return std::min(forward, (Eigen::MatrixX3d(r.colwise().reverse()) - truth).rowwise().norm().mean());
}

FamilyFrame frame_record(int index, const synthetic::GroundTruth& truth, const tracker::TrackResult& r) {
  FamilyFrame f;
  f.frame = index;
  f.status = static_cast<int>(r.status);
  f.present = truth.rope_present;
  f.occluded = truth.occluded_fraction;
  f.message = describe_frame(r);
  if (r.has_state && !r.node_visible.empty()) {
    f.unseen = static_cast<double>(std::count(r.node_visible.begin(), r.node_visible.end(), 0)) /
               static_cast<double>(r.node_visible.size());
    f.on_empty_table = r.evidence.free_fraction;
    for (const tracker::Attachment& a : r.attachments) f.held = std::max(f.held, a.distance);
  }
  if (!r.has_state || !truth.rope_present || r.nodes.rows() < 2) return f;
  f.error = either_order_error(r.nodes, truth.nodes);
  if (r.registered_nodes.rows() >= 2) f.registered_error = either_order_error(r.registered_nodes, truth.nodes);
  if (r.registered_nodes.rows() == r.nodes.rows())
    f.sim_registered = (r.nodes - r.registered_nodes).rowwise().norm().maxCoeff();
  if (r.velocities.rows() > 0) f.speed = r.velocities.rowwise().norm().maxCoeff();
  return f;
}

FamilySceneScore score_scene(const std::string& family, unsigned seed, const FamilyRunOptions& options) {
  const std::string name = "family:" + family + ":" + std::to_string(seed);
  synthetic::SceneOptions scene_options;
  scene_options.frames = options.max_frames;
  const synthetic::Scene scene = synthetic::Scene::make(name, scene_options);
  tracker::TrackerConfig config = options.config;
  if (options.radius_from_scene) config.rope.radius = scene.rope_radius();
  std::string error;
  if (!config.is_valid(&error)) throw std::invalid_argument(name + ": " + error);
  tracker::Tracker tracker(config);

  FamilySceneScore out;
  out.family = family;
  out.seed = seed;
  out.description = scene.description();
  out.rope_length = scene.rope_length();
  out.rope_radius = scene.rope_radius();
  out.frames = scene.frame_count();
  out.background_frames = scene.background_frames();
  const size_t n = static_cast<size_t>(scene.frame_count());
  std::vector<bool> present(n);
  std::vector<double> occluded(n);
  std::vector<tracker::TrackingStatus> status(n);
  std::vector<TrackFrame> truth_all(n), tracked;
  std::vector<bool> held(n);  // a closed gripper in the truth (a hand holds the rope)
  std::vector<double> held_distance(n, -1);  // the published held point's distance from its gripper
  for (size_t i = 0; i < n; ++i) {
    synthetic::SceneFrame f = scene.render(static_cast<int>(i));
    if (options.grippers) f.frame.grippers = f.truth.grippers;
    const tracker::TrackResult r = tracker.step(f.frame);
    for (const GripperState& g : f.truth.grippers) held[i] = held[i] || g.closed;
    for (const tracker::Attachment& a : r.attachments) held_distance[i] = std::max(held_distance[i], a.distance);
    const double stamp = utime_to_seconds(f.frame.utime);
    ++out.status_counts[static_cast<size_t>(r.status)];
    status[i] = r.status;
    present[i] = f.truth.rope_present;
    occluded[i] = f.truth.occluded_fraction;
    truth_all[i] = {stamp, f.truth.nodes};
    if (r.has_state) tracked.push_back({stamp, r.nodes});
    if (options.per_frame) out.per_frame.push_back(frame_record(static_cast<int>(i), f.truth, r));
  }
  const std::vector<bool> scored = scored_frames(present, occluded, scene.background_frames());
  for (FamilyFrame& f : out.per_frame) f.scored = scored[static_cast<size_t>(f.frame)];
  std::vector<TrackFrame> truth;
  std::vector<double> occlusion;
  std::vector<bool> truth_scored;
  std::vector<int> truth_frame;
  for (size_t i = 0; i < n; ++i) {
    out.lost_in_view += status[i] == tracker::TrackingStatus::kLost && present[i] && occluded[i] <= 0.3 && scored[i];
    out.lost_while_held += status[i] == tracker::TrackingStatus::kLost && present[i] && held[i] && scored[i];
    if (scored[i] && held_distance[i] >= 0) {
      ++out.held_frames;
      out.worst_held_distance = std::max(out.worst_held_distance, held_distance[i]);
    }
    if (!present[i]) continue;
    truth.push_back(std::move(truth_all[i]));
    occlusion.push_back(occluded[i]);
    truth_scored.push_back(scored[i]);
    truth_frame.push_back(static_cast<int>(i));
  }
  out.ev = evaluate_track(truth, tracked, occlusion, truth_scored);
  for (size_t k = 0; k < out.ev.node_error.size(); ++k) {
    // The scored frame's truth frame: the nearest timestamp (they are equal).
    const auto at = std::lower_bound(truth.begin(), truth.end(), out.ev.timestamps[k] - 1e-4,
                                     [](const TrackFrame& t, double s) { return t.timestamp < s; });
    const int frame = truth_frame[static_cast<size_t>(at - truth.begin())];
    const tracker::TrackingStatus promised = status[static_cast<size_t>(frame)];
    out.broken_promises +=
        out.ev.node_error[k] > kBrokenPromiseError &&
        (promised == tracker::TrackingStatus::kTracking || promised == tracker::TrackingStatus::kOccluded);
    if (out.ev.node_error[k] <= out.worst_error) continue;
    out.worst_error = out.ev.node_error[k];
    out.worst_frame = frame;
  }
  return out;
}

double mm(double m) { return 1e3 * m; }

// A Markdown table's first two lines: the columns, then their alignment ('l' or 'r' each).
std::string table_header(const std::vector<const char*>& columns, const char* align) {
  std::string names = "|", rule = "|";
  for (size_t i = 0; i < columns.size(); ++i) {
    names += std::string(" ") + columns[i] + " |";
    rule += align[i] == 'r' ? "---:|" : "---|";
  }
  return names + "\n" + rule + "\n";
}

bool scored_any(const FamilySceneScore& s) { return s.ev.matched_frames > 0; }

}  // namespace

std::vector<bool> scored_frames(const std::vector<bool>& present, const std::vector<double>& occluded,
                                int background_frames) {
  std::vector<bool> scored(present.size(), false);
  int since = kFramesAfterHidden + 1;  // frames since the rope was last hidden or out of view
  for (size_t i = static_cast<size_t>(std::max(0, background_frames)); i < present.size(); ++i) {
    const bool hidden = !present[i] || occluded[i] >= kHiddenNotScored;
    since = hidden ? 0 : since + 1;
    scored[i] = since > kFramesAfterHidden;
  }
  return scored;
}

std::pair<unsigned, unsigned> parse_seed_range(const std::string& range) {
  const size_t dash = range.find('-');
  unsigned a = 0, b = 0;
  const bool ok = dash == std::string::npos
                      ? whole_number(range, a) && whole_number(range, b)
                      : whole_number(range.substr(0, dash), a) && whole_number(range.substr(dash + 1), b);
  if (!ok || a > b)
    throw std::invalid_argument("--seeds '" + range +
                                "': expected A-B, whole numbers with A <= B (e.g. 21-70), or one seed");
  return {a, b};
}

std::vector<FamilySceneScore> run_family_scenes(const FamilyRunOptions& options) {
  cv::setNumThreads(1);  // each scene's tracker on one core; the scenes share the cores
  std::vector<std::pair<std::string, unsigned>> jobs;
  for (const std::string& family : options.families) {
    synthetic::Scene::family_description(family);  // an unknown family is refused before anything runs
    for (unsigned seed = options.first_seed;; ++seed) {
      jobs.emplace_back(family, seed);
      if (seed == options.last_seed) break;
    }
  }
  std::vector<FamilySceneScore> scores(jobs.size());
  std::vector<std::exception_ptr> errors(jobs.size());
  std::atomic<size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  const auto work = [&] {
    for (size_t k; !failed && (k = next++) < jobs.size();) {
      try {
        scores[k] = score_scene(jobs[k].first, jobs[k].second, options);
        const size_t finished = ++done;
        if (options.on_scene_done)
          options.on_scene_done(finished, jobs.size(),
                                "family:" + jobs[k].first + ":" + std::to_string(jobs[k].second));
      } catch (...) {
        errors[k] = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < std::min<int>(std::max(1, options.jobs), static_cast<int>(jobs.size())); ++t)
    threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return scores;
}

std::string family_table(const std::vector<FamilySceneScore>& scores) {
  std::string out =
      table_header({"family", "seeds", "frames", "mean mm", "p95 of scene means mm", "worst scene (seed: mean mm)",
                    "worst frame (seed/frame: mm)", "LOST in view", "T/O over 50 mm", "flips", "slip mm", "curve mm",
                    "worst scene p95 mm", "LOST held", "held frames", "held point max mm"},
                   "llrrrllrrrrrrrrr");
  for (size_t a = 0; a < scores.size();) {
    size_t b = a;
    while (b < scores.size() && scores[b].family == scores[a].family) ++b;
    std::vector<double> means;
    double slip = 0, curve = 0;
    int frames = 0, lost = 0, broken = 0, flips = 0, untracked = 0, lost_held = 0, held_frames = 0;
    double worst_p95 = 0, worst_held = -1;
    const FamilySceneScore* worst_scene = nullptr;
    const FamilySceneScore* worst_frame = nullptr;
    for (size_t k = a; k < b; ++k) {
      const FamilySceneScore& s = scores[k];
      lost += s.lost_in_view;
      broken += s.broken_promises;
      flips += s.ev.order_flips;
      lost_held += s.lost_while_held;
      held_frames += s.held_frames;
      worst_held = std::max(worst_held, s.worst_held_distance);
      if (!scored_any(s)) {
        ++untracked;
        continue;
      }
      frames += s.ev.matched_frames;
      means.push_back(s.ev.node.mean);
      slip += s.ev.slip.mean;
      curve += s.ev.curve.mean;
      worst_p95 = std::max(worst_p95, s.ev.node.p95);
      if (!worst_scene || s.ev.node.mean > worst_scene->ev.node.mean) worst_scene = &s;
      if (!worst_frame || s.worst_error > worst_frame->worst_error) worst_frame = &s;
    }
    std::string seeds = std::to_string(scores[a].seed) + "-" + std::to_string(scores[b - 1].seed);
    if (untracked) seeds += printf_string(" (%d never tracked)", untracked);
    const double count = static_cast<double>(std::max<size_t>(1, means.size()));
    double sum = 0;
    for (double m : means) sum += m;
    out += printf_string("| %s | %s | %d | %.1f | %.1f | ", scores[a].family.c_str(), seeds.c_str(), frames,
                         mm(sum / count), mm(percentile(means, 0.95)));
    out += worst_scene ? printf_string("%u: %.1f", worst_scene->seed, mm(worst_scene->ev.node.mean)) : std::string("—");
    out += " | ";
    out += worst_frame
               ? printf_string("%u/%d: %.1f", worst_frame->seed, worst_frame->worst_frame, mm(worst_frame->worst_error))
               : std::string("—");
    out += printf_string(" | %d | %d | %d | %.1f | %.1f | %.1f | %d | %d | ", lost, broken, flips, mm(slip / count),
                         mm(curve / count), mm(worst_p95), lost_held, held_frames);
    out += worst_held >= 0 ? printf_string("%.1f |\n", mm(worst_held)) : std::string("— |\n");
    a = b;
  }
  return out;
}

std::string per_scene_table(const std::vector<FamilySceneScore>& scores) {
  std::string out = table_header(
      {"family", "seed", "rope", "frames", "excluded", "mean mm", "p95 mm", "max mm", "worst frame (frame: mm)",
       "statuses (T/O/L)", "LOST in view", "T/O over 50 mm", "flips", "slip mm", "curve mm"},
      "lrlrrrrrllrrrrr");
  for (const FamilySceneScore& s : scores) {
    out += printf_string("| %s | %u | %.3f m, r %.1f mm | %d | %d | ", s.family.c_str(), s.seed, s.rope_length,
                         mm(s.rope_radius), s.ev.matched_frames, s.ev.excluded_frames);
    out += scored_any(s) ? printf_string("%.1f | %.1f | %.1f | %d: %.1f", mm(s.ev.node.mean), mm(s.ev.node.p95),
                                         mm(s.ev.node.max), s.worst_frame, mm(s.worst_error))
                         : std::string("— | — | — | —");
    out += printf_string(" | %d/%d/%d | %d | %d | %d | %.1f | %.1f |\n", s.status_counts[2], s.status_counts[3],
                         s.status_counts[4], s.lost_in_view, s.broken_promises, s.ev.order_flips, mm(s.ev.slip.mean),
                         mm(s.ev.curve.mean));
  }
  return out;
}

std::string per_frame_table(const std::vector<FamilySceneScore>& scores) {
  std::string out =
      table_header({"family", "seed", "frame", "status", "hidden", "scored", "node error mm", "registered mm",
                    "sim - registered mm", "fastest node m/s", "unseen", "on empty table", "held point mm", "message"},
                   "lrrlrlrrrrrrrl");
  const auto value = [](double v, double scale) { return v < 0 ? std::string("—") : printf_string("%.1f", scale * v); };
  const auto share = [](double v) { return v < 0 ? std::string("—") : printf_string("%.2f", v); };
  for (const FamilySceneScore& s : scores)
    for (const FamilyFrame& f : s.per_frame)
      out += printf_string("| %s | %u | %d | %s | %.2f | %s | ", s.family.c_str(), s.seed, f.frame,
                           tracker::to_string(static_cast<tracker::TrackingStatus>(f.status)), f.occluded,
                           f.scored                        ? "yes"
                           : f.frame < s.background_frames ? "background"
                           : f.present                     ? "no"
                                                           : "out of view") +
             value(f.error, 1e3) + " | " + value(f.registered_error, 1e3) + " | " + value(f.sim_registered, 1e3) +
             " | " + value(f.speed, 1.0) + " | " + share(f.unseen) + " | " + share(f.on_empty_table) + " | " +
             value(f.held, 1e3) + " | " + f.message + " |\n";
  return out;
}

}  // namespace ropetrack::offline
