#pragma once
// The text track format (docs/design.md, "File formats"): one line per frame,
//   timestamp x0 y0 z0 x1 y1 z1 ... x(N-1) y(N-1) z(N-1)
// timestamp in seconds, nodes in the camera optical frame, metres. '#' starts a comment line.
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ropetrack::formats {

struct TrackFrame {
  double timestamp = 0.0;  ///< s
  Eigen::MatrixX3d nodes;  ///< N x 3
};

/// Coordinates beyond this are refused when a track is read, m: a camera sees a few metres; a
/// value such as 1e308 would turn the errors computed from it into Inf and NaN.
inline constexpr double kMaxTrackCoordinate = 1e3;

/// Writes one line; full round-trip precision (max_digits10), so reading it back is exact.
void write_track_line(std::ostream& out, double timestamp, const Eigen::MatrixX3d& nodes);
/// Reads a whole track. Throws std::runtime_error naming `path`, the line and the fault
/// (unreadable file or a directory, non-numeric field, coordinate count not a multiple of 3, NaN/Inf,
/// a coordinate beyond kMaxTrackCoordinate, node count changing between lines, a timestamp not
/// after the previous line's: unsorted or duplicated).
std::vector<TrackFrame> read_track_file(const std::string& path);
/// Same from a stream; `name` is used in messages.
std::vector<TrackFrame> read_track(std::istream& in, const std::string& name);

/// µs → the text track's seconds, and back (exact for the µs range we use).
inline double utime_to_seconds(int64_t utime) { return static_cast<double>(utime) * 1e-6; }

}  // namespace ropetrack::formats
