#include "ropetrack/formats/text_track.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/formats/input_file.hpp"

namespace ropetrack::formats {

void write_track_line(std::ostream& out, double timestamp, const Eigen::MatrixX3d& nodes) {
  std::ostringstream line;
  line << std::setprecision(std::numeric_limits<double>::max_digits10);
  line << std::fixed << std::setprecision(6) << timestamp;
  line << std::defaultfloat << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (Eigen::Index i = 0; i < nodes.rows(); ++i) {
    line << ' ' << nodes(i, 0) << ' ' << nodes(i, 1) << ' ' << nodes(i, 2);
  }
  line << '\n';
  out << line.str();
}

std::vector<TrackFrame> read_track(std::istream& in, const std::string& name) {
  std::vector<TrackFrame> frames;
  std::string line;
  int line_no = 0;
  Eigen::Index node_count = -1;
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    values.clear();
    const char* p = line.data() + first;
    const char* end = line.data() + line.size();
    while (p < end) {
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      if (p == end) break;
      double v = 0;
      auto [next, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || (next < end && *next != ' ' && *next != '\t')) {
        throw std::runtime_error(name + ":" + std::to_string(line_no) + ": not a number: " +
                                 quote_input(std::string_view(p, static_cast<size_t>(std::find(p, end, ' ') - p)), 40));
      }
      if (!std::isfinite(v)) {
        throw std::runtime_error(name + ":" + std::to_string(line_no) + ": NaN or Inf value");
      }
      // The first number is the timestamp; the rest are coordinates, m.
      if (!values.empty() && std::abs(v) > kMaxTrackCoordinate) {
        std::ostringstream text;
        text << v;
        throw std::runtime_error(name + ":" + std::to_string(line_no) + ": coordinate " + text.str() + " is beyond " +
                                 std::to_string(static_cast<int>(kMaxTrackCoordinate)) + " m");
      }
      values.push_back(v);
      p = next;
    }
    if (values.size() < 4 || (values.size() - 1) % 3 != 0) {
      throw std::runtime_error(name + ":" + std::to_string(line_no) + ": expected a timestamp and " +
                               "3 coordinates per node, got " + std::to_string(values.size()) + " numbers");
    }
    const Eigen::Index n = static_cast<Eigen::Index>((values.size() - 1) / 3);
    if (node_count >= 0 && n != node_count) {
      throw std::runtime_error(name + ":" + std::to_string(line_no) + ": " + std::to_string(n) +
                               " nodes, but earlier lines have " + std::to_string(node_count));
    }
    node_count = n;
    if (!frames.empty() && values[0] <= frames.back().timestamp) {
      std::ostringstream text;
      text << std::setprecision(std::numeric_limits<double>::max_digits10) << values[0] << " is "
           << (values[0] == frames.back().timestamp ? "the same as" : "before") << " the previous line's "
           << frames.back().timestamp;
      throw std::runtime_error(name + ":" + std::to_string(line_no) + ": timestamp " + text.str() +
                               " (a track is in time order, one line per time)");
    }
    TrackFrame f;
    f.timestamp = values[0];
    f.nodes.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) f.nodes(i, k) = values[1 + 3 * i + k];
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<TrackFrame> read_track_file(const std::string& path) {
  if (const std::string problem = input_file_problem(path); !problem.empty() && problem != "no such file") {
    throw std::runtime_error(path + ": " + problem);
  }
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open track file");
  return read_track(in, path);
}

}  // namespace ropetrack::formats
