#include "ropetrack/estimator/perception/recovery.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace ropetrack::perception {
namespace {
bool zero8(const uint8_t* p) {
  uint64_t word;
  std::memcpy(&word, p, sizeof word);
  return word == 0;
}
}  // namespace

void CloudRecovery::reset() {
  labels_.release();
  depth_.release();
  age_.release();
}

RecoveryCounts CloudRecovery::update(const cv::Mat& rope_mask, const cv::Mat& depth_mm, const cv::Mat& foreground) {
  CV_Assert(rope_mask.type() == CV_8UC1 && depth_mm.type() == CV_16UC1 && foreground.type() == CV_8UC1);
  CV_Assert(rope_mask.size() == depth_mm.size() && rope_mask.size() == foreground.size());
  if (labels_.size() != rope_mask.size()) {
    labels_ = cv::Mat::zeros(rope_mask.size(), CV_8UC1);
    depth_ = cv::Mat::zeros(rope_mask.size(), CV_16UC1);
    age_ = cv::Mat::zeros(rope_mask.size(), CV_16UC1);
  }
  RecoveryCounts counts;
  int x_min = rope_mask.cols, x_max = -1, y_min = rope_mask.rows, y_max = -1;  // bounds of recovered pixels
  const bool history = options_.enabled;
  const int max_age = options_.max_age_frames;
  for (int y = 0; y < rope_mask.rows; ++y) {
    const uint8_t* seen = rope_mask.ptr<uint8_t>(y);
    const uint16_t* d = depth_mm.ptr<uint16_t>(y);
    const uint8_t* fg = foreground.ptr<uint8_t>(y);
    uint8_t* label = labels_.ptr<uint8_t>(y);
    uint16_t* kept_depth = depth_.ptr<uint16_t>(y);
    uint16_t* age = age_.ptr<uint16_t>(y);
    for (int x = 0; x < rope_mask.cols; ++x) {
      // Eight pixels at a time where nothing is seen or kept (most of the image): no work there.
      if ((x & 7) == 0 && x + 8 <= rope_mask.cols && zero8(seen + x) && zero8(label + x)) {
        x += 7;
        continue;
      }
      if (seen[x] == 255 && d[x] != 0) {  // Alg. 1 line 7: seen now
        label[x] = kPixelObserved;
        kept_depth[x] = d[x];
        age[x] = 0;
        ++counts.observed;
      } else if (label[x] != kPixelNone) {
        const bool keep = history && fg[x] && (max_age == 0 || age[x] < max_age);
        if (keep) {  // line 9: was recovered, now occluded
          label[x] = kPixelRecovered;
          age[x] = static_cast<uint16_t>(std::min<int>(age[x] + 1, 65535));
          ++counts.recovered;
          x_min = std::min(x_min, x);
          x_max = std::max(x_max, x);
          y_min = std::min(y_min, y);
          y_max = std::max(y_max, y);
        } else {  // line 12: discard
          label[x] = kPixelNone;
          kept_depth[x] = 0;
          ++counts.discarded;
        }
      }
    }
  }
  if (counts.recovered > 0 && counts.observed > 0 && options_.connection_px > 0) {
    const int m = options_.connection_px;
    const cv::Rect roi = cv::Rect(x_min - m, y_min - m, x_max - x_min + 1 + 2 * m, y_max - y_min + 1 + 2 * m) &
                         cv::Rect(0, 0, rope_mask.cols, rope_mask.rows);
    const int dropped = drop_unconnected(roi, rope_mask);
    counts.recovered -= dropped;
    counts.discarded += dropped;
  }
  return counts;
}

int CloudRecovery::drop_recovered_if(const CameraIntrinsics& k,
                                     const std::function<bool(const Eigen::Vector3d&, int)>& stale) {
  if (labels_.empty()) return 0;
  int dropped = 0;
  for (int y = 0; y < labels_.rows; ++y) {
    uint8_t* label = labels_.ptr<uint8_t>(y);
    uint16_t* depth = depth_.ptr<uint16_t>(y);
    const uint16_t* age = age_.ptr<uint16_t>(y);
    for (int x = 0; x < labels_.cols; ++x) {
      if ((x & 7) == 0 && x + 8 <= labels_.cols && zero8(label + x)) {
        x += 7;
        continue;
      }
      if (label[x] != kPixelRecovered) continue;
      if (stale(k.back_project(x, y, depth[x] * 1e-3), age[x])) {
        label[x] = kPixelNone;
        depth[x] = 0;
        ++dropped;
      }
    }
  }
  return dropped;
}

int CloudRecovery::drop_unconnected(const cv::Rect& roi, const cv::Mat& rope_mask) {
  // Pieces are found on the recovered pixels dilated by connection_px: the eroded foreground mask
  // cuts a moving occluder's recovered trail into dashes a few pixels apart, which still belong
  // together. A piece is connected when its dilated area reaches an observed pixel.
  const cv::Mat labels = labels_(roi);
  cv::compare(labels, kPixelRecovered, scratch_recovered_, cv::CMP_EQ);
  // The rope seen now: observed pixels, and rope-coloured pixels without depth (an occluder's IR
  // shadow band lies right beside its edge, where a hidden piece meets the visible rope).
  cv::compare(labels, kPixelObserved, scratch_observed_, cv::CMP_EQ);
  cv::bitwise_or(scratch_observed_, rope_mask(roi), scratch_observed_);
  const int k = 2 * options_.connection_px + 1;
  cv::Mat& grown = scratch_grown_;
  cv::dilate(scratch_recovered_, grown, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  const int n = cv::connectedComponents(grown, scratch_components_, 8, CV_32S);
  std::vector<uint8_t> connected(static_cast<size_t>(n), 0);
  for (int y = 0; y < roi.height; ++y) {
    const int32_t* c = scratch_components_.ptr<int32_t>(y);
    const uint8_t* observed = scratch_observed_.ptr<uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      if (c[x] > 0 && observed[x]) connected[static_cast<size_t>(c[x])] = 1;
    }
  }
  int dropped = 0;
  for (int y = 0; y < roi.height; ++y) {
    const int32_t* c = scratch_components_.ptr<int32_t>(y);
    const uint8_t* recovered = scratch_recovered_.ptr<uint8_t>(y);
    uint8_t* label = labels_.ptr<uint8_t>(roi.y + y) + roi.x;
    uint16_t* depth = depth_.ptr<uint16_t>(roi.y + y) + roi.x;
    for (int x = 0; x < roi.width; ++x) {
      if (recovered[x] && !connected[static_cast<size_t>(c[x])]) {
        label[x] = kPixelNone;
        depth[x] = 0;
        ++dropped;
      }
    }
  }
  return dropped;
}
}  // namespace ropetrack::perception
