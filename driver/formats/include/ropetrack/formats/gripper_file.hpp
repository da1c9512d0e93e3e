#pragma once
// grippers.txt of a TUM-layout folder (docs/synthetic.md, "Grippers"): `#` comments, then one line
// per gripper and time, `timestamp id closed x y z [qx qy qz qw]`: seconds on the frames' clock,
// an integer id, closed 0 or 1, the tool centre point in the camera optical frame (m), and an
// optional unit quaternion (identity when left out).
#include <string>
#include <vector>

#include "ropetrack/estimator/grippers.hpp"

namespace ropetrack::formats {

/// Times beyond this are not frame times (int64 µs), and coordinates beyond 1000 m not a robot's.
inline constexpr double kMaxGripperCoordinate = 1000.0;

/// The samples of `text`, in file order. Throws std::runtime_error naming `name`, the line and the
/// fault: a field that is not a number, a count other than 6 or 10, `closed` not 0 or 1, a
/// negative or non-integer id, a NaN, a coordinate beyond kMaxGripperCoordinate, a quaternion
/// not of unit length (within 1e-3), a timestamp before the previous line's (equal times are
/// different grippers at the same time), or the same gripper twice at one time.
std::vector<GripperSample> parse_gripper_file(const std::string& text, const std::string& name);

/// One line of grippers.txt for `s` (the writer of `synth`), with its newline.
std::string format_gripper_line(const GripperSample& s);

}  // namespace ropetrack::formats
