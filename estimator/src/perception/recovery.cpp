#include "ropetrack/estimator/perception/recovery.hpp"

#include <algorithm>

namespace ropetrack {

void CloudRecovery::reset() {
  labels_.release();
  depth_.release();
  age_.release();
}

RecoveryCounts CloudRecovery::update(const cv::Mat& rope_mask, const cv::Mat& depth_mm,
                                     const cv::Mat& foreground) {
  CV_Assert(rope_mask.type() == CV_8UC1 && depth_mm.type() == CV_16UC1 && foreground.type() == CV_8UC1);
  CV_Assert(rope_mask.size() == depth_mm.size() && rope_mask.size() == foreground.size());
  if (labels_.size() != rope_mask.size()) {
    labels_ = cv::Mat::zeros(rope_mask.size(), CV_8UC1);
    depth_ = cv::Mat::zeros(rope_mask.size(), CV_16UC1);
    age_ = cv::Mat::zeros(rope_mask.size(), CV_16UC1);
  }
  RecoveryCounts counts;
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
      if (seen[x] && d[x] != 0) {                       // Alg. 1 line 7: seen now
        label[x] = kPixelObserved;
        kept_depth[x] = d[x];
        age[x] = 0;
        ++counts.observed;
      } else if (label[x] != kPixelNone) {
        const bool keep = history && fg[x] && (max_age == 0 || age[x] < max_age);
        if (keep) {                                     // line 9: was recovered, now occluded
          label[x] = kPixelRecovered;
          age[x] = static_cast<uint16_t>(std::min<int>(age[x] + 1, 65535));
          ++counts.recovered;
        } else {                                        // line 12: discard
          label[x] = kPixelNone;
          kept_depth[x] = 0;
          ++counts.discarded;
        }
      }
    }
  }
  return counts;
}

}  // namespace ropetrack
