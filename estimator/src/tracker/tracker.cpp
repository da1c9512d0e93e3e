#include "ropetrack/estimator/tracker/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <new>
#include <optional>
#include <stdexcept>

#include "ropetrack/estimator/polyline.hpp"
#include "ropetrack/estimator/statistics.hpp"
#include "ropetrack/estimator/registration/postprocess.hpp"

namespace ropetrack::tracker {

namespace {

// Fixed choices of the tracker, not options: each was measured where it is used.
/// A track lost sooner than this after it began does not orient the next initialisation.
constexpr int kTrustedTrackFrames = 15;
/// An end seen on this many frames in a row is an end: one frame's can be a gap in the cloud.
constexpr int kEndSeenFrames = 5;
/// Nodes either side of a hidden piece whose motion makes the piece stale (drop_moved_history).
constexpr Eigen::Index kStaleWindowNodes = 8;
/// The rope's height is its nodes' 90th percentile: a rope lifted by hands, not a few noisy nodes.
constexpr double kHeightPercentile = 0.9;
/// A suspended simulation restarts below this share of tracking.sim_max_height (hysteresis).
constexpr double kResumeHeightShare = 0.5;
/// A held, pinned registration replaces a contradicted simulated state when this share of it is seen.
constexpr double kHeldRestartSeenShare = 0.75;
/// The colour hint comes after this much frame time without rope colour, surveyed again this often.
constexpr int64_t kColourHintAfterUs = 3'000'000, kColourResurveyUs = 1'000'000;

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Stage timing is the one use of a clock in the estimator: durations are reported, never used in
// a decision, so the state stays deterministic.
struct StageTimer : perception::FrontEndStageHook {
  std::array<Clock::time_point, 4> start{};
  std::array<double, 4> ms{};
  void begin(int s) override { start[static_cast<size_t>(s)] = Clock::now(); }
  void end(int s) override { ms[static_cast<size_t>(s)] = ms_since(start[static_cast<size_t>(s)]); }
};

bool all_finite(const Eigen::MatrixX3d& m) { return m.allFinite() && m.rows() > 0; }

// 1 for each node with an observed (not recovered) cloud point within `radius`.
std::vector<uint8_t> node_visibility(const Eigen::MatrixX3d& nodes, const Eigen::MatrixX3d& cloud,
                                     const std::vector<uint8_t>& observed, double radius) {
  std::vector<uint8_t> visible(static_cast<size_t>(nodes.rows()), 0);
  const double r2 = radius * radius;
  for (Eigen::Index i = 0; i < nodes.rows(); ++i) {
    for (Eigen::Index p = 0; p < cloud.rows(); ++p) {
      if (observed[static_cast<size_t>(p)] && (cloud.row(p) - nodes.row(i)).squaredNorm() < r2) {
        visible[static_cast<size_t>(i)] = 1;
        break;
      }
    }
  }
  return visible;
}

// The tracked rope (the sim targets) of the last frames, by front-end frame number: where the rope
// was when a recovered pixel was last seen.
class StateHistory {
 public:
  static constexpr size_t kCapacity = 300;  // 10 s at 30 Hz; older pixels use the oldest state

  void clear() { states_.clear(); }
  void push(int64_t frame, const Eigen::MatrixX3d& nodes) {
    if (states_.size() == kCapacity) states_.pop_front();
    states_.push_back({frame, nodes});
  }
  /// Index of the newest state at or before `frame` (the oldest if all are later); -1 if empty.
  int index_at(int64_t frame) const {
    if (states_.empty()) return -1;
    auto it =
        std::upper_bound(states_.begin(), states_.end(), frame, [](int64_t f, const Entry& e) { return f < e.frame; });
    return it == states_.begin() ? 0 : static_cast<int>(it - states_.begin()) - 1;
  }
  const Eigen::MatrixX3d& nodes(int index) const { return states_[static_cast<size_t>(index)].nodes; }
  int size() const { return static_cast<int>(states_.size()); }

 private:
  struct Entry {
    int64_t frame;
    Eigen::MatrixX3d nodes;
  };
  std::deque<Entry> states_;
};

Eigen::MatrixX3d extend_ends_to_length(const Eigen::MatrixX3d& nodes, double length) {
  // A re-initialisation sees 90-100 % of a rope whose length is known; the rest is hidden at its
  // ends (hands, the image border). Both ends are continued straight along their last two
  // segments' direction by half the difference each, so that the simulated rope (of the known
  // length) fits the nodes; end anchoring and the registration correct the split later.
  const double missing = length - registration::polyline_length(nodes);
  const Eigen::Index n = nodes.rows();
  if (!(missing > 1e-4) || n < 4) return nodes;
  auto direction = [&](Eigen::Index end, Eigen::Index inward) {
    const Eigen::Index k = std::min<Eigen::Index>(std::max<Eigen::Index>(2, n / 30), n - 1);
    const Eigen::Vector3d d = nodes.row(end) - nodes.row(end + inward * k);
    return d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
  };
  Eigen::MatrixX3d extended(n + 2, 3);
  extended.row(0) = nodes.row(0) + 0.5 * missing * direction(0, 1).transpose();
  extended.middleRows(1, n) = nodes;
  extended.row(n + 1) = nodes.row(n - 1) + 0.5 * missing * direction(n - 1, -1).transpose();
  Eigen::MatrixX3d out = registration::resample_equal_arc_length(extended, static_cast<int>(n));
  return out.rows() == n && all_finite(out) ? out : nodes;
}

}  // namespace

class Tracker::Impl {
 public:
  explicit Impl(const TrackerConfig& config)
      : config_(config), front_(config.perception), registration_(registration_options(config)) {}

  TrackResult step(const RgbdFrame& frame);
  void reset() {
    front_.reset();
    drop_state();
    lost_nodes_.resize(0, 3);
    counters_ = {};
    grasp_.clear();
    phase_ = Phase::kCapturingBackground;
    status_ = TrackingStatus::kCapturingBackground;
  }
  const TrackerConfig& config() const { return config_; }

