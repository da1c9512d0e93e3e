#include "ropetrack/estimator/perception/foreground_mask.hpp"

#include <algorithm>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

namespace ropetrack {

BackgroundModel::BackgroundModel(const BackgroundOptions& options) : options_(options) {
  const int k = 2 * options_.erosion_px + 1;
  kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
}

void BackgroundModel::reset() {
  count_ = 0;
  ready_ = false;
  sum_bgr_.release();
  sum_depth_.release();
  count_depth_.release();
  mean_bgr_.release();
  mean_depth_.release();
}

BackgroundStatus BackgroundModel::add(const cv::Mat& bgr, const cv::Mat& depth_mm, std::string* error) {
  if (ready_) return BackgroundStatus::kReady;
  if (bgr.type() != CV_8UC3 || depth_mm.type() != CV_16UC1 || bgr.size() != depth_mm.size() || bgr.empty()) {
    if (error) *error = "background: colour and depth must be non-empty CV_8UC3 / CV_16UC1 of one size";
    return BackgroundStatus::kRejected;
  }
  if (count_ == 0) {
    sum_bgr_ = cv::Mat::zeros(bgr.size(), CV_32SC3);
    sum_depth_ = cv::Mat::zeros(bgr.size(), CV_32SC1);
    count_depth_ = cv::Mat::zeros(bgr.size(), CV_16UC1);
  } else if (bgr.size() != sum_bgr_.size()) {
    if (error) *error = "background: frame size changed during capture";
    return BackgroundStatus::kRejected;
  }
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* c = bgr.ptr<uint8_t>(y);
    const uint16_t* d = depth_mm.ptr<uint16_t>(y);
    int32_t* sc = sum_bgr_.ptr<int32_t>(y);
    int32_t* sd = sum_depth_.ptr<int32_t>(y);
    uint16_t* n = count_depth_.ptr<uint16_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      sc[3 * x] += c[3 * x];
      sc[3 * x + 1] += c[3 * x + 1];
      sc[3 * x + 2] += c[3 * x + 2];
      if (d[x] != 0) {
        sd[x] += d[x];
        ++n[x];
      }
    }
  }
  ++count_;
  if (count_ < options_.frames) return BackgroundStatus::kCapturing;

  mean_bgr_.create(bgr.size(), CV_8UC3);
  mean_depth_.create(bgr.size(), CV_16UC1);
  long invalid = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const int32_t* sc = sum_bgr_.ptr<int32_t>(y);
    const int32_t* sd = sum_depth_.ptr<int32_t>(y);
    const uint16_t* n = count_depth_.ptr<uint16_t>(y);
    uint8_t* mc = mean_bgr_.ptr<uint8_t>(y);
    uint16_t* md = mean_depth_.ptr<uint16_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      for (int c = 0; c < 3; ++c) mc[3 * x + c] = static_cast<uint8_t>((sc[3 * x + c] + count_ / 2) / count_);
      // A pixel valid in fewer than half the frames is flickering (an edge): no depth background.
      md[x] = (2 * n[x] >= count_) ? static_cast<uint16_t>((sd[x] + n[x] / 2) / n[x]) : 0;
      invalid += md[x] == 0;
    }
  }
  sum_bgr_.release();
  sum_depth_.release();
  count_depth_.release();
  const long total = static_cast<long>(bgr.rows) * bgr.cols;
  if (invalid * 100 > total * options_.max_background_invalid_percent) {
    if (error) *error = "background: " + std::to_string(invalid * 100 / total) + "% of depth pixels invalid";
    reset();
    return BackgroundStatus::kRejected;
  }
  // Per-pixel depth threshold, once: depth_threshold_mm + per_m2 · z² (z of the background).
  depth_threshold_.create(bgr.size(), CV_16UC1);
  const double per_m2 = options_.depth_threshold_per_m2_mm * 1e-6;  // per mm² of z
  for (int y = 0; y < bgr.rows; ++y) {
    const uint16_t* bd = mean_depth_.ptr<uint16_t>(y);
    uint16_t* t = depth_threshold_.ptr<uint16_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const double z = bd[x];
      // A pixel without background depth can only be foreground by colour (threshold unreachable).
      t[x] = bd[x] == 0 ? uint16_t{65535}
                        : static_cast<uint16_t>(std::min(65534.0, options_.depth_threshold_mm + per_m2 * z * z));
    }
  }
  ready_ = true;
  return BackgroundStatus::kReady;
}

void BackgroundModel::foreground(const cv::Mat& bgr, const cv::Mat& depth_mm, cv::Mat& mask) const {
  CV_Assert(ready_ && bgr.size() == mean_bgr_.size() && depth_mm.size() == mean_bgr_.size());
  raw_.create(bgr.size(), CV_8UC1);
  const int color_threshold = options_.color_threshold;
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* c = bgr.ptr<uint8_t>(y);
    const uint16_t* d = depth_mm.ptr<uint16_t>(y);
    const uint8_t* bc = mean_bgr_.ptr<uint8_t>(y);
    const uint16_t* bd = mean_depth_.ptr<uint16_t>(y);
    const uint16_t* threshold = depth_threshold_.ptr<uint16_t>(y);
    uint8_t* m = raw_.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int dc = std::abs(c[3 * x] - bc[3 * x]) + std::abs(c[3 * x + 1] - bc[3 * x + 1]) +
                     std::abs(c[3 * x + 2] - bc[3 * x + 2]);
      // Nearer than the background by more than the threshold; an invalid pixel (0) never is.
      const bool nearer = d[x] != 0 && static_cast<int>(bd[x]) - static_cast<int>(d[x]) > threshold[x];
      m[x] = (dc > color_threshold || nearer) ? 255 : 0;
    }
  }
  if (options_.erosion_px > 0) {
    cv::erode(raw_, mask, kernel_);
  } else {
    raw_.copyTo(mask);
  }
}

}  // namespace ropetrack
