#pragma once
// Scoring a track against ground truth (`ropetrack eval`): per-frame node error and symmetric
// curve error, summarised over all frames and over occluded frames; order flips (the track's node
// order turned around against the truth) and slip along the rope (the tangential part of the node
// error).
#include <string>
#include <vector>

#include "ropetrack/formats/text_track.hpp"

namespace ropetrack::offline {

struct ErrorSummary {
  int frames = 0;
  double mean = 0, median = 0, p95 = 0, max = 0;  ///< m
  double under_1cm = 0, under_2cm = 0;  ///< fraction of frames
};

struct Evaluation {
  int matched_frames = 0;  ///< track frames with a truth frame at the same time (±5 ms), scored
  int unmatched_frames = 0;
  int excluded_frames = 0;  ///< matched frames whose truth frame is not scored (`scored`)
  bool reversed = false;  ///< track ordering was flipped (decided on the first matched frame)
  int segments = 1;  ///< track segments: a gap > 0.1 s without state (LOST) starts a new one
  std::vector<double> timestamps, node_error, curve_error, occluded_fraction;
  ErrorSummary node, curve, node_occluded, curve_occluded;  ///< *_occluded: truth > 30 % occluded
  /// Order flips: matched frames whose node order has turned around since the track's first frame:
  /// within a segment, a frame that fits the truth reversed better than the truth (mean node
  /// distance of the reversed node sequence below that of the sequence itself); and every frame of a
  /// segment whose re-initialisation put node 0 on the other end. Such
  /// a frame's node error is scored as it is, not reversed.
  int order_flips = 0;
  std::vector<bool> flipped;  ///< per matched frame
  /// Slip along the rope, per matched frame: the mean over nodes of the node error's component
  /// along the truth's local tangent (central difference of the truth nodes), signed, m; positive
  /// when the track's nodes lie towards the truth's last node.
  std::vector<double> slip_along;
  ErrorSummary slip;  ///< of |slip_along| over matched frames
};

/// Node error: mean distance between corresponding nodes after resampling the track to the truth's N
/// by arc length, ordering fixed on the first matched frame of each track segment (after a gap of
/// more than 0.1 s without a state, i.e. a re-initialisation; a segment in the other ordering than
/// the first counts as order flips). Curve error: ½ (mean track-node →
/// truth polyline + mean truth-node → track polyline). `occlusion` (optional, may be empty): the
/// truth's occluded fraction per truth frame, same order as `truth`. `scored` (optional, may be
/// empty: all): per truth frame, false to leave it out of every figure (the scene families leave
/// out frames with 90 % of the rope hidden and the 15 after). A track frame matched to such a
/// frame still continues its segment (no new segment starts after it) but does not decide the
/// segment's ordering and is counted in excluded_frames only.
Evaluation evaluate_track(const std::vector<formats::TrackFrame>& truth, const std::vector<formats::TrackFrame>& track,
                          const std::vector<double>& occlusion = {}, const std::vector<bool>& scored = {});

/// The evaluation as a JSON object (`ropetrack eval --json`, the demo's summary.json): matched and
/// unmatched frames, node / curve error over all and over occluded frames, order flips, slip; in
/// metres. Each line after the first starts with `indent`.
std::string evaluation_json(const Evaluation& ev, const std::string& indent = "");

/// Reads groundtruth_occlusion.txt ("timestamp fraction bits..."); empty if the file is absent;
/// throws naming the path for a directory or another non-file, or a bad line.
std::vector<std::pair<double, double>> read_occlusion_file(const std::string& path);

/// Equal-arc-length resampling of a polyline to n points.
Eigen::MatrixX3d resample_polyline(const Eigen::MatrixX3d& nodes, int n);

}  // namespace ropetrack::offline
