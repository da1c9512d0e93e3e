#pragma once
// Every tunable of every stage, in one struct (one YAML file; sections rope, perception,
// registration, simulation, controller, tracking).
#include <string>

#include "ropetrack/estimator/params.hpp"
#include "ropetrack/estimator/perception/front_end.hpp"
#include "ropetrack/estimator/registration/registration.hpp"
#include "ropetrack/estimator/simulation/rope_sim.hpp"
#include "ropetrack/estimator/tracker/end_anchor.hpp"
#include "ropetrack/estimator/tracker/grasp.hpp"

namespace ropetrack::tracker {

/// Switches that only an ablation turns (scripts/manipulation_ablation.sh, docs/accuracy.md
/// "Manipulation"): each default is the product's behaviour, the other setting measures what the
/// mechanism buys. Not for tuning a deployment.
struct TrackingExperiments {
  bool radius_correction = true;  ///< push cloud points along the viewing ray by pi/4 radius
  bool hidden_node_mask = true;  ///< nodes an occluder hides in the image explain no point seen this frame
  bool reinit_keeps_rope = true;  ///< a re-initialisation keeps the measured length, needs most of the rope in view
  bool reinit_match_ends = true;  ///< node 0 after a loss: the end nearer the old node 0's (else by the whole shape)
  double reinit_max_height = 0.0;  ///< m: a re-initialisation waits for 90 % of the rope this near the table (0 = off)

  template <class V>
  void visit(V& v) {
    v("radius_correction", radius_correction, "push cloud points along the viewing ray by pi/4 radius", false, true);
    v("hidden_node_mask", hidden_node_mask,
      "nodes an occluder hides in the image explain no point seen this frame (they move with the rope by coherence)",
      false, true);
    v("reinit_keeps_rope", reinit_keeps_rope,
      "after a loss, keep the rope's measured length and wait for most of it to be in view", false, true);
    v("reinit_match_ends", reinit_match_ends,
      "after a loss, match the ends to the old ends to keep node 0 (else the whole shape)", false, true);
    v("reinit_max_height", reinit_max_height,
      "after a loss, wait until 90 % of the rope lies within this height of the table, m (0 = off; needs "
      "reinit_keeps_rope)",
      0.0, 10.0);
  }
  /// reinit_max_height applies only to a re-initialisation that keeps the rope.
  bool check_fields(std::string* error) const;
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// The tracker's own decisions: status machine, gating, visibility, the simulation's guards.
struct TrackingOptions {
  int num_nodes = 50;  ///< N nodes registered by SPR
  bool simulation_enabled = true;  ///< false: publish the registered nodes (ablation)
  double gate_distance = 0.05;  ///< cloud points farther than this from the prior are ignored, m
  double visibility_radius = 0.015;  ///< a node is visible with an observed point this close, m
  double support_radius = 0.02;  ///< a node is supported (drives the sim) with any point this close, m
  double occluded_fraction = 0.1;  ///< more unseen nodes than this: OCCLUDED
  double lost_distance = 0.03;  ///< mean cloud→rope distance above this is a bad frame, m
  double lost_unexplained_fraction = 0.3;  ///< or this fraction of gated points farther than lost_distance
  int lost_frames = 5;  ///< K bad frames in a row: LOST
  int min_points = 30;  ///< fewer gated points: the rope is not seen this frame
  int init_min_points = 80;  ///< a cloud this size at least to (re-)initialise
  double init_min_length = 0.3;  ///< m, rope-like cluster length needed to initialise
  double cluster_link = 0.015;  ///< m, points closer than this belong to one cluster
  double max_rope_width = 0.03;  ///< m, clusters wider on average are not rope (blobs, boxes)
  double prune_distance = 0.015;  ///< m, recovered points this far from the registered rope are dropped (0 = off)
  double stale_motion =
      0.010;  ///< m, recovered points are dropped once the rope seen beside them moved this far (0 = off)
  double reinit_min_fraction = 0.9;  ///< a re-initialisation needs this fraction of the rope's length in view
  double sim_max_height =
      0.05;  ///< m: the simulation is suspended while 10 % of the rope is higher above the table (0 = never)
  double max_node_speed =
      5.0;  ///< m/s: a simulated node faster than this restarts the simulation from the registration
  double contradicted_fraction = 0.25;  ///< share of the state's nodes on visible empty table that contradicts it
  double unexplained_cloud_fraction =
      0.5;  ///< ... or share of the seen cloud beyond the gate, holding a rope-like cluster
  int contradicted_frames = 2;  ///< contradicted frames in a row before the track starts again from the cloud
  EndAnchorOptions end_anchor;  ///< free visible ends anchor the nodes against sliding
  GraspOptions grasp;  ///< the robot's grippers hold points of the rope
  TrackingExperiments experimental;  ///< ablation switches

