#pragma once
// Point files for `ropetrack register` and friends: xyz text (one "x y z" per line, whitespace or
// commas, '#' comments), PLY ASCII (vertex x/y/z properties) and PCD ASCII (fields x/y/z). The
// format is recognised from the content ("ply" / PCD header), not the extension. Metres.
#include <iosfwd>
#include <string>

#include <Eigen/Core>

namespace ropetrack::formats {

/// Reads the points (N × 3) of an xyz / PLY ASCII / PCD ASCII file. Non-finite values ("nan") are
/// kept. Throws std::runtime_error naming the file, the line and the fault (also for a file
/// without any point).
Eigen::MatrixX3d read_point_file(const std::string& path);

/// Parses the text of a point file; `name` is used in error messages.
Eigen::MatrixX3d parse_point_text(const std::string& text, const std::string& name);

/// Writes one "x y z" line per row with 17 significant digits (reads back bit for bit).
void write_xyz(std::ostream& out, const Eigen::MatrixX3d& points);

}  // namespace ropetrack::formats
