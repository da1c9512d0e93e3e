#include "ropetrack/formats/point_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/formats/input_file.hpp"

namespace ropetrack::formats {
namespace {

struct Lines {
  std::vector<std::string> lines;
  explicit Lines(const std::string& text) {
    std::string line;
    std::istringstream in(text);
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines.push_back(line);
    }
  }
};

[[noreturn]] void fail(const std::string& name, size_t line_index, const std::string& fault) {
  throw std::runtime_error(name + ":" + std::to_string(line_index + 1) + ": " + fault);
}

std::vector<std::string> split(const std::string& line, bool commas) {
  std::vector<std::string> out;
  std::string token;
  for (char c : line) {
    if (c == ' ' || c == '\t' || (commas && c == ',')) {
      if (!token.empty()) out.push_back(token);
      token.clear();
    } else {
      token += c;
    }
  }
  if (!token.empty()) out.push_back(token);
  return out;
}

double to_double(const std::string& token, const std::string& name, size_t line_index) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(token.c_str(), &end);
  if (token.empty() || end != token.c_str() + token.size())
    fail(name, line_index, quote_input(token, 40) + " is not a number");
  if (errno == ERANGE && std::abs(value) > 1.0) fail(name, line_index, quote_input(token, 40) + " is out of range");
  return value;
}

long to_count(const std::string& token, const std::string& name, size_t line_index) {
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(token.c_str(), &end, 10);
  // ERANGE: a count beyond long (e.g. 10^20) is a hostile or corrupt header, not LONG_MAX.
  if (end != token.c_str() + token.size() || token.empty() || value < 0 ||
      errno == ERANGE) {  // a NUL inside is not an end
    fail(name, line_index, quote_input(token, 40) + " is not a count");
  }
  return value;
}

// Values per PCD field: a data line cannot hold more, and the column sum must not overflow.
constexpr long kMaxPcdCount = 65536;

Eigen::MatrixX3d to_matrix(const std::vector<Eigen::Vector3d>& points) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  return out;
}

Eigen::MatrixX3d parse_xyz(const Lines& text, const std::string& name) {
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; i < text.lines.size(); ++i) {
    std::string line = text.lines[i];
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const auto tokens = split(line, true);
    if (tokens.empty()) continue;
    if (tokens.size() != 3)
      fail(name, i, "expected 3 numbers (x y z), got " + std::to_string(tokens.size()) + " fields");
    points.emplace_back(to_double(tokens[0], name, i), to_double(tokens[1], name, i), to_double(tokens[2], name, i));
  }
  return to_matrix(points);
}

Eigen::MatrixX3d parse_ply(const Lines& text, const std::string& name) {
  struct Element {
    std::string name;
    long count = 0;
    std::vector<std::string> properties;
    bool has_list = false;
  };
  std::vector<Element> elements;
  size_t i = 1;
  bool ascii = false, end_header = false;
  for (; i < text.lines.size(); ++i) {
    const auto tokens = split(text.lines[i], false);
    if (tokens.empty()) continue;
    if (tokens[0] == "format") {
      if (tokens.size() < 2 || tokens[1] != "ascii")
        fail(name, i,
             "only ASCII PLY is supported (format " + (tokens.size() > 1 ? tokens[1] : std::string("?")) + ")");
      ascii = true;
    } else if (tokens[0] == "element") {
      if (tokens.size() != 3) fail(name, i, "malformed element line");
      elements.push_back({tokens[1], to_count(tokens[2], name, i), {}, false});
    } else if (tokens[0] == "property") {
      if (elements.empty()) fail(name, i, "property before any element");
      if (tokens.size() >= 2 && tokens[1] == "list") {
        elements.back().has_list = true;
        elements.back().properties.push_back(tokens.back());
      } else if (tokens.size() == 3) {
        elements.back().properties.push_back(tokens[2]);
      } else {
        fail(name, i, "malformed property line");
      }
    } else if (tokens[0] == "end_header") {
      end_header = true;
      ++i;
      break;
    } else if (tokens[0] != "comment" && tokens[0] != "obj_info") {
      fail(name, i, "unknown PLY header line " + quote_input(tokens[0], 40));
    }
  }
  if (!ascii) fail(name, 0, "PLY header has no 'format ascii' line");
  if (!end_header) fail(name, text.lines.size() - 1, "PLY header has no end_header");
  std::vector<Eigen::Vector3d> points;
  for (const Element& element : elements) {
    int ix = -1, iy = -1, iz = -1;
    for (size_t p = 0; p < element.properties.size(); ++p) {
      if (element.properties[p] == "x") ix = static_cast<int>(p);
      if (element.properties[p] == "y") iy = static_cast<int>(p);
      if (element.properties[p] == "z") iz = static_cast<int>(p);
    }
    const bool vertex = element.name == "vertex";
    if (vertex && (ix < 0 || iy < 0 || iz < 0)) fail(name, 0, "PLY vertex element lacks x, y or z");
    if (vertex && element.has_list) fail(name, 0, "PLY vertex element with list properties is not supported");
    for (long row = 0; row < element.count; ++row, ++i) {
      while (i < text.lines.size() && split(text.lines[i], false).empty()) ++i;
      if (i >= text.lines.size())
        fail(name, text.lines.size() - 1,
             "file ends after " + std::to_string(row) + " of " + std::to_string(element.count) + " " + element.name +
                 " lines");
      if (!vertex) continue;
      const auto tokens = split(text.lines[i], false);
      if (tokens.size() != element.properties.size())
        fail(name, i,
             "expected " + std::to_string(element.properties.size()) + " values, got " + std::to_string(tokens.size()));
      points.emplace_back(to_double(tokens[static_cast<size_t>(ix)], name, i),
                          to_double(tokens[static_cast<size_t>(iy)], name, i),
                          to_double(tokens[static_cast<size_t>(iz)], name, i));
    }
  }
  return to_matrix(points);
}