  template <class V>
  void visit(V& v) {
    v("num_nodes", num_nodes, "N, nodes registered by SPR", 3, 400);
    v("simulation_enabled", simulation_enabled, "run the Bullet rope (false: publish registered nodes)", false, true);
    v("gate_distance", gate_distance, "ignore cloud points farther than this from the prior, m", 0.005, 10.0);
    v("visibility_radius", visibility_radius, "node visible if an observed point lies within, m", 0.001, 0.2);
    v("support_radius", support_radius, "node drives the sim if any point lies within, m", 0.001, 0.2);
    v("occluded_fraction", occluded_fraction, "fraction of unseen nodes above which the status is OCCLUDED", 0.0, 1.0);
    v("lost_distance", lost_distance, "mean cloud-to-rope distance of a bad frame, m", 0.001, 1.0);
    v("lost_unexplained_fraction", lost_unexplained_fraction, "fraction of points far from the rope of a bad frame",
      0.01, 1.0);
    v("lost_frames", lost_frames, "bad frames in a row before LOST", 1, 1000);
    v("min_points", min_points, "fewer gated cloud points: rope not seen this frame", 1, 100000);
    v("init_min_points", init_min_points, "cloud points needed to initialise", 3, 100000);
    v("init_min_length", init_min_length, "rope-like cluster length needed to initialise, m", 0.01, 100.0);
    v("cluster_link", cluster_link, "linking distance of the cloud clustering, m", 0.001, 0.5);
    v("max_rope_width", max_rope_width, "clusters wider than this on average are not rope, m", 0.001, 1.0);
    v("prune_distance", prune_distance, "drop recovered points farther than this from the registered rope, m (0 = off)",
      0.0, 1.0);
    v("stale_motion", stale_motion,
      "drop recovered points once the rope seen beside them has moved this far since, m (0 = off)", 0.0, 1.0);
    v("reinit_min_fraction", reinit_min_fraction, "share of the rope's length a cluster needs to re-initialise", 0.1,
      1.0);
    v("sim_max_height", sim_max_height,
      "suspend the simulation (publish registered nodes) while 10 % of the rope is more than this above the table, "
      "restart it from them below half of it, m (0 = never)",
      0.0, 10.0);
    v("max_node_speed", max_node_speed,
      "a simulated node faster than this, or farther than gate_distance from its registered node, is not published: "
      "the simulation restarts from the registered nodes, m/s",
      0.1, 100.0);
    v("contradicted_fraction", contradicted_fraction,
      "share of the state's nodes projecting onto visible empty table that contradicts the state", 0.01, 1.0);
    v("unexplained_cloud_fraction", unexplained_cloud_fraction,
      "share of the seen cloud farther than gate_distance from the state that contradicts it when it holds a rope-like "
      "cluster",
      0.05, 1.0);
    v("contradicted_frames", contradicted_frames,
      "contradicted frames in a row (published LOST) before the track re-initialises from the cloud", 1, 1000);
    v.section("end_anchor", end_anchor);
    v.section("grasp", grasp);
    v.section("experimental", experimental);
  }
  /// Radii and distances within the gate (points beyond it never reach a node), and a state made
  /// from no fewer points than a frame needs to follow it.
  bool check_fields(std::string* error) const;
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// The rope itself, for every stage: the surface-to-centreline correction and the gates use the
/// radius, the inextensibility refinement and the simulated rope its length and radius.
struct RopeOptions {
  double length = 0.0;  ///< m; 0: estimated from the first clear view at initialisation
  double radius = 0.005;  ///< m

  template <class V>
  void visit(V& v) {
    v("length", length, "rope length, m (0: estimate it from the cloud at initialisation)", 0.0, 100.0);
    v("radius", radius, "rope radius, m", 0.0005, 0.05);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// One Bullet sub-step per camera frame in the tracker: as accurate on the scenes here as two
/// (docs/accuracy.md) at half the cost; the simulation's own default stays 2 (its tests).
/// No table friction: under feedback linearization the rope is weightless (g(q) is cancelled), so
/// friction acts only on the impulse of a contact, where it spins a capsule about its own axis (a
/// mode of ~2.5e-8 kg·m²) and threw the rope off at 2 sub-steps under registration-like jitter
/// (tests/estimator/simulation/sim_property_test.cpp); the accuracy table is unchanged by it to
/// 0.1 mm (docs/simulation.md, "Why the simulated rope ran away"). The PD ablation, whose rope
/// has weight, keeps μ = 0.5.
inline simulation::RopeSimOptions tracker_simulation_defaults() {
  simulation::RopeSimOptions s;
  s.substeps_per_frame = 1;
  s.friction = 0.0;
  return s;
}

/// Weaker structure priors in the tracker than SPR's own defaults (λ = τ = 1e6 m⁻², a cold start)
/// or one registration's (3e4, `ropetrack register`, single_registration_defaults()): with the
/// ends anchoring the nodes (EndAnchorOptions) a rope pulled at 1 m/s is followed frame to frame, and the tighter gate
/// keeps a rope-coloured object beside the rope out (docs/accuracy.md, "Manipulation").
inline registration::RegistrationOptions tracker_registration_defaults() {
  registration::RegistrationOptions r;
  r.spr.lambda = 1000.0;
  r.spr.tau = 1000.0;
  return r;
}

struct TrackerConfig {
  RopeOptions rope;
  perception::PerceptionOptions perception;
  registration::RegistrationOptions registration = tracker_registration_defaults();
  simulation::RopeSimOptions simulation = tracker_simulation_defaults();
  simulation::ControllerOptions controller;
  TrackingOptions tracking;

  template <class V>
  void visit(V& v) {
    v.section("rope", rope);
    v.section("perception", perception);
    v.section("registration", registration);
    v.section("simulation", simulation);
    v.section("controller", controller);
    v.section("tracking", tracking);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

}  // namespace ropetrack::tracker
