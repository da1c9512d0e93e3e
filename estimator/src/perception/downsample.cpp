#include "ropetrack/estimator/perception/downsample.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "ropetrack/estimator/perception/recovery.hpp"

namespace ropetrack::perception {

int LabeledCloud::recovered_count() const {
  return static_cast<int>(std::count(recovered.begin(), recovered.end(), uint8_t{1}));
}

void VoxelDownsampler::run(const cv::Mat& labels, const cv::Mat& depth_mm, const CameraIntrinsics& k,
                           LabeledCloud& out) {
  entries_.clear();
  const double ifx = 1.0 / k.fx, ify = 1.0 / k.fy;
  for (int y = 0; y < labels.rows; ++y) {
    const uint8_t* l = labels.ptr<uint8_t>(y);
    const uint16_t* d = depth_mm.ptr<uint16_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if ((x & 7) == 0 && x + 8 <= labels.cols) {  // skip eight unlabelled pixels at once
        uint64_t word;
        std::memcpy(&word, l + x, sizeof word);
        if (word == 0) {
          x += 7;
          continue;
        }
      }
      if (l[x] == kPixelNone || d[x] == 0) continue;
      const double z = d[x] * 1e-3;
      const float px = static_cast<float>((x - k.cx) * z * ifx), py = static_cast<float>((y - k.cy) * z * ify);
      if (!std::isfinite(px) || !std::isfinite(py)) continue;  // beyond float range (absurd intrinsics)
      entries_.push_back({0, px, py, static_cast<float>(z), static_cast<uint8_t>(l[x] == kPixelRecovered)});
    }
  }
  // Bounded cost at any cloud size (an all-rope view: ~300 k pixels): beyond kMaxEntriesPerPoint
  // pixels per output point, every k-th pixel in image order is kept. A rope's own few thousand
  // pixels never reach it, so ordinary frames are unchanged.
  const size_t max_entries = static_cast<size_t>(options_.max_points) * kMaxEntriesPerPoint;
  if (entries_.size() > max_entries) {
    const size_t stride = (entries_.size() + max_entries - 1) / max_entries;
    size_t kept = 0;
    for (size_t i = 0; i < entries_.size(); i += stride) entries_[kept++] = entries_[i];
    entries_.resize(kept);
  }
  double voxel = options_.voxel_size;
  size_t n_voxels = 0;
  for (int attempt = 0; attempt < 40; ++attempt) {
    const double inv = 1.0 / voxel;
    // 21 bits per axis: ±1M voxels, i.e. ±5 km at 5 mm; plenty for a camera's range. Farther
    // points (absurd intrinsics: a focal length of 1e-30 px) go to the outermost voxel: the cast
    // stays defined and the key's fields do not spill into each other.
    static constexpr double kMaxIndex = (1 << 20) - 1;
    const auto index = [inv](float c) {
      return static_cast<int64_t>(std::clamp(std::floor(c * inv), -kMaxIndex, kMaxIndex)) + (1 << 20);
    };
    for (auto& e : entries_) e.key = (index(e.x) << 42) | (index(e.y) << 21) | index(e.z);
    std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) {
      return a.key != b.key ? a.key < b.key : (a.x != b.x ? a.x < b.x : (a.y != b.y ? a.y < b.y : a.z < b.z));
    });
    n_voxels = 0;
    for (size_t i = 0; i < entries_.size(); ++i) n_voxels += (i == 0 || entries_[i].key != entries_[i - 1].key);
    if (n_voxels <= static_cast<size_t>(options_.max_points)) break;
    // A surface's voxel count falls with the square of the voxel edge: jump close to the size
    // that fits (at least the old 1.25 step), so a huge cloud takes a few sorts, not 40.
    voxel *= std::max(1.25, std::sqrt(static_cast<double>(n_voxels) / options_.max_points));
  }
  last_voxel_ = voxel;
  out.points.resize(static_cast<Eigen::Index>(n_voxels), 3);
  out.recovered.assign(n_voxels, 0);
  Eigen::Index v = -1;
  double sx = 0, sy = 0, sz = 0;
  int count = 0;
  bool all_recovered = true;
  auto flush = [&] {
    if (v >= 0) {
      out.points.row(v) << sx / count, sy / count, sz / count;
      out.recovered[static_cast<size_t>(v)] = all_recovered;
    }
  };
  for (size_t i = 0; i < entries_.size(); ++i) {
    const auto& e = entries_[i];
    if (i == 0 || e.key != entries_[i - 1].key) {
      flush();
      ++v;
      sx = sy = sz = 0;
      count = 0;
      all_recovered = true;
    }
    sx += e.x;
    sy += e.y;
    sz += e.z;
    ++count;
    all_recovered = all_recovered && e.recovered;
  }
  flush();
}

}  // namespace ropetrack::perception
