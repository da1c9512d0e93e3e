#pragma once
// Kinect v1 raw disparity <-> depth, and depth-to-colour registration (the `freenect` source, the
// fakenect dump writer, their tests). Pure: no libfreenect here.
//
// Raw depth (FREENECT_DEPTH_11BIT) is an 11-bit disparity d in 0..2046 per pixel; 2047 means "no
// measurement". Two models turn it into millimetres:
//
//  * The device's own (a real Kinect): libfreenect's registration data (freenect_copy_registration)
//    holds a 2048-entry raw -> mm table computed from that camera's zero-plane calibration, and the
//    depth -> colour tables (registration_table, depth_to_rgb_shift). KinectDepthModel::from_table
//    and KinectRegistration use them as they are.
//
//  * The default model, where no registration data exists (fakenect has none):
//        z [m] = 1 / (kDisparityA * d + kDisparityB)
//        kDisparityA = -0.0030711016 m^-1 per raw unit, kDisparityB = 3.3309495161 m^-1
//    N. Burrus's calibration of a Kinect v1 (RGBDemo; quoted on the OpenKinect wiki, "Imaging
//    Information"). Disparity is linear in 1/z, so one raw step is |dz/dd| = |a| z^2: 0.77 mm at
//    0.5 m, 3.1 mm at 1 m, 49 mm at 4 m. Valid outputs: a*d + b > 0 and z <= 10 m (libfreenect's
//    FREENECT_DEPTH_MM_MAX_VALUE); d = 0 is z = 0.300 m, the nearest the model can express.
//    Inverse (the dump writer): d = round((1/z - b) / a), 2047 for 0 (invalid) or z outside
//    [0.300 m, 10 m]. A round trip mm -> d -> mm is off by at most half a raw step plus the 0.5 mm
//    of rounding to whole millimetres: default_rounding_bound_mm(z).
//    Registration for the default model is the identity (depth taken to lie on the colour grid):
//    exact for dumps written by ropetrack (write_fakenect_dump / `record --format fakenect` store
//    depth already on the colour grid); for a dump from libfreenect's own fakenect-record (depth
//    on the IR camera's grid) it leaves the IR-RGB parallax, about f * 0.025 m / z (13 px at 1 m
//    for f = 525 px; the Kinect's IR and RGB cameras are ~2.5 cm apart), plus the two cameras'
//    field-of-view difference (up to ~40 px at the image edge). Give such a dump a camera_info
//    YAML of its IR camera (SourceOptions::camera_info_path) to at least get the geometry right.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ropetrack::driver {

namespace kinect {
inline constexpr int kWidth = 640;
inline constexpr int kHeight = 480;
inline constexpr uint16_t kRawInvalid = 2047;  ///< FREENECT_DEPTH_RAW_NO_VALUE
inline constexpr int kRawValues = 2048;  ///< FREENECT_DEPTH_RAW_MAX_VALUE
inline constexpr uint16_t kMaxMm = 10000;  ///< FREENECT_DEPTH_MM_MAX_VALUE
inline constexpr double kDisparityA = -0.0030711016;  ///< default model, m^-1 per raw unit
inline constexpr double kDisparityB = 3.3309495161;  ///< default model, m^-1

/// Default model: depth in metres of raw disparity `raw`; 0 when it is no measurement.
double default_depth_m(int raw);
/// Default model, rounded to whole millimetres; 0 = invalid.
uint16_t default_mm_from_raw(uint16_t raw);
/// Inverse of the default model: the nearest raw disparity of `mm`; kRawInvalid for 0 or a depth
/// the model cannot express (nearer than 300 mm, farther than 10 m).
uint16_t default_raw_from_mm(uint16_t mm);
/// Largest |default_mm_from_raw(default_raw_from_mm(mm)) - mm| for a depth of `mm`: half a raw
/// step at that depth plus 0.5 mm.
double default_rounding_bound_mm(uint16_t mm);
}  // namespace kinect

/// raw disparity -> mm as a 2048-entry table (0 = invalid).
class KinectDepthModel {
 public:
  /// The documented default model above.
  static KinectDepthModel default_model();
  /// A device's table (libfreenect's raw_to_mm_shift); entries above 10 m and entry 2047 become 0.
  /// Throws std::invalid_argument unless `raw_to_mm` has 2048 entries.
  static KinectDepthModel from_table(const std::vector<uint16_t>& raw_to_mm);

  uint16_t mm(uint16_t raw) const { return raw < kinect::kRawValues ? lut_[raw] : 0; }
  /// CV_16UC1 raw disparity -> CV_16UC1 mm.
  cv::Mat to_mm(const cv::Mat& raw) const;
  bool from_device() const { return from_device_; }
  /// "default (Burrus: z = 1 / (-0.0030711016 d + 3.3309495161))" or "device registration table".
  std::string description() const;

 private:
  std::array<uint16_t, kinect::kRawValues> lut_{};
  bool from_device_ = false;
};

/// libfreenect's depth -> colour mapping from a device's registration data: depth pixel i with
/// depth z (mm) lands on colour column (table[i].x + shift[z]) / 256 and row table[i].y - start_lines;
/// where several land on one colour pixel the nearest is kept; pixels mapped outside are dropped.
class KinectRegistration {
 public:
  /// `table`: 640*480 (x * 256, y) pairs (registration_table); `shift`: 10000 entries
  /// (depth_to_rgb_shift, indexed by mm); `start_lines`: reg_pad_info.start_lines. Throws
  /// std::invalid_argument on wrong sizes.
  KinectRegistration(std::vector<std::array<int32_t, 2>> table, std::vector<int32_t> shift, int start_lines);
  /// CV_16UC1 640x480 depth (mm) on the IR grid -> the same on the colour grid.
  cv::Mat register_depth(const cv::Mat& depth_mm) const;

 private:
  std::vector<std::array<int32_t, 2>> table_;
  std::vector<int32_t> shift_;
  int start_lines_ = 0;
};

}  // namespace ropetrack::driver
