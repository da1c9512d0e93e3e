#include "ropetrack/estimator/perception/front_end.hpp"

#include <opencv2/core.hpp>

namespace ropetrack::perception {

const char* to_string(FrontEndStatus status) {
  switch (status) {
    case FrontEndStatus::kCapturingBackground: return "CAPTURING_BACKGROUND";
    case FrontEndStatus::kOk: return "OK";
    case FrontEndStatus::kBadFrame: return "BAD_FRAME";
    case FrontEndStatus::kSizeMismatch: return "SIZE_MISMATCH";
    case FrontEndStatus::kNoValidDepth: return "NO_VALID_DEPTH";
    case FrontEndStatus::kBackgroundRejected: return "BACKGROUND_REJECTED";
  }
  return "UNKNOWN";
}

PerceptionFrontEnd::PerceptionFrontEnd(const PerceptionOptions& options)
    : options_(options),
      segmenter_(options.segmentation),
      background_(options.background),
      recovery_(options.recovery),
      downsampler_(options.downsample) {}

void PerceptionFrontEnd::reset() {
  background_.reset();
  recovery_.reset();
  table_ = {};
}

FrontEndResult PerceptionFrontEnd::process(const RgbdFrame& frame, FrontEndStageHook* hook) {
  FrontEndResult result;
  if (!frame.is_valid(&result.message)) {
    result.status = FrontEndStatus::kBadFrame;
    return result;
  }
  if (cv::countNonZero(frame.depth_mm) == 0) {
    result.status = FrontEndStatus::kNoValidDepth;
    result.message = "frame: every depth pixel is invalid";
    return result;
  }
  if (!background_.ready()) {
    const BackgroundStatus s = background_.add(frame.bgr, frame.depth_mm, &result.message);
    if (s == BackgroundStatus::kReady) {
      table_ = estimate_table_plane(background_.mean_depth_mm(), frame.intrinsics, options_.table);
    }
    result.status =
        s == BackgroundStatus::kRejected ? FrontEndStatus::kBackgroundRejected : FrontEndStatus::kCapturingBackground;
    return result;
  }
  if (frame.bgr.size() != background_.size()) {
    result.status = FrontEndStatus::kSizeMismatch;
    result.message = "frame: size " + std::to_string(frame.bgr.cols) + "x" + std::to_string(frame.bgr.rows) +
                     " differs from the background's " + std::to_string(background_.size().width) + "x" +
                     std::to_string(background_.size().height);
    return result;
  }
  auto begin = [&](int s) {
    if (hook) hook->begin(s);
  };
  auto end = [&](int s) {
    if (hook) hook->end(s);
  };
  // The mask first: rope pixels must differ from the background (before erosion), so the colour
  // lookup runs only on the raw foreground.
  begin(1);
  background_.foreground(frame.bgr, frame.depth_mm, foreground_);
  end(1);
  begin(0);
  if (options_.background.rope_must_be_foreground) {
    segmenter_.segment(frame.bgr, frame.depth_mm, background_.raw_foreground(), rope_mask_);
  } else {
    segmenter_.segment(frame.bgr, frame.depth_mm, rope_mask_);
  }
  end(0);
  begin(2);
  result.counts = recovery_.update(rope_mask_, frame.depth_mm, foreground_);
  end(2);
  begin(3);
  downsampler_.run(recovery_.labels(), recovery_.depth_mm(), frame.intrinsics, result.cloud);
  result.voxel_size = downsampler_.last_voxel_size();
  end(3);
  result.status = FrontEndStatus::kOk;
  return result;
}

}  // namespace ropetrack::perception