Eigen::MatrixX3d parse_pcd(const Lines& text, const std::string& name) {
  std::vector<std::string> fields;
  std::vector<long> counts;
  long n_points = -1;
  size_t i = 0;
  bool data = false;
  for (; i < text.lines.size(); ++i) {
    const auto tokens = split(text.lines[i], false);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string& key = tokens[0];
    if (key == "FIELDS") {
      fields.assign(tokens.begin() + 1, tokens.end());
    } else if (key == "COUNT") {
      for (size_t t = 1; t < tokens.size(); ++t) {
        counts.push_back(to_count(tokens[t], name, i));
        // The PCD format gives every field at least one value; a COUNT of 0 would put the next
        // field's column at the same index and let x, y or z point past the end of a row.
        if (counts.back() < 1)
          fail(name, i, "COUNT " + tokens[t] + " is not positive (a field has at least one value)");
        if (counts.back() > kMaxPcdCount) {
          fail(name, i, "COUNT " + tokens[t] + " is larger than " + std::to_string(kMaxPcdCount));
        }
      }
    } else if (key == "POINTS") {
      if (tokens.size() != 2) fail(name, i, "malformed POINTS line");
      n_points = to_count(tokens[1], name, i);
    } else if (key == "DATA") {
      if (tokens.size() != 2 || tokens[1] != "ascii")
        fail(name, i, "only DATA ascii is supported (got " + (tokens.size() > 1 ? tokens[1] : std::string("?")) + ")");
      data = true;
      ++i;
      break;
    } else if (key != "VERSION" && key != "SIZE" && key != "TYPE" && key != "WIDTH" && key != "HEIGHT" &&
               key != "VIEWPOINT") {
      fail(name, i, "unknown PCD header line " + quote_input(key, 40));
    }
  }
  if (!data) fail(name, text.lines.size() == 0 ? 0 : text.lines.size() - 1, "PCD header has no DATA line");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (counts.size() != fields.size()) fail(name, 0, "PCD COUNT and FIELDS differ in length");
  long columns = 0;
  long cx = -1, cy = -1, cz = -1;
  for (size_t f = 0; f < fields.size(); ++f) {
    if (fields[f] == "x") cx = columns;
    if (fields[f] == "y") cy = columns;
    if (fields[f] == "z") cz = columns;
    columns += counts[f];
  }
  if (cx < 0 || cy < 0 || cz < 0) fail(name, 0, "PCD FIELDS lacks x, y or z");
  std::vector<Eigen::Vector3d> points;
  for (; i < text.lines.size(); ++i) {
    const auto tokens = split(text.lines[i], false);
    if (tokens.empty()) continue;
    if (static_cast<long>(tokens.size()) != columns)
      fail(name, i, "expected " + std::to_string(columns) + " values, got " + std::to_string(tokens.size()));
    points.emplace_back(to_double(tokens[static_cast<size_t>(cx)], name, i),
                        to_double(tokens[static_cast<size_t>(cy)], name, i),
                        to_double(tokens[static_cast<size_t>(cz)], name, i));
  }
  if (n_points >= 0 && static_cast<long>(points.size()) != n_points)
    fail(name, text.lines.size() == 0 ? 0 : text.lines.size() - 1,
         "POINTS says " + std::to_string(n_points) + " but the data has " + std::to_string(points.size()));
  return to_matrix(points);
}

}  // namespace

Eigen::MatrixX3d parse_point_text(const std::string& text, const std::string& name) {
  const Lines lines(text);
  size_t first = 0;
  while (first < lines.lines.size() && split(lines.lines[first], false).empty()) ++first;
  if (first < lines.lines.size()) {
    const auto tokens = split(lines.lines[first], false);
    if (first == 0 && tokens.size() == 1 && tokens[0] == "ply") return parse_ply(lines, name);
    for (const std::string& line : lines.lines) {
      const auto t = split(line, false);
      if (t.empty()) continue;
      if (t[0][0] == '#') {
        if (line.find(".PCD") != std::string::npos) return parse_pcd(lines, name);
        continue;  // an xyz comment
      }
      if (t[0] == "VERSION" || t[0] == "FIELDS") return parse_pcd(lines, name);
      break;
    }
  }
  return parse_xyz(lines, name);
}

Eigen::MatrixX3d read_point_file(const std::string& path) {
  if (const std::string problem = input_file_problem(path); !problem.empty() && problem != "no such file") {
    throw std::runtime_error(path + ": " + problem);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": read error");
  Eigen::MatrixX3d points = parse_point_text(buffer.str(), path);
  if (points.rows() == 0) throw std::runtime_error(path + ": no points (empty file or only comments)");
  return points;
}

void write_xyz(std::ostream& out, const Eigen::MatrixX3d& points) {
  char line[128];
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", points(i, 0), points(i, 1), points(i, 2));
    out << line;
  }
}

}  // namespace ropetrack::formats
