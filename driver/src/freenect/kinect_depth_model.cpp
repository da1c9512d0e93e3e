#include "ropetrack/driver/kinect_depth_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ropetrack::driver {
namespace kinect {

double default_depth_m(int raw) {
  if (raw < 0 || raw >= kRawInvalid) return 0.0;
  const double inverse = kDisparityA * raw + kDisparityB;  // 1/z, m^-1
  if (inverse <= 0.0) return 0.0;
  const double z = 1.0 / inverse;
  return z * 1000.0 <= kMaxMm ? z : 0.0;
}

uint16_t default_mm_from_raw(uint16_t raw) { return static_cast<uint16_t>(std::lround(default_depth_m(raw) * 1000.0)); }

uint16_t default_raw_from_mm(uint16_t mm) {
  if (mm == 0 || mm > kMaxMm) return kRawInvalid;
  const double d = (1000.0 / mm - kDisparityB) / kDisparityA;
  const long raw = std::lround(d);
  if (raw < 0 || raw >= kRawInvalid) return kRawInvalid;
  // The nearest raw value may sit just past 10 m (the last half step): no measurement either.
  return default_mm_from_raw(static_cast<uint16_t>(raw)) == 0 ? kRawInvalid : static_cast<uint16_t>(raw);
}

double default_rounding_bound_mm(uint16_t mm) {
  if (mm == 0) return 0.0;
  // z grows with d (a < 0): the farther half step is the larger one.
  const double d = (1000.0 / mm - kDisparityB) / kDisparityA;
  const double inverse = kDisparityA * (d + 0.5) + kDisparityB;
  const double far_mm = inverse > 0 ? 1000.0 / inverse : 1e9;
  return (far_mm - mm) + 0.5;
}

}  // namespace kinect

KinectDepthModel KinectDepthModel::default_model() {
  KinectDepthModel model;
  for (int raw = 0; raw < kinect::kRawValues; ++raw)
    model.lut_[raw] = kinect::default_mm_from_raw(static_cast<uint16_t>(raw));
  return model;
}

KinectDepthModel KinectDepthModel::from_table(const std::vector<uint16_t>& raw_to_mm) {
  if (raw_to_mm.size() != static_cast<size_t>(kinect::kRawValues))
    throw std::invalid_argument("Kinect raw-to-mm table: " + std::to_string(raw_to_mm.size()) +
                                " entries, expected 2048");
  KinectDepthModel model;
  for (int raw = 0; raw < kinect::kRawValues; ++raw) {
    const uint16_t mm = raw_to_mm[static_cast<size_t>(raw)];
    model.lut_[raw] = raw == kinect::kRawInvalid || mm > kinect::kMaxMm ? 0 : mm;
  }
  model.from_device_ = true;
  return model;
}

cv::Mat KinectDepthModel::to_mm(const cv::Mat& raw) const {
  CV_Assert(raw.type() == CV_16UC1);
  cv::Mat out(raw.size(), CV_16UC1);
  for (int y = 0; y < raw.rows; ++y) {
    const uint16_t* in = raw.ptr<uint16_t>(y);
    uint16_t* o = out.ptr<uint16_t>(y);
    for (int x = 0; x < raw.cols; ++x) o[x] = mm(in[x]);
  }
  return out;
}

std::string KinectDepthModel::description() const {
  return from_device_ ? "device registration table (libfreenect raw_to_mm_shift)"
                      : "default (Burrus: z = 1 / (-0.0030711016 d + 3.3309495161) m)";
}

KinectRegistration::KinectRegistration(std::vector<std::array<int32_t, 2>> table, std::vector<int32_t> shift,
                                       int start_lines)
    : table_(std::move(table)), shift_(std::move(shift)), start_lines_(start_lines) {
  if (table_.size() != static_cast<size_t>(kinect::kWidth * kinect::kHeight))
    throw std::invalid_argument("Kinect registration table: " + std::to_string(table_.size()) +
                                " entries, expected 640*480");
  if (shift_.size() != kinect::kMaxMm)
    throw std::invalid_argument("Kinect depth-to-rgb shift table: " + std::to_string(shift_.size()) +
                                " entries, expected 10000");
}

cv::Mat KinectRegistration::register_depth(const cv::Mat& depth_mm) const {
  CV_Assert(depth_mm.type() == CV_16UC1 && depth_mm.cols == kinect::kWidth && depth_mm.rows == kinect::kHeight);
  constexpr int32_t kScale = 256;  // the x entries are fixed point, 1/256 px
  cv::Mat out(depth_mm.size(), CV_16UC1, cv::Scalar(0));
  for (int y = 0; y < depth_mm.rows; ++y) {
    const uint16_t* row = depth_mm.ptr<uint16_t>(y);
    for (int x = 0; x < depth_mm.cols; ++x) {
      const uint16_t z = row[x];
      if (z == 0 || z >= kinect::kMaxMm) continue;
      const auto& entry = table_[static_cast<size_t>(y) * kinect::kWidth + static_cast<size_t>(x)];
      const int64_t scaled = static_cast<int64_t>(entry[0]) + shift_[z];
      if (scaled < 0) continue;
      const int64_t u = scaled / kScale;
      const int64_t v = static_cast<int64_t>(entry[1]) - start_lines_;
      if (u >= kinect::kWidth || v < 0 || v >= kinect::kHeight) continue;
      uint16_t& cell = out.at<uint16_t>(static_cast<int>(v), static_cast<int>(u));
      if (cell == 0 || z < cell) cell = z;
    }
  }
  return out;
}

}  // namespace ropetrack::driver
