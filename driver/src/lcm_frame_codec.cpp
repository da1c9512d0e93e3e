#include "ropetrack/driver/lcm_frame_codec.hpp"

#include <cmath>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace ropetrack {
namespace {

bot_core::image_t make_image(int64_t utime, const cv::Mat& mat, int32_t format) {
  bot_core::image_t img;
  img.utime = utime;
  img.width = mat.cols;
  img.height = mat.rows;
  img.row_stride = static_cast<int32_t>(mat.cols * mat.elemSize());
  img.pixelformat = format;
  img.size = img.row_stride * img.height;
  img.data.resize(static_cast<size_t>(img.size));
  for (int y = 0; y < mat.rows; ++y) {
    std::memcpy(img.data.data() + static_cast<size_t>(y) * img.row_stride, mat.ptr(y), static_cast<size_t>(img.row_stride));
  }
  img.nmetadata = 0;
  return img;
}

bool fail(std::string* error, const std::string& m) {
  if (error) *error = m;
  return false;
}

// Checks the geometry fields of an image against its payload.
bool check_image(const bot_core::image_t& img, const char* name, int bytes_per_pixel, std::string* error) {
  const std::string n = name;
  if (img.width <= 0 || img.height <= 0 || img.width > 8192 || img.height > 8192) {
    return fail(error, n + ": size " + std::to_string(img.width) + "x" + std::to_string(img.height) + " not in 1..8192");
  }
  if (img.size < 0 || static_cast<size_t>(img.size) != img.data.size()) return fail(error, n + ": size field disagrees with the data");
  if (bytes_per_pixel > 0) {
    const int64_t min_stride = static_cast<int64_t>(img.width) * bytes_per_pixel;
    if (img.row_stride < min_stride) return fail(error, n + ": row_stride below width × bytes per pixel");
    if (static_cast<int64_t>(img.row_stride) * img.height > img.size) return fail(error, n + ": data shorter than row_stride × height");
  }
  return true;
}

}  // namespace

ropetrack::rgbd_frame_t to_lcm(const RgbdFrame& frame) {
  ropetrack::rgbd_frame_t msg;
  msg.utime = frame.utime;
  msg.sequence = frame.sequence;
  auto& cam = msg.camera;
  cam.utime = frame.utime;
  cam.frame_name = "camera_optical";
  cam.width = frame.intrinsics.width;
  cam.height = frame.intrinsics.height;
  cam.fx = frame.intrinsics.fx;
  cam.fy = frame.intrinsics.fy;
  cam.cx = frame.intrinsics.cx;
  cam.cy = frame.intrinsics.cy;
  for (int i = 0; i < 5; ++i) cam.distortion[i] = frame.intrinsics.distortion[static_cast<size_t>(i)];
  cv::Mat rgb;
  cv::cvtColor(frame.bgr, rgb, cv::COLOR_BGR2RGB);
  msg.color = make_image(frame.utime, rgb, bot_core::image_t::PIXEL_FORMAT_RGB);
  msg.depth = make_image(frame.utime, frame.depth_mm, bot_core::image_t::PIXEL_FORMAT_LE_GRAY16);
  return msg;
}

bool from_lcm(const ropetrack::rgbd_frame_t& msg, RgbdFrame& frame, std::string* error) {
  const auto& cam = msg.camera;
  CameraIntrinsics k;
  k.width = cam.width;
  k.height = cam.height;
  k.fx = cam.fx;
  k.fy = cam.fy;
  k.cx = cam.cx;
  k.cy = cam.cy;
  for (int i = 0; i < 5; ++i) k.distortion[static_cast<size_t>(i)] = cam.distortion[i];
  std::string e;
  if (!k.is_valid(&e)) return fail(error, "rgbd_frame_t.camera: " + e);

  cv::Mat bgr;
  const auto& c = msg.color;
  switch (c.pixelformat) {
    case bot_core::image_t::PIXEL_FORMAT_RGB:
    case bot_core::image_t::PIXEL_FORMAT_BGR: {
      if (!check_image(c, "rgbd_frame_t.color", 3, error)) return false;
      cv::Mat view(c.height, c.width, CV_8UC3, const_cast<uint8_t*>(c.data.data()), static_cast<size_t>(c.row_stride));
      if (c.pixelformat == bot_core::image_t::PIXEL_FORMAT_RGB) cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
      else bgr = view.clone();
      break;
    }
    case bot_core::image_t::PIXEL_FORMAT_MJPEG: {
      if (!check_image(c, "rgbd_frame_t.color", 0, error)) return false;
      bgr = cv::imdecode(c.data, cv::IMREAD_COLOR);
      if (bgr.empty()) return fail(error, "rgbd_frame_t.color: MJPEG data does not decode");
      if (bgr.cols != c.width || bgr.rows != c.height) return fail(error, "rgbd_frame_t.color: JPEG size differs from width/height");
      break;
    }
    default:
      return fail(error, "rgbd_frame_t.color: unsupported pixelformat " + std::to_string(c.pixelformat) +
                             " (expected RGB, BGR or MJPEG)");
  }
  const auto& d = msg.depth;
  if (d.pixelformat != bot_core::image_t::PIXEL_FORMAT_LE_GRAY16) {
    return fail(error, "rgbd_frame_t.depth: unsupported pixelformat " + std::to_string(d.pixelformat) +
                           " (expected LE_GRAY16 in mm)");
  }
  if (!check_image(d, "rgbd_frame_t.depth", 2, error)) return false;
  if (d.width != bgr.cols || d.height != bgr.rows) return fail(error, "rgbd_frame_t: colour and depth differ in size");
  if (d.width != k.width || d.height != k.height) return fail(error, "rgbd_frame_t: images differ from camera width/height");
  cv::Mat depth(d.height, d.width, CV_16UC1);
  for (int y = 0; y < d.height; ++y) {
    std::memcpy(depth.ptr(y), d.data.data() + static_cast<size_t>(y) * d.row_stride, static_cast<size_t>(d.width) * 2);
  }
  frame.utime = msg.utime;
  frame.sequence = msg.sequence;
  frame.intrinsics = k;
  frame.bgr = bgr;
  frame.depth_mm = depth;
  return true;
}

bool decode_rgbd_frame(const void* data, size_t size, RgbdFrame& frame, std::string* error) {
  if (size > static_cast<size_t>(INT32_MAX)) return fail(error, "rgbd_frame_t: message larger than 2 GiB");
  ropetrack::rgbd_frame_t msg;
  if (msg.decode(data, 0, static_cast<int>(size)) < 0) {
    return fail(error, "rgbd_frame_t: message does not decode (wrong type, fingerprint or truncated)");
  }
  return from_lcm(msg, frame, error);
}

}  // namespace ropetrack