 private:
  /// The track's phase. Only transition() changes it (and reset(), back to the start).
  enum class Phase : uint8_t {
    kCapturingBackground,  ///< the front end averages the background; no state
    kAcquiring,  ///< no state: waiting for a rope-like cloud (INITIALIZING; after a loss, LOST)
    kTracking,  ///< a state follows the rope
  };
  /// What one frame's steps did to the track: the input of transition().
  enum class FrameOutcome : uint8_t {
    kBackground,  ///< the front end is still capturing the background
    kSkipped,  ///< the frame had no usable data; a state is republished with no node seen
    kWaiting,  ///< no state, and none could be made from this frame
    kInitialized,  ///< a state was made from this frame's cloud
    kTracked,  ///< the state followed this frame (well registered, or a tolerated bad frame)
    kContradicted,  ///< the state is published, but the image contradicts it
    kLost,  ///< the state was dropped
  };
  /// The one place the phase and the published status are decided, from the frame's outcome.
  TrackingStatus transition(FrameOutcome outcome, const TrackResult& r);
  bool has_state() const { return phase_ == Phase::kTracking; }
  bool initialized_once() const { return counters_.initializations > 0; }
  void note(TrackResult& r, TrackEvent event) {
    r.events.push_back(event);
    ++counters_.events[static_cast<size_t>(event)];
  }

  // The steps of a frame, in order (step()). Each returns what happened.
  /// No usable data in the frame: with a state, a bad frame like an unexplained one (the last
  /// state republished with no node seen; lost after tracking.lost_frames).
  FrameOutcome skip_frame(TrackResult& r);
  /// No state: make one from the cloud if it holds the rope (try_initialize).
  FrameOutcome acquire(const RgbdFrame& frame, const perception::FrontEndResult& fe, const Eigen::MatrixX3d& cloud,
                       TrackResult& r);
  /// A state: register the cloud from it, simulate, weigh the published state against the image.
  FrameOutcome follow(const RgbdFrame& frame, const perception::FrontEndResult& fe, const Eigen::MatrixX3d& cloud,
                      TrackResult& r, double& registration_ms, double& simulation_ms);

  void drop_state() {
    // The state at a loss orients the next initialisation. A track lost again soon after it began
    // (a re-initialisation on a rope still moving) is not trusted to: the older state stays.
    if (has_state() && (good_frames_ >= kTrustedTrackFrames || lost_nodes_.rows() == 0)) lost_nodes_ = registered_;
    sim_.reset();
    bad_frames_ = 0;
    contradicted_run_ = 0;
    history_.clear();
  }
  /// The grippers of `frame` against the prior (docs/design.md, "Grippers"): attachments made and
  /// released (events), this frame's pins, and the prior carried to the held points.
  Eigen::MatrixX3d hold(const RgbdFrame& frame, const Eigen::MatrixX3d& prior, TrackResult& r);
  struct GatedCloud;
  /// The share of `nodes` with points seen this frame near them.
  double seen_share(const Eigen::MatrixX3d& nodes, const GatedCloud& gated) const;
  void drop_moved_history(const RgbdFrame& frame, const Eigen::MatrixX3d& cloud, const std::vector<uint8_t>& observed);
  /// A state from `cloud`, or the reason for none in r.diagnosis.
  bool try_initialize(const Eigen::MatrixX3d& cloud, TrackResult& r);
  void fill_state(TrackResult& r, const Eigen::MatrixX3d& cloud, const std::vector<uint8_t>& observed);
  Eigen::MatrixX3d prior_nodes() const;
  int sim_nodes() const { return sim_links_ + 1; }
  // The registration as the tracker runs it: the cloud is corrected for the rope's radius before
  // registration (TrackingExperiments::radius_correction), so SPR's own surface offset is off, and
  // the refinement's length is the rope's (0: estimated at initialisation).
  static registration::RegistrationOptions registration_options(const TrackerConfig& config) {
    registration::RegistrationOptions r = config.registration;
    r.spr.surface_offset = 0.0;
    r.postprocess.rope_length = config.rope.length;
    return r;
  }
  /// A simulated rope on the registration's targets; false (and why in `report`) when none can be
  /// made. Out of memory is thrown on, like everywhere else.
  bool make_simulation(SimulationReport& report);
  double high_height(const Eigen::MatrixX3d& points) const;
  void follow_lifted_rope(TrackResult& r);
  struct GatedCloud {
    Eigen::MatrixX3d points;
    std::vector<uint8_t> observed;  // 1: seen this frame, 0: recovered from history
    std::vector<int> outside_seen;  // cloud indices of the seen points beyond the gate
    int seen_total = 0;  // seen points in the whole cloud
  };
  Eigen::MatrixX3d correct_radius(const Eigen::MatrixX3d& surface) const;
  GatedCloud gate(const Eigen::MatrixX3d& cloud, const std::vector<uint8_t>& recovered,
                  const Eigen::MatrixX3d& prior) const;
  /// The registered nodes for this frame (true), or the problem in r.diagnosis (false).
  bool register_frame(const RgbdFrame& frame, const perception::FrontEndResult& fe, const GatedCloud& gated,
                      const Eigen::MatrixX3d& prior, TrackResult& r);
  bool assess_fit(const Eigen::MatrixX3d& gated, const Eigen::MatrixX3d& nodes, FrameDiagnosis& diagnosis) const;
  void prune_recovered(const RgbdFrame& frame, const perception::FrontEndResult& fe, const GatedCloud& gated);
  std::vector<bool> supported_nodes(const Eigen::MatrixX3d& gated) const;
  TrackingStatus classify(const TrackResult& r) const;
  /// Steps the simulated rope towards this frame's targets and guards it (guard_simulation).
  void simulate(const RgbdFrame& frame, const GatedCloud& gated, bool registered, TrackResult& r);
  void guard_simulation(TrackResult& r, bool registered);
  StateEvidence weigh_evidence(const RgbdFrame& frame, const Eigen::MatrixX3d& nodes, const GatedCloud& gated) const;
  bool rope_elsewhere(const Eigen::MatrixX3d& cloud, const GatedCloud& gated) const;
  /// The published state against the image (docs/design.md, "A state the image contradicts").
  FrameOutcome judge(const RgbdFrame& frame, const perception::FrontEndResult& fe, const Eigen::MatrixX3d& cloud,
                     const GatedCloud& gated, bool registered, TrackResult& r);
  FrameOutcome restart_from_cloud(TrackResult& r, const RgbdFrame& frame, const Eigen::MatrixX3d& cloud,
                                  const std::vector<uint8_t>& recovered);

