#pragma once
// The perception front end of one frame: segmentation → foreground mask → recovery (Alg. 1) →
// voxel downsampling; the background (and the table plane) from the first K frames.
#include <array>
#include <string>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"
#include "ropetrack/estimator/perception/downsample.hpp"
#include "ropetrack/estimator/perception/foreground_mask.hpp"
#include "ropetrack/estimator/perception/recovery.hpp"
#include "ropetrack/estimator/perception/segmentation.hpp"
#include "ropetrack/estimator/perception/table_plane.hpp"

namespace ropetrack::perception {

struct PerceptionOptions {
  SegmentationOptions segmentation;
  BackgroundOptions background;
  RecoveryOptions recovery;
  DownsampleOptions downsample;
  TablePlaneOptions table;

  template <class V>
  void visit(V& v) {
    v.section("segmentation", segmentation);
    v.section("background", background);
    v.section("recovery", recovery);
    v.section("downsample", downsample);
    v.section("table", table);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

enum class FrontEndStatus {
  kCapturingBackground,  ///< still averaging the first K frames
  kOk,  ///< `cloud` holds this frame's recovered cloud
  kBadFrame,  ///< empty/mismatched images or intrinsics; the frame was skipped
  kSizeMismatch,  ///< the frame's size differs from the background's; skipped
  kNoValidDepth,  ///< every depth pixel is invalid; skipped (history kept)
  kBackgroundRejected,  ///< the background could not be built; capture restarts
};
const char* to_string(FrontEndStatus status);

/// Wall-clock durations are measured by the caller (the tracker); the front end reports counts.
struct FrontEndResult {
  FrontEndStatus status = FrontEndStatus::kBadFrame;
  std::string message;  ///< why a frame was skipped
  RecoveryCounts counts;
  LabeledCloud cloud;  ///< downsampled recovered cloud (camera frame, m)
  double voxel_size = 0;  ///< voxel used (grows if the cloud had to be bounded)
};

/// Stage hooks let the tracker time each stage without the front end reading a clock.
struct FrontEndStageHook {
  virtual ~FrontEndStageHook() = default;
  virtual void begin(int stage) = 0;  ///< 0 segmentation, 1 mask, 2 recovery, 3 downsample
  virtual void end(int stage) = 0;
};
inline constexpr std::array<const char*, 4> kFrontEndStageNames{"segmentation", "foreground_mask", "recovery",
                                                                "downsample"};

class PerceptionFrontEnd {
 public:
  explicit PerceptionFrontEnd(const PerceptionOptions& options);
  FrontEndResult process(const RgbdFrame& frame, FrontEndStageHook* hook = nullptr);
  void reset();  ///< forget background and history

  bool background_ready() const { return background_.ready(); }
  const BackgroundModel& background() const { return background_; }
  const TablePlane& table() const { return table_; }
  const CloudRecovery& recovery() const { return recovery_; }
  CloudRecovery& recovery() { return recovery_; }
  const cv::Mat& rope_mask() const { return rope_mask_; }
  const cv::Mat& foreground_mask() const { return foreground_; }

 private:
  PerceptionOptions options_;
  ColorSegmenter segmenter_;
  BackgroundModel background_;
  CloudRecovery recovery_;
  VoxelDownsampler downsampler_;
  TablePlane table_;
  cv::Mat rope_mask_, foreground_;
};

}  // namespace ropetrack::perception
