#include "ropetrack/formats/text_track.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ropetrack {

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
        throw std::runtime_error(name + ":" + std::to_string(line_no) + ": not a number: '" +
                                 std::string(p, std::find(p, end, ' ')) + "'");
      }
      if (!std::isfinite(v)) {
        throw std::runtime_error(name + ":" + std::to_string(line_no) + ": NaN or Inf value");
      }
      values.push_back(v);
      p = next;
    }
    if (values.size() < 4 || (values.size() - 1) % 3 != 0) {
      throw std::runtime_error(name + ":" + std::to_string(line_no) + ": expected a timestamp and " +
                               "3 coordinates per node, got " + std::to_string(values.size()) +
                               " numbers");
    }
    const Eigen::Index n = static_cast<Eigen::Index>((values.size() - 1) / 3);
    if (node_count >= 0 && n != node_count) {
      throw std::runtime_error(name + ":" + std::to_string(line_no) + ": " + std::to_string(n) +
                               " nodes, but earlier lines have " + std::to_string(node_count));
    }
    node_count = n;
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
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open track file");
  return read_track(in, path);
}

}  // namespace ropetrack
