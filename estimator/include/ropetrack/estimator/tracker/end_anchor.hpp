#pragma once
// End anchoring (docs/design.md, "Sliding along the rope"): a rope sliding along its own
// centreline is invisible in the cloud except at its ends. When the registered rope runs past
// the end of the cloud onto table the camera sees as empty, and the cloud stops short of the other
// end where something hides it (a hand holding that end), the node parameterisation has slid: it
// is moved back along the rope so that the free end's node sits at the cloud's end.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/params.hpp"

namespace ropetrack::tracker {

struct EndAnchorOptions {
  bool enabled = true;
  double tolerance = 0.01;  ///< m: an end running this far past the cloud is left alone
  double max_slide = 0.15;  ///< m: largest correction in one frame
  double free_fraction = 0.6;  ///< share of a stretch seen as empty table to call it contradicted
  double support_distance = 0.02;  ///< m: cloud points this close to the rope mark its extent
  double tangent_length = 0.03;  ///< m of seen rope that give its direction where the cloud ends
  bool straighten_hidden = true;  ///< every unseen end (not only one on empty table) is continued straight
  bool hold_when_hidden = true;  ///< neither end seen: keep the prior's places along the rope
  double held_length = 0.10;  ///< m of a hidden end a hand may hold up straight on; beyond, it falls to the table
  double max_straightened =
      0.30;  ///< m: a longer hidden end (not contradicted) is under something larger than a hand: not straightened

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "slide the nodes along the rope so that a free visible end anchors them", false, true);
    v("tolerance", tolerance, "overhang of an end past the cloud that is left alone, m", 0.001, 0.5);
    v("max_slide", max_slide, "largest slide along the rope in one frame, m", 0.001, 1.0);
    v("free_fraction", free_fraction, "share of an overhang seen as empty table that contradicts it", 0.05, 1.0);
    v("support_distance", support_distance, "cloud points this close to the rope mark where it is seen, m", 0.001, 0.2);
    v("straighten_hidden", straighten_hidden,
      "continue every unseen end straight from where the cloud ends (else only one seen on empty table)", false, true);
    v("hold_when_hidden", hold_when_hidden,
      "with neither end seen as an end (both under hands), keep the nodes where the prior had them along the rope",
      false, true);
    v("held_length", held_length,
      "a hidden end continues straight this far (a hand may hold it up), then falls to the table and lies on it, m",
      0.0, 10.0);
    v("max_straightened", max_straightened,
      "an unseen end longer than this (under a board, not a hand) keeps the registration's shape unless the image "
      "contradicts it, m",
      0.0, 100.0);
    v("tangent_length", tangent_length, "seen rope that gives the direction to continue a hidden end, m", 0.005, 0.5);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// What a frame's pixels say about a point of the rope model.
enum class PixelEvidence {
  kUnknown,  ///< outside the image, behind the camera, or no depth
  kRope,  ///< rope-coloured pixels there
  kHidden,  ///< something not in the background is there (a hand, a box): the rope may be under it
  kFree,  ///< the background (table) is seen there: the rope is not there
};

/// The frame's masks the evidence is read from (not owned). Each is CV_8UC1 of the frame's size.
struct ImageEvidence {
  const cv::Mat* rope_mask = nullptr;  ///< this frame's rope pixels
  const cv::Mat* raw_foreground = nullptr;  ///< not-background pixels, before erosion
  CameraIntrinsics intrinsics;
  int window_px = 2;  ///< the (2w+1)² pixels around the projection are read
  /// The table (camera → table frame, z up, the table at z = 0; not owned) and the height of the
  /// rope's axis lying on it (its radius): a hidden end continued from a lifted piece falls onto
  /// the table instead of running on into the air. Null: continued straight.
  const Eigen::Isometry3d* camera_to_table = nullptr;
  double rest_height = 0.0;

  PixelEvidence at(const Eigen::Vector3d& p) const;
};

struct EndSlide {
  double slide = 0;  ///< m the nodes moved along the rope (+: towards the last node)
  double overhang_first = 0;  ///< m the rope runs past the cloud at node 0 ...
  double overhang_last = 0;  ///< ... and at the last node, before the slide
  bool first_contradicted = false;  ///< the image shows empty table along that overhang
  bool last_contradicted = false;
  bool straightened_first = false;  ///< the overhang was continued straight under an occluder
  bool straightened_last = false;
  bool first_seen = false;  ///< the cloud reaches node 0 and empty table is seen just past it: a seen end
  bool last_seen = false;
  bool held = false;  ///< neither end seen: `slide` restored the prior's places along the rope
};

/// Slides `nodes` (a polyline, node 0 to N-1) along themselves so that a contradicted overhang at
/// one end moves to the other end, where the image must not contradict it in turn. `support` are
/// the cloud points (seen and recovered) the rope was registered to. When neither end is seen as
/// an end (each stops at something that hides it, or at the image's border) and `prior` (the
/// registration's prior, as many nodes) is given, nothing in the frame says where the nodes lie
/// along the rope: they are slid to where the prior's nodes project onto the registered rope, on
/// average.
EndSlide anchor_ends(Eigen::MatrixX3d& nodes, const Eigen::MatrixX3d& support, const ImageEvidence& image,
                     const EndAnchorOptions& options, const Eigen::MatrixX3d* prior = nullptr);

}  // namespace ropetrack::tracker
