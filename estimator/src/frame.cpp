#include "ropetrack/estimator/frame.hpp"

#include <cmath>
#include <sstream>

namespace ropetrack {
namespace {
bool fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}
}  // namespace

bool CameraIntrinsics::is_valid(std::string* error) const {
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
    std::ostringstream os;
    os << "intrinsics: image size " << width << "x" << height << " is not in 1..8192";
    return fail(error, os.str());
  }
  for (double v : {fx, fy, cx, cy}) {
    if (!std::isfinite(v)) return fail(error, "intrinsics: fx, fy, cx, cy must be finite");
  }
  for (double v : distortion) {
    if (!std::isfinite(v)) return fail(error, "intrinsics: distortion coefficients must be finite");
  }
  if (fx <= 0 || fy <= 0) return fail(error, "intrinsics: fx and fy must be positive");
  if (cx < 0 || cy < 0 || cx > width || cy > height) {
    return fail(error, "intrinsics: principal point lies outside the image");
  }
  return true;
}

bool RgbdFrame::is_valid(std::string* error) const {
  if (!intrinsics.is_valid(error)) return false;
  if (bgr.empty() || depth_mm.empty()) return fail(error, "frame: colour or depth image is empty");
  if (bgr.type() != CV_8UC3) return fail(error, "frame: colour image is not 8-bit BGR (CV_8UC3)");
  if (depth_mm.type() != CV_16UC1) return fail(error, "frame: depth image is not 16-bit (CV_16UC1)");
  if (bgr.size() != depth_mm.size()) {
    std::ostringstream os;
    os << "frame: colour " << bgr.cols << "x" << bgr.rows << " and depth " << depth_mm.cols << "x" << depth_mm.rows
       << " differ in size";
    return fail(error, os.str());
  }
  if (bgr.cols != intrinsics.width || bgr.rows != intrinsics.height) {
    std::ostringstream os;
    os << "frame: images are " << bgr.cols << "x" << bgr.rows << " but the intrinsics say " << intrinsics.width << "x"
       << intrinsics.height;
    return fail(error, os.str());
  }
  return true;
}

}  // namespace ropetrack
