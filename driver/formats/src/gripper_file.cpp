#include "ropetrack/formats/gripper_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/formats/tum.hpp"  // kMaxTumTimestamp

namespace ropetrack::formats {
namespace {

bool to_double(const std::string& field, double& v) {
  const auto [p, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  return ec == std::errc() && p == field.data() + field.size();
}

}  // namespace

std::vector<GripperSample> parse_gripper_file(const std::string& text, const std::string& name) {
  std::vector<GripperSample> out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  double previous_time = -1;
  std::set<int> ids_at_time;  // grippers already given at previous_time
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = name + ":" + std::to_string(line_no);
    std::istringstream fields(line.substr(first));
    std::vector<std::string> f;
    for (std::string field; fields >> field;) {
      if (f.size() == 11) break;
      f.push_back(field);
    }
    if (f.size() != 6 && f.size() != 10) {
      throw std::runtime_error(where + ": expected 'timestamp id closed x y z [qx qy qz qw]' (6 or 10 fields), got " +
                               std::to_string(f.size()) + (f.size() == 11 ? " or more" : ""));
    }
    std::vector<double> v(f.size());
    for (size_t i = 0; i < f.size(); ++i) {
      if (!to_double(f[i], v[i]) || !std::isfinite(v[i])) {
        throw std::runtime_error(where + ": field " + std::to_string(i + 1) + " " + quote_input(f[i]) +
                                 " is not a finite number");
      }
    }
    const double t = v[0];
    if (t < 0 || t > kMaxTumTimestamp)
      throw std::runtime_error(where + ": timestamp " + quote_input(f[0]) + " is out of range");
    if (v[1] < 0 || v[1] > 1e6 || v[1] != std::floor(v[1])) {
      throw std::runtime_error(where + ": id " + quote_input(f[1]) + " is not a whole number in 0..1000000");
    }
    if (v[2] != 0 && v[2] != 1) throw std::runtime_error(where + ": closed " + quote_input(f[2]) + " must be 0 or 1");
    for (size_t i = 3; i < 6; ++i) {
      if (std::abs(v[i]) > kMaxGripperCoordinate) {
        throw std::runtime_error(where + ": coordinate " + quote_input(f[i]) + " is beyond " +
                                 std::to_string(static_cast<int>(kMaxGripperCoordinate)) + " m");
      }
    }
    GripperSample s;
    s.utime = static_cast<int64_t>(std::llround(t * 1e6));
    s.state.id = static_cast<int>(v[1]);
    s.state.closed = v[2] == 1;
    s.state.position = Eigen::Vector3d(v[3], v[4], v[5]);
    if (f.size() == 10) {
      s.state.orientation = Eigen::Quaterniond(v[9], v[6], v[7], v[8]);  // w, x, y, z
      if (std::abs(s.state.orientation.norm() - 1.0) > 1e-3) {
        throw std::runtime_error(where + ": the quaternion (qx qy qz qw) is not of unit length");
      }
    }
    // Order and repeats by the time as it is kept (µs): 1000.0000001 s is the same time as 1000 s.
    const double kept = static_cast<double>(s.utime);
    if (kept < previous_time)
      throw std::runtime_error(where + ": timestamp " + quote_input(f[0]) + " is before the previous line's");
    if (kept > previous_time) ids_at_time.clear();
    if (!ids_at_time.insert(s.state.id).second) {
      throw std::runtime_error(where + ": gripper " + std::to_string(s.state.id) + " is given twice at time " + f[0]);
    }
    previous_time = kept;
    out.push_back(s);
  }
  return out;
}

std::string format_gripper_line(const GripperSample& s) {
  const Eigen::Quaterniond& q = s.state.orientation;
  char line[256];
  std::snprintf(line, sizeof line, "%.6f %d %d %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n",
                static_cast<double>(s.utime) * 1e-6, s.state.id, s.state.closed ? 1 : 0, s.state.position.x(),
                s.state.position.y(), s.state.position.z(), q.x(), q.y(), q.z(), q.w());
  return line;
}

}  // namespace ropetrack::formats