  TrackerConfig config_;
  perception::PerceptionFrontEnd front_;
  registration::RopeRegistration registration_;
  Phase phase_ = Phase::kCapturingBackground;
  TrackingStatus status_ = TrackingStatus::kCapturingBackground;  // of the last frame (transition())
  std::optional<simulation::RopeSim> sim_;
  bool sim_available_ = true;
  double rope_length_ = 0;
  int sim_links_ =
      config_.simulation.num_links;  // links of the simulated rope (simulation.num_links, or fewer for a short rope)
  int bad_frames_ = 0;
  int good_frames_ = 0;  // well-registered frames since the last initialisation
  Eigen::MatrixX3d registered_;  // N registered nodes (last good frame)
  Eigen::MatrixX3d lost_nodes_;  // the state when the rope was lost (orients a re-initialisation)
  Eigen::MatrixX3d targets_;  // sim_nodes() targets (resampled registration)
  Eigen::MatrixX3d velocities_;  // when the sim is off: finite differences of the state
  int64_t last_utime_ = 0;
  int64_t front_frames_ = 0;  // frames through the recovery (the clock of its pixel ages)
  StateHistory history_;  // targets_ of the last frames, by front_frames_
  bool end_seen_ = false;  // an end of the rope was seen since the last initialisation ...
  int end_seen_frames_ = 0;  // ... on this many frames in a row
  double anchor_ms_ = 0;
  TrackCounters counters_;
  int contradicted_run_ = 0;  // contradicted frames in a row
  GraspTracker grasp_{config_.tracking.grasp};
  std::vector<registration::PointPin> pins_;  // this frame's held points on the N registration nodes
  int64_t rope_colour_utime_ = -1;  // last frame with enough rope colour, or the first without a state
  std::optional<ColourHint> colour_hint_;
  int64_t colour_survey_utime_ = 0;
  /// Sets r.colour_hint once no state and no rope colour have lasted a few seconds (frame time).
  void hint_colour(const RgbdFrame& frame, const perception::FrontEndResult& fe, TrackResult& r);
};

void Tracker::Impl::hint_colour(const RgbdFrame& frame, const perception::FrontEndResult& fe, TrackResult& r) {
  // A rope of a colour the segmentation does not take would leave the tracker INITIALIZING with
  // nothing to say; after kColourHintAfterUs of frame time it says what it sees instead. Frame
  // time, not a clock, so a replay is deterministic.
  const bool without_colour = !has_state() && fe.cloud.points.rows() < config_.tracking.min_points;
  if (!without_colour || rope_colour_utime_ < 0) {
    rope_colour_utime_ = frame.utime;
    colour_hint_.reset();
    return;
  }
  const int64_t since = frame.utime - rope_colour_utime_;
  if (since < kColourHintAfterUs) return;
  if (!colour_hint_ || frame.utime - colour_survey_utime_ >= kColourResurveyUs) {
    if (!colour_hint_) note(r, TrackEvent::kNoRopeColour);
    colour_hint_ = ColourHint{};
    colour_hint_->survey = perception::survey_colours(frame.bgr, front_.background().raw_foreground(),
                                                      front_.rope_mask(), config_.perception.segmentation);
    colour_survey_utime_ = frame.utime;
  }
  colour_hint_->seconds = static_cast<double>(since) * 1e-6;
  r.colour_hint = colour_hint_;
}

double Tracker::Impl::seen_share(const Eigen::MatrixX3d& nodes, const GatedCloud& gated) const {
  const std::vector<uint8_t> seen =
      node_visibility(nodes, gated.points, gated.observed, config_.tracking.visibility_radius);
  return seen.empty() ? 0.0
                      : static_cast<double>(std::count(seen.begin(), seen.end(), 1)) / static_cast<double>(seen.size());
}

Eigen::MatrixX3d Tracker::Impl::hold(const RgbdFrame& frame, const Eigen::MatrixX3d& prior, TrackResult& r) {
  const GraspTracker::Changes changes = grasp_.update(frame.grippers, prior);
  for (size_t i = 0; i < changes.released.size(); ++i) note(r, TrackEvent::kGripperReleased);
  for (size_t i = 0; i < changes.attached.size(); ++i) note(r, TrackEvent::kGripperAttached);
  pins_ = grasp_.pins(prior.rows());
  return grasp_.carry(prior);
}

void Tracker::Impl::drop_moved_history(const RgbdFrame& frame, const Eigen::MatrixX3d& cloud,
                                       const std::vector<uint8_t>& observed) {
  // A hidden piece is a snapshot of the rope when it was last seen. If the rope seen along it has
  // moved away since, by more than stale_motion, the hidden part has moved too (a rope is one
  // body): the snapshot is stale. "Moved" is measured on the nodes visible now (observed points
  // near them) within kStaleWindowNodes nodes of the piece: the distance from where such a node was then to
  // the rope now. That distance ignores sliding along the rope (a node's place on it drifts) and
  // counts only a change of shape. The visible nodes right beside the piece are pulled towards it
  // by the registration, so the largest motion in the window counts.
  // (Needed where the image cannot tell: a rope sliding out from under a still occluder, seen
  // obliquely, lies a few pixels beside its old place and still touches it.)
  const auto& t = config_.tracking;
  const Eigen::Index n = targets_.rows();
  const std::vector<uint8_t> visible = node_visibility(targets_, cloud, observed, t.visibility_radius);
  const PolylineDistance to_rope_now(targets_);
  // Per history entry (the pixels of one piece share a few ages): how far each node visible now
  // has moved since (-1: not visible now).
  std::vector<Eigen::VectorXd> moved(static_cast<size_t>(history_.size()));
  auto moved_since = [&](int index) -> const Eigen::VectorXd& {
    Eigen::VectorXd& m = moved[static_cast<size_t>(index)];
    if (m.size() != 0) return m;
    const Eigen::MatrixX3d& then = history_.nodes(index);
    m = Eigen::VectorXd::Constant(n, -1.0);
    if (then.rows() != n) return m;
    for (Eigen::Index i = 0; i < n; ++i)
      if (visible[static_cast<size_t>(i)]) m(i) = to_rope_now(then.row(i).transpose());
    return m;
  };
  front_.recovery().drop_recovered_if(frame.intrinsics, [&](const Eigen::Vector3d& p, int age) {
    const int index = history_.index_at(front_frames_ - age);
    if (index < 0) return false;
    Eigen::Index nearest = 0;
    (history_.nodes(index).rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&nearest);
    const Eigen::VectorXd& m = moved_since(index);
    const Eigen::Index from = std::max<Eigen::Index>(0, nearest - kStaleWindowNodes);
    const Eigen::Index to = std::min<Eigen::Index>(n - 1, nearest + kStaleWindowNodes);
    return m.segment(from, to - from + 1).maxCoeff() > t.stale_motion;
  });
}

Eigen::MatrixX3d Tracker::Impl::prior_nodes() const {
  if (sim_) return registration::resample_equal_arc_length(sim_->nodes(), config_.tracking.num_nodes);
  return registered_;
}

double Tracker::Impl::high_height(const Eigen::MatrixX3d& points) const {
  const Eigen::Isometry3d& world = front_.table().camera_to_world;
  std::vector<double> height(static_cast<size_t>(points.rows()));
  for (Eigen::Index p = 0; p < points.rows(); ++p)
    height[static_cast<size_t>(p)] = (world * Eigen::Vector3d(points.row(p).transpose())).z();
  return percentile(height, kHeightPercentile);
}

void Tracker::Impl::follow_lifted_rope(TrackResult& r) {
  // The simulated rope lies on its table (docs/design.md, "A lifted rope"): a rope lifted and
  // carried by hands is not one it can follow (it lags and, partly on the table, can be thrown
  // off). While 10 % of the registered rope is higher than tracking.sim_max_height, the
  // registered nodes are published; the simulation restarts from them once the rope lies down.
  const double limit = config_.tracking.sim_max_height;
  if (limit <= 0 || !sim_available_ || !front_.table().valid) return;
  const double high = high_height(targets_);
  if (sim_ && high > limit) {
    sim_.reset();
    velocities_.setZero();
    note(r, TrackEvent::kSimulationSuspended);
  } else if (!sim_ && high < kResumeHeightShare * limit) {
    // A restart that fails is reported (and tried again next frame); that the rope has fewer
    // links than simulation.num_links was said when it was first made.
    SimulationReport restart;
    if (make_simulation(restart)) {
      note(r, TrackEvent::kSimulationResumed);
    } else {
      r.simulation = restart;
      note(r, TrackEvent::kSimulationUnavailable);
    }
  }
}

bool Tracker::Impl::try_initialize(const Eigen::MatrixX3d& cloud, TrackResult& r) {
  const auto& t = config_.tracking;
  FrameDiagnosis& why = r.diagnosis;
  if (cloud.rows() < t.init_min_points) {
    why.problem = FrameProblem::kTooFewPoints;
    why.points = cloud.rows();
    return false;
  }
  const std::vector<int> keep = rope_like_points(cloud, t.cluster_link, t.init_min_length, t.max_rope_width);
  if (static_cast<int>(keep.size()) < t.init_min_points) {
    why.problem = FrameProblem::kNoRopeLikeCluster;
    return false;
  }
  Eigen::MatrixX3d rope(static_cast<Eigen::Index>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) rope.row(static_cast<Eigen::Index>(i)) = cloud.row(keep[i]);
  const auto init = registration_.initialize(rope, t.num_nodes);
  if (init.status != registration::RegistrationStatus::kOk || !all_finite(init.nodes)) {
    why.problem = FrameProblem::kInitializationFailed;
    why.registration_status = init.status;
    return false;
  }
  // The cloud's geodesic extent runs over the end caps (the surface reaches one radius past the
  // centreline's ends), so an estimated length is one diameter long.
  const double seen_length = std::max(init.length - 2.0 * config_.rope.radius, 0.5 * init.length);
  const TrackingExperiments& x = t.experimental;
  const bool known_rope = x.reinit_keeps_rope && initialized_once() && rope_length_ > 0;
  if (known_rope) {
    // A re-initialisation is of the rope already measured: its length stays, and only a view of
    // (nearly) all of it starts the track again; a part would be stretched over the whole length.
    if (seen_length < t.reinit_min_fraction * rope_length_) {
      why.problem = FrameProblem::kPartOfRope;
      why.length = seen_length;
      why.rope_length = rope_length_;
      return false;
    }
    // Optionally (off by default) a rope still in the air waits until it lies on the table; by
    // default it is re-initialised in the air and followed without the simulation
    // (follow_lifted_rope).
    if (x.reinit_max_height > 0 && front_.table().valid) {
      const double high = high_height(rope);
      if (high > x.reinit_max_height) {
        why.problem = FrameProblem::kRopeInTheAir;
        why.height = high;
        return false;
      }
    }
  } else {
    rope_length_ = config_.rope.length > 0 ? config_.rope.length : seen_length;
    // The simulated rope's links must be at least one diameter long (capsules): a rope too short
    // for simulation.num_links gets fewer links (SimulationProblem::kFewerLinks).
    sim_links_ = config_.simulation.num_links;
    if (2.0 * config_.rope.radius * sim_links_ > rope_length_) {
      sim_links_ = std::max(2, static_cast<int>(std::floor(rope_length_ / (2.0 * config_.rope.radius))));
    }
  }
  registered_ = known_rope ? extend_ends_to_length(init.nodes, rope_length_) : init.nodes;
  // Which end is node 0 is arbitrary for a fresh initialisation; after a loss keep the old
  // convention, so consumers see no flip: node 0 goes to the end nearer to where node 0 was (the
  // ends' places, not the whole shape, which may have changed while the rope was lost).
  if (lost_nodes_.rows() == registered_.rows()) {
    const Eigen::Index last = registered_.rows() - 1;
    double keep = 0, swap = 0;
    if (x.reinit_match_ends) {
      keep = (registered_.row(0) - lost_nodes_.row(0)).norm() + (registered_.row(last) - lost_nodes_.row(last)).norm();
      swap = (registered_.row(0) - lost_nodes_.row(last)).norm() + (registered_.row(last) - lost_nodes_.row(0)).norm();
    } else {
      keep = (registered_ - lost_nodes_).rowwise().norm().mean();
      swap = (registered_.colwise().reverse() - lost_nodes_).rowwise().norm().mean();
    }
    if (swap < keep) registered_ = registered_.colwise().reverse().eval();
  }
  targets_ = registration::resample_equal_arc_length(registered_, sim_nodes());
  velocities_ = Eigen::MatrixX3d::Zero(targets_.rows(), 3);
  sim_.reset();
  sim_available_ = t.simulation_enabled && front_.table().valid;
  if (sim_available_ && !make_simulation(r.simulation)) {
    sim_available_ = false;
    note(r, TrackEvent::kSimulationUnavailable);
  }
  follow_lifted_rope(r);
  if (initialized_once()) note(r, TrackEvent::kReinitialized);
  ++counters_.initializations;
  bad_frames_ = 0;
  good_frames_ = 0;
  contradicted_run_ = 0;
  end_seen_ = false;
  end_seen_frames_ = 0;
  return true;
}

Tracker::Impl::FrameOutcome Tracker::Impl::skip_frame(TrackResult& r) {
  if (!has_state()) return FrameOutcome::kSkipped;
  if (++bad_frames_ >= config_.tracking.lost_frames) {
    drop_state();
    note(r, TrackEvent::kTrackLost);
    return FrameOutcome::kLost;
  }
  fill_state(r, Eigen::MatrixX3d(0, 3), {});
  std::fill(r.node_visible.begin(), r.node_visible.end(), 0);
  return FrameOutcome::kSkipped;
}

bool Tracker::Impl::make_simulation(SimulationReport& report) {
  auto sim_options = config_.simulation;
  sim_options.rope_length = rope_length_;
  sim_options.radius = config_.rope.radius;
  sim_options.num_links = sim_links_;
  std::string why;
  if (!sim_options.is_valid(&why)) {
    report.problem = SimulationProblem::kInvalidForRope;
    report.detail = why;
    return false;
  }
  if (sim_links_ != config_.simulation.num_links) {
    report.problem = SimulationProblem::kFewerLinks;
    report.links = sim_links_;
  }
  try {
    sim_.emplace(sim_options, config_.controller, front_.table().camera_to_world);
    sim_->reset(targets_);
  } catch (const std::bad_alloc&) {
    sim_.reset();
    throw;  // out of memory is the process's to handle (ropetrackd exits 71), not a rope's
  } catch (const std::exception& e) {
    sim_.reset();
    report.problem = SimulationProblem::kCouldNotStart;
    report.detail = e.what();
    return false;
  }
  return true;
}

void Tracker::Impl::fill_state(TrackResult& r, const Eigen::MatrixX3d& cloud, const std::vector<uint8_t>& observed) {
  r.has_state = true;
  r.rope_length = rope_length_;
  r.registered_nodes = targets_;
  if (sim_) {
    // The simulated rope lags a hand that lifts or carries; a held point is where its gripper
    // is, so the published state is carried to it like the prior (docs/design.md, "Grippers").
    r.nodes = grasp_.attachments().empty() ? sim_->nodes() : grasp_.carry(sim_->nodes());
    r.velocities = sim_->node_velocities();
  } else {
    r.nodes = targets_;
    r.velocities = velocities_;
  }
  // Per-node visibility: an observed (not recovered) point near the published node.
  r.node_visible = node_visibility(r.nodes, cloud, observed, config_.tracking.visibility_radius);
  r.attachments = grasp_.attachments();
  for (Attachment& a : r.attachments)
    a.distance = (point_at_arc_fraction(r.nodes, a.arc_fraction) - a.gripper_position).norm();
}

Eigen::MatrixX3d Tracker::Impl::correct_radius(const Eigen::MatrixX3d& surface) const {
  // Surface → centreline: the camera sees the near half of the rope. For pixels spread evenly
  // across the rope's projected width, the surface lies r·cos θ nearer than the axis with
  // x = r·sin θ uniform, whose mean is r·π/4; push each point that far along its viewing ray.
  Eigen::MatrixX3d cloud = surface;
  if (config_.tracking.experimental.radius_correction && cloud.rows() > 0) {
    const double shift = config_.rope.radius * M_PI / 4.0;
    cloud += (cloud.rowwise().normalized() * shift).eval();
  }
  return cloud;
}

Tracker::Impl::GatedCloud Tracker::Impl::gate(const Eigen::MatrixX3d& cloud, const std::vector<uint8_t>& recovered,
                                              const Eigen::MatrixX3d& prior) const {
  // Only points near the prior take part (an object of the rope's colour elsewhere does not).
  const double gate2 = config_.tracking.gate_distance * config_.tracking.gate_distance;
  std::vector<int> index;
  index.reserve(static_cast<size_t>(cloud.rows()));
  GatedCloud g;
  for (Eigen::Index p = 0; p < cloud.rows(); ++p) {
    const bool seen = !recovered[static_cast<size_t>(p)];
    g.seen_total += seen;
    if (((prior.rowwise() - cloud.row(p)).rowwise().squaredNorm().array() < gate2).any()) {
      index.push_back(static_cast<int>(p));
    } else if (seen) {
      g.outside_seen.push_back(static_cast<int>(p));
    }
  }
  g.points.resize(static_cast<Eigen::Index>(index.size()), 3);
  g.observed.resize(index.size());
  for (size_t i = 0; i < index.size(); ++i) {
    g.points.row(static_cast<Eigen::Index>(i)) = cloud.row(index[i]);
    g.observed[i] = !recovered[static_cast<size_t>(index[i])];
  }
  return g;
}

bool Tracker::Impl::assess_fit(const Eigen::MatrixX3d& gated, const Eigen::MatrixX3d& nodes,
                               FrameDiagnosis& diagnosis) const {
  // How well the registered rope explains the gated cloud: a bad frame when the mean distance, or
  // the fraction of points far from the rope, is too large.
  const auto& t = config_.tracking;
  double sum = 0;
  int far = 0;
  const PolylineDistance to_registered(nodes);
  for (Eigen::Index p = 0; p < gated.rows(); ++p) {
    const double d = to_registered(gated.row(p).transpose());
    sum += d;
    far += d > t.lost_distance;
  }
  const double mean = sum / static_cast<double>(gated.rows());
  const double far_fraction = far / static_cast<double>(gated.rows());
  if (mean > t.lost_distance || far_fraction > t.lost_unexplained_fraction) {
    diagnosis.problem = FrameProblem::kPoorFit;
    diagnosis.mean_distance = mean;
    return false;
  }
  return true;
}

void Tracker::Impl::prune_recovered(const RgbdFrame& frame, const perception::FrontEndResult& fe,
                                    const GatedCloud& gated) {
  // Close the loop on Algorithm 1: a hidden piece the registered rope no longer passes near (the
  // rope slid out from under a still occluder) is stale history, not rope.
  const auto& t = config_.tracking;
  if (fe.counts.recovered == 0) return;  // nothing hidden: nothing to prune
  if (t.prune_distance > 0) {
    const double limit = t.prune_distance + config_.rope.radius;
    const PolylineDistance to_rope(registered_);
    front_.recovery().drop_recovered_if(frame.intrinsics,
                                        [&](const Eigen::Vector3d& p, int) { return to_rope(p) > limit; });
  }
  if (t.stale_motion > 0) drop_moved_history(frame, gated.points, gated.observed);
}

std::vector<bool> Tracker::Impl::supported_nodes(const Eigen::MatrixX3d& gated) const {
  // Nodes with cloud support (observed or recovered) drive the sim; the others follow physics.
  std::vector<bool> valid(static_cast<size_t>(targets_.rows()), false);
  const double sup2 = config_.tracking.support_radius * config_.tracking.support_radius;
  for (Eigen::Index i = 0; i < targets_.rows(); ++i) {
    valid[static_cast<size_t>(i)] = ((gated.rowwise() - targets_.row(i)).rowwise().squaredNorm().array() < sup2).any();
  }
  return valid;
}

TrackingStatus Tracker::Impl::classify(const TrackResult& r) const {
  const auto unseen = std::count(r.node_visible.begin(), r.node_visible.end(), 0);
  return unseen > config_.tracking.occluded_fraction * static_cast<double>(r.node_visible.size())
             ? TrackingStatus::kOccluded
             : TrackingStatus::kTracking;
}

bool Tracker::Impl::register_frame(const RgbdFrame& frame, const perception::FrontEndResult& fe,
                                   const GatedCloud& gated, const Eigen::MatrixX3d& prior, TrackResult& r) {
  const TrackingExperiments& x = config_.tracking.experimental;
  if (gated.points.rows() < config_.tracking.min_points) {
    r.diagnosis.problem = FrameProblem::kRopeNotSeen;
    r.diagnosis.points = gated.points.rows();
    return false;
  }
  ImageEvidence image;
  image.rope_mask = &front_.rope_mask();
  image.raw_foreground = &front_.background().raw_foreground();
  image.intrinsics = frame.intrinsics;
  if (front_.table().valid) {
    image.camera_to_table = &front_.table().camera_to_world;
    image.rest_height = config_.rope.radius;
  }
  registration::SprVisibility visibility;
  if (x.hidden_node_mask) {
    visibility.seen_points = gated.observed;
    visibility.hidden_nodes.resize(static_cast<size_t>(prior.rows()));
    for (Eigen::Index i = 0; i < prior.rows(); ++i)
      visibility.hidden_nodes[static_cast<size_t>(i)] = image.at(prior.row(i).transpose()) == PixelEvidence::kHidden;
    // A gripper's volume hides what is under it, whatever the masks say.
    if (!grasp_.attachments().empty()) {
      const std::vector<uint8_t> under = grasp_.hidden_by_holding(prior);
      for (size_t i = 0; i < under.size(); ++i) visibility.hidden_nodes[i] |= under[i];
    }
  }
  const auto reg = registration_.register_frame(
      gated.points, prior, rope_length_, x.hidden_node_mask ? &visibility : nullptr, pins_.empty() ? nullptr : &pins_);
  if (reg.status != registration::RegistrationStatus::kOk || !all_finite(reg.nodes)) {
    r.diagnosis.problem = FrameProblem::kRegistrationFailed;
    r.diagnosis.registration_status = reg.status;
    return false;
  }
  if (!assess_fit(gated.points, reg.nodes, r.diagnosis)) return false;
  registered_ = reg.nodes;
  const auto t_anchor = Clock::now();
  // With neither end seen the prior's places along the rope are kept, once an end seen since the
  // (re-)initialisation has anchored them: a rope re-initialised with both ends under the hands
  // split its hidden length by a guess, which a hold would keep (docs/design.md, "Sliding along
  // the rope").
  // Also with a point held. On seeds 1-8 with grippers, skipping the anchoring then gave drag
  // 2.1 -> 2.9 mm and fold 3.3 -> 4.4 mm; skipping only its slide, fold 3.0 mm but 201 LOST
  // frames in view instead of 132.
  const auto& anchor = config_.tracking.end_anchor;
  r.end_slide = anchor_ends(registered_, gated.points, image, anchor, end_seen_ ? &prior : nullptr);
  if (r.end_slide.held) {
    note(r, TrackEvent::kEndsHeld);
  } else if (r.end_slide.slide != 0) {
    note(r, TrackEvent::kEndSlid);
  }
  end_seen_frames_ = r.end_slide.first_seen || r.end_slide.last_seen ? end_seen_frames_ + 1 : 0;
  end_seen_ = end_seen_ || end_seen_frames_ >= kEndSeenFrames;
  anchor_ms_ = ms_since(t_anchor);
  const Eigen::MatrixX3d new_targets = registration::resample_equal_arc_length(registered_, sim_nodes());
  if (!sim_ && last_utime_ != 0 && frame.utime > last_utime_) {
    velocities_ = (new_targets - targets_) / (static_cast<double>(frame.utime - last_utime_) * 1e-6);
  }
  targets_ = new_targets;
  prune_recovered(frame, fe, gated);
  return true;
}

TrackResult Tracker::Impl::step(const RgbdFrame& frame) {
  const auto t_start = Clock::now();
  TrackResult r;
  r.utime = frame.utime;
  r.sequence = frame.sequence;
  StageTimer timer;
  anchor_ms_ = 0;
  perception::FrontEndResult fe = front_.process(frame, &timer);
  for (size_t s = 0; s < 4; ++s) r.timings.push_back({perception::kFrontEndStageNames[s], timer.ms[s]});
  r.table = front_.table();
  double registration_ms = 0, simulation_ms = 0;
  auto finish = [&](FrameOutcome outcome) {
    r.timings.push_back({"registration", registration_ms - anchor_ms_});
    r.timings.push_back({"end_anchor", anchor_ms_});
    r.timings.push_back({"simulation", simulation_ms});
    r.timings.push_back({"total", ms_since(t_start)});
    r.status = status_ = transition(outcome, r);
    r.counters = counters_;
    return r;
  };

  r.diagnosis.front_end_status = fe.status;
  switch (fe.status) {
    case perception::FrontEndStatus::kCapturingBackground:
    case perception::FrontEndStatus::kBackgroundRejected:
      r.diagnosis.problem = FrameProblem::kCapturingBackground;
      r.diagnosis.front_end_detail = fe.message;
      return finish(FrameOutcome::kBackground);
    case perception::FrontEndStatus::kBadFrame:
    case perception::FrontEndStatus::kSizeMismatch:
    case perception::FrontEndStatus::kNoValidDepth:
      r.diagnosis.problem = FrameProblem::kFrontEndRefused;
      r.diagnosis.front_end_detail = fe.message;
      return finish(skip_frame(r));
    case perception::FrontEndStatus::kOk: break;
  }
  if (last_utime_ != 0 && frame.utime <= last_utime_) {
    // A source whose clock went backwards (or repeats a frame): the frame is not used, so the
    // simulation never steps back in time.
    r.diagnosis.problem = FrameProblem::kFrameTimeNotAfter;
    r.diagnosis.previous_utime = last_utime_;
    return finish(skip_frame(r));
  }
  ++front_frames_;  // the recovery aged its pixels by one frame

  const Eigen::MatrixX3d cloud = correct_radius(fe.cloud.points);
  r.cloud = fe.cloud;
  r.cloud.points = cloud;
  hint_colour(frame, fe, r);
  if (!has_state()) {
    const auto t_reg = Clock::now();
    const FrameOutcome outcome = acquire(frame, fe, cloud, r);
    registration_ms = ms_since(t_reg);
    return finish(outcome);
  }
  return finish(follow(frame, fe, cloud, r, registration_ms, simulation_ms));
}

TrackingStatus Tracker::Impl::transition(FrameOutcome outcome, const TrackResult& r) {
  const TrackingStatus acquiring = initialized_once() ? TrackingStatus::kLost : TrackingStatus::kInitializing;
  switch (outcome) {
    case FrameOutcome::kBackground:
      phase_ = Phase::kCapturingBackground;  // the front end captures only before the first state
      return TrackingStatus::kCapturingBackground;
    case FrameOutcome::kSkipped:
      switch (phase_) {
        case Phase::kCapturingBackground: return TrackingStatus::kCapturingBackground;
        case Phase::kAcquiring: return acquiring;
        case Phase::kTracking: return TrackingStatus::kOccluded;  // republished, no node seen
      }
      break;
    case FrameOutcome::kWaiting: phase_ = Phase::kAcquiring; return acquiring;
    case FrameOutcome::kInitialized:
    case FrameOutcome::kTracked: phase_ = Phase::kTracking; return classify(r);
    case FrameOutcome::kContradicted:
      // A state the image contradicts is not promised as TRACKING or OCCLUDED (docs/design.md,
      // "A state the image contradicts").
      phase_ = Phase::kTracking;
      return TrackingStatus::kLost;
    case FrameOutcome::kLost: phase_ = Phase::kAcquiring; return TrackingStatus::kLost;
  }
  return status_;
}

Tracker::Impl::FrameOutcome Tracker::Impl::acquire(const RgbdFrame& frame, const perception::FrontEndResult& fe,
                                                   const Eigen::MatrixX3d& cloud, TrackResult& r) {
  hold(frame, Eigen::MatrixX3d(0, 3), r);  // no state: grippers that open release, none attaches
  if (!try_initialize(cloud, r)) return FrameOutcome::kWaiting;
  std::vector<uint8_t> observed(static_cast<size_t>(cloud.rows()));
  for (size_t i = 0; i < observed.size(); ++i) observed[i] = !fe.cloud.recovered[i];
  fill_state(r, cloud, observed);
  history_.push(front_frames_, targets_);
  last_utime_ = frame.utime;
  return FrameOutcome::kInitialized;
}

Tracker::Impl::FrameOutcome Tracker::Impl::follow(const RgbdFrame& frame, const perception::FrontEndResult& fe,
                                                  const Eigen::MatrixX3d& cloud, TrackResult& r,
                                                  double& registration_ms, double& simulation_ms) {
  const auto t_reg = Clock::now();
  const Eigen::MatrixX3d prior = hold(frame, prior_nodes(), r);
  const GatedCloud gated = gate(cloud, fe.cloud.recovered, prior);
  const bool good = register_frame(frame, fe, gated, prior, r);
  registration_ms = ms_since(t_reg);
  bad_frames_ = good ? 0 : bad_frames_ + 1;
  good_frames_ += good ? 1 : 0;
  if (bad_frames_ >= config_.tracking.lost_frames) {
    drop_state();
    note(r, TrackEvent::kTrackLost);
    return FrameOutcome::kLost;
  }
  const auto t_sim = Clock::now();
  simulate(frame, gated, good, r);
  simulation_ms = ms_since(t_sim);
  last_utime_ = frame.utime;
  fill_state(r, gated.points, gated.observed);
  return judge(frame, fe, cloud, gated, good, r);
}

void Tracker::Impl::simulate(const RgbdFrame& frame, const GatedCloud& gated, bool registered, TrackResult& r) {
  if (registered) follow_lifted_rope(r);
  if (!sim_) {
    if (!registered) velocities_.setZero();
    return;
  }
  std::vector<bool> valid =
      registered ? supported_nodes(gated.points) : std::vector<bool>(static_cast<size_t>(targets_.rows()), false);
  // A held node follows its gripper at full gain, seen or not.
  if (registered)
    for (const Attachment& a : grasp_.attachments())
      valid[static_cast<size_t>(std::lround(a.arc_fraction * static_cast<double>(targets_.rows() - 1)))] = true;
  const simulation::SimStatus s = sim_->step(targets_, valid, frame.utime);
  if (!s.ok()) r.simulation.failed_step = s;
  guard_simulation(r, registered);
}

Tracker::Impl::FrameOutcome Tracker::Impl::judge(const RgbdFrame& frame, const perception::FrontEndResult& fe,
                                                 const Eigen::MatrixX3d& cloud, const GatedCloud& gated,
                                                 bool registered, TrackResult& r) {
  r.evidence = weigh_evidence(frame, r.nodes, gated);
  const auto& t = config_.tracking;
  auto is_contradicted = [&](const StateEvidence& e) {
    return e.free_fraction > t.contradicted_fraction ||
           (e.unexplained_fraction > t.unexplained_cloud_fraction && rope_elsewhere(cloud, gated));
  };
  bool contradicted = is_contradicted(r.evidence);
  if (contradicted && registered && sim_ && !grasp_.attachments().empty() &&
      seen_share(targets_, gated) >= kHeldRestartSeenShare &&
      !is_contradicted(weigh_evidence(frame, targets_, gated))) {
    // A hand that lifts or carries the rope it holds outruns the simulated rope on its table; the
    // registration, pinned to the gripper and seen for the most part, is not contradicted: the
    // simulation restarts from it (docs/design.md, "Grippers"), as the guard restarts one that
    // ran away. (Mostly hidden, under a board or a forearm, the registration is a guess too.)
    sim_->reset(targets_);
    note(r, TrackEvent::kSimulationRestarted);
    fill_state(r, gated.points, gated.observed);
    r.evidence = weigh_evidence(frame, r.nodes, gated);
    contradicted = is_contradicted(r.evidence);
  }
  if (contradicted) {
    // LOST, and after a few such frames the track starts again from the cloud.
    note(r, TrackEvent::kStateContradicted);
    if (++contradicted_run_ >= t.contradicted_frames) return restart_from_cloud(r, frame, cloud, fe.cloud.recovered);
    history_.push(front_frames_, targets_);
    return FrameOutcome::kContradicted;
  }
  contradicted_run_ = 0;
  history_.push(front_frames_, targets_);
  return FrameOutcome::kTracked;
}

void Tracker::Impl::guard_simulation(TrackResult& r, bool registered) {
  // The simulated rope is the published state and the next prior, so a state that is not
  // physical (a node faster than a hand moves a rope) or that has left this frame's registration
  // by more than the gate (the next frame's cloud would fall outside it) is never used: the
  // simulation restarts at rest on the registered nodes (docs/design.md, "The guard").
  const auto& t = config_.tracking;
  SimulationCheck& check = r.simulation_check;
  check.peak_speed = sim_->node_velocities().rowwise().norm().maxCoeff();
  check.divergence = registered && sim_->nodes().rows() == targets_.rows()
                         ? (sim_->nodes() - targets_).rowwise().norm().maxCoeff()
                         : 0.0;
  const bool finite = sim_->nodes().allFinite() && sim_->node_velocities().allFinite();
  if (finite && check.peak_speed <= t.max_node_speed && check.divergence <= t.gate_distance) return;
  sim_->reset(targets_);
  note(r, TrackEvent::kSimulationRestarted);
}

StateEvidence Tracker::Impl::weigh_evidence(const RgbdFrame& frame, const Eigen::MatrixX3d& nodes,
                                            const GatedCloud& gated) const {
  StateEvidence e;
  ImageEvidence image;
  image.rope_mask = &front_.rope_mask();
  image.raw_foreground = &front_.background().raw_foreground();
  image.intrinsics = frame.intrinsics;
  // Of all nodes: a node outside the image or without depth (kUnknown) is not evidence either way.
  // A node under a gripper is hidden by it, not evidence against the state.
  // (No vector is made on a frame without a held point.)
  const std::vector<uint8_t> under =
      grasp_.attachments().empty() ? std::vector<uint8_t>{} : grasp_.hidden_by_holding(nodes);
  int free = 0;
  for (Eigen::Index i = 0; i < nodes.rows(); ++i)
    free +=
        (under.empty() || !under[static_cast<size_t>(i)]) && image.at(nodes.row(i).transpose()) == PixelEvidence::kFree;
  e.free_fraction = nodes.rows() > 0 ? static_cast<double>(free) / static_cast<double>(nodes.rows()) : 0.0;
  e.unexplained_fraction =
      gated.seen_total > 0 ? static_cast<double>(gated.outside_seen.size()) / gated.seen_total : 0.0;
  return e;
}

bool Tracker::Impl::rope_elsewhere(const Eigen::MatrixX3d& cloud, const GatedCloud& gated) const {
  // The seen points beyond the gate hold a rope (not a rope-coloured box, which is too wide).
  const auto& t = config_.tracking;
  if (static_cast<int>(gated.outside_seen.size()) < t.init_min_points) return false;
  Eigen::MatrixX3d outside(static_cast<Eigen::Index>(gated.outside_seen.size()), 3);
  for (size_t i = 0; i < gated.outside_seen.size(); ++i)
    outside.row(static_cast<Eigen::Index>(i)) = cloud.row(gated.outside_seen[i]);
  return static_cast<int>(rope_like_points(outside, t.cluster_link, t.init_min_length, t.max_rope_width).size()) >=
         t.init_min_points;
}

Tracker::Impl::FrameOutcome Tracker::Impl::restart_from_cloud(TrackResult& r, const RgbdFrame& frame,
                                                              const Eigen::MatrixX3d& cloud,
                                                              const std::vector<uint8_t>& recovered) {
  // The contradicted state's hidden pieces are history of a rope that is not there: forgotten,
  // and the track starts again from what this frame sees.
  drop_state();
  front_.recovery().drop_recovered_if(frame.intrinsics, [](const Eigen::Vector3d&, int) { return true; });
  r.has_state = false;
  std::vector<int> seen;
  for (size_t i = 0; i < recovered.size(); ++i)
    if (!recovered[i]) seen.push_back(static_cast<int>(i));
  Eigen::MatrixX3d seen_cloud(static_cast<Eigen::Index>(seen.size()), 3);
  for (size_t i = 0; i < seen.size(); ++i) seen_cloud.row(static_cast<Eigen::Index>(i)) = cloud.row(seen[i]);
  if (!try_initialize(seen_cloud, r)) return FrameOutcome::kLost;
  fill_state(r, seen_cloud, std::vector<uint8_t>(seen.size(), 1));
  history_.push(front_frames_, targets_);
  return FrameOutcome::kInitialized;
}

Tracker::Tracker(const TrackerConfig& config) {
  std::string error;
  if (!config.is_valid(&error)) throw std::invalid_argument("tracker config: " + error);
  impl_ = std::make_unique<Impl>(config);
}
Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;
TrackResult Tracker::step(const RgbdFrame& frame) { return impl_->step(frame); }
void Tracker::reset() { impl_->reset(); }
const TrackerConfig& Tracker::config() const { return impl_->config(); }

}  // namespace ropetrack::tracker
