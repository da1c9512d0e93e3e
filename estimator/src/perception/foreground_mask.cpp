#include "ropetrack/estimator/perception/foreground_mask.hpp"

#include <algorithm>
#include <cstdlib>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

namespace ropetrack::perception {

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

namespace {

// One row of the raw foreground rule: |ΔB|+|ΔG|+|ΔR| > color_threshold, or valid depth nearer
// than the background by more than the pixel's threshold (bd − d > t  ⇔  bd > d + t). The vector
// part computes d + t with a saturating 16-bit add: when it saturates, d + t ≥ 65535 ≥ bd, so the
// comparison is false either way and the result equals the exact integer rule of the scalar tail.
void foreground_row(const uint8_t* c, const uint16_t* d, const uint8_t* bc, const uint16_t* bd,
                    const uint16_t* threshold, uint8_t* m, int cols, int color_threshold) {
  int x = 0;
#if CV_SIMD128
  const cv::v_uint16x8 ct = cv::v_setall_u16(static_cast<uint16_t>(color_threshold));
  const cv::v_uint16x8 zero = cv::v_setzero_u16();
  for (; x + 16 <= cols; x += 16) {
    cv::v_uint8x16 b, g, r, bb, bg, br;
    cv::v_load_deinterleave(c + 3 * x, b, g, r);
    cv::v_load_deinterleave(bc + 3 * x, bb, bg, br);
    cv::v_uint16x8 db0, db1, dg0, dg1, dr0, dr1;
    cv::v_expand(cv::v_absdiff(b, bb), db0, db1);
    cv::v_expand(cv::v_absdiff(g, bg), dg0, dg1);
    cv::v_expand(cv::v_absdiff(r, br), dr0, dr1);
    const cv::v_uint16x8 color0 = (db0 + dg0 + dr0) > ct;  // ≤ 765: no saturation
    const cv::v_uint16x8 color1 = (db1 + dg1 + dr1) > ct;
    const cv::v_uint16x8 d0 = cv::v_load(d + x), d1 = cv::v_load(d + x + 8);
    const cv::v_uint16x8 near0 = (cv::v_load(bd + x) > (d0 + cv::v_load(threshold + x))) & (d0 != zero);
    const cv::v_uint16x8 near1 = (cv::v_load(bd + x + 8) > (d1 + cv::v_load(threshold + x + 8))) & (d1 != zero);
    cv::v_store(m + x, cv::v_pack(color0 | near0, color1 | near1));  // 0xFFFF packs to 255
  }
#endif
  for (; x < cols; ++x) {
    const int dc = std::abs(c[3 * x] - bc[3 * x]) + std::abs(c[3 * x + 1] - bc[3 * x + 1]) +
                   std::abs(c[3 * x + 2] - bc[3 * x + 2]);
    // Nearer than the background by more than the threshold; an invalid pixel (0) never is.
    const bool nearer = d[x] != 0 && static_cast<int>(bd[x]) - static_cast<int>(d[x]) > threshold[x];
    m[x] = (dc > color_threshold || nearer) ? 255 : 0;
  }
}

}  // namespace

void BackgroundModel::foreground(const cv::Mat& bgr, const cv::Mat& depth_mm, cv::Mat& mask) const {
  CV_Assert(ready_ && bgr.size() == mean_bgr_.size() && depth_mm.size() == mean_bgr_.size());
  raw_.create(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    foreground_row(bgr.ptr<uint8_t>(y), depth_mm.ptr<uint16_t>(y), mean_bgr_.ptr<uint8_t>(y),
                   mean_depth_.ptr<uint16_t>(y), depth_threshold_.ptr<uint16_t>(y), raw_.ptr<uint8_t>(y), bgr.cols,
                   options_.color_threshold);
  }
  if (options_.erosion_px > 0) {
    cv::erode(raw_, mask, kernel_);
  } else {
    raw_.copyTo(mask);
  }
}

}  // namespace ropetrack::perception
