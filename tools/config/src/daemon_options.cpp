#include "ropetrack/config/daemon_options.hpp"

#include <filesystem>
#include <vector>
#include <cmath>
#include <sstream>
#include <system_error>

#include "ropetrack/config/log_level.hpp"
#include "ropetrack/estimator/printable.hpp"

namespace ropetrack::config {

std::string channel_prefix_problem(const std::string& channel_prefix) {
  if (channel_prefix.empty()) return ": must not be empty";
  for (const char c : channel_prefix) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return " = " + quote_input(channel_prefix) + ": only letters, digits and '_' are allowed";
  }
  // LCM refuses channel names over 63 characters (LCM_MAX_CHANNEL_NAME_LENGTH); the longest of
  // ours is PREFIX_ROPE_STATE.
  constexpr size_t kMaxChannel = 63, kLongestSuffix = sizeof("_ROPE_STATE") - 1;
  if (channel_prefix.size() + kLongestSuffix > kMaxChannel) {
    return ": " + std::to_string(channel_prefix.size()) + " characters is too long: LCM channel names are at most " +
           std::to_string(kMaxChannel) + " characters, and " + printable(channel_prefix.substr(0, 8)) +
           "..._ROPE_STATE would be " + std::to_string(channel_prefix.size() + kLongestSuffix);
  }
  return {};
}

bool DaemonOptions::check_fields(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (source.empty()) return fail("source: must not be empty (e.g. openni or synthetic:static)");
  if (const std::string problem = channel_prefix_problem(channel_prefix); !problem.empty()) {
    return fail("channel_prefix" + problem);
  }
  if (frame_compression != "none" && frame_compression != "lossless" && frame_compression != "jpeg")
    return fail("frame_compression = " + quote_input(frame_compression) + ": expected none, lossless or jpeg");
  if (frame_name.empty()) return fail("frame_name: must not be empty");
  if (frame_name.size() > 256) {
    return fail("frame_name: " + std::to_string(frame_name.size()) +
                " characters is too long (at most 256; it is sent with every message)");
  }
  LogLevel level;
  if (!parse_log_level(log_level, level)) {
    return fail("log_level = " + quote_input(log_level) + ": expected error, warning, info or debug");
  }
  if (!record_dir.empty()) {
    const std::string what = "record_dir = " + quote_input(record_dir) + ": ";
    if (record_dir.front() != '/') return fail(what + "must be an absolute path of an existing directory");
    std::error_code ec;
    const auto status = std::filesystem::status(record_dir, ec);  // follows a symlinked directory
    if (!std::filesystem::exists(status)) return fail(what + "no such directory");
    if (!std::filesystem::is_directory(status)) return fail(what + "not a directory");
  }
  if (robot_frame.empty() != camera_from_robot.empty())
    return fail(robot_frame.empty() ? "camera_from_robot is set but robot_frame is empty: name the frame it maps from"
                                    : "robot_frame = " + quote_input(robot_frame) +
                                          " needs camera_from_robot (the hand-eye calibration)");
  if (robot_frame == "camera_optical")
    return fail("robot_frame = \"camera_optical\": that frame needs no transform; leave both empty");
  Eigen::Isometry3d transform;
  std::string why;
  if (!camera_from_robot.empty() && !parse_rigid_transform(camera_from_robot, transform, &why))
    return fail("camera_from_robot = " + quote_input(camera_from_robot) + ": " + why);
  return true;
}

bool parse_rigid_transform(const std::string& text, Eigen::Isometry3d& out, std::string* error) {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  std::vector<double> v;
  std::istringstream in(text);
  std::string token;
  while (in >> token) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(token, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != token.size() || !std::isfinite(x)) return fail(quote_input(token) + " is not a finite number");
    v.push_back(x);
  }
  if (v.size() == 7) {
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      return fail("the quaternion (qx qy qz qw) has norm " + std::to_string(q.norm()) + ", not 1");
    out = Eigen::Isometry3d::Identity();
    out.linear() = q.normalized().toRotationMatrix();
    out.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    return true;
  }
  if (v.size() == 16) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<size_t>(4 * r + c)];
    if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) return fail("the last row of the 4x4 matrix is not 0 0 0 1");
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    if ((r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || r.determinant() < 0)
      return fail("the 3x3 rotation of the matrix is not a rotation (orthonormal, determinant +1)");
    out = Eigen::Isometry3d::Identity();
    out.linear() = r;
    out.translation() = m.topRightCorner<3, 1>();
    return true;
  }
  return fail(std::to_string(v.size()) + " numbers: expected 7 (tx ty tz qx qy qz qw) or 16 (a row-major 4x4 matrix)");
}

}  // namespace ropetrack::config
