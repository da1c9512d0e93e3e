#include "ropetrack/formats/tum.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "ropetrack/estimator/printable.hpp"

namespace ropetrack::formats {

std::vector<TumIndexEntry> parse_tum_index(const std::string& text, const std::string& name) {
  std::vector<TumIndexEntry> entries;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line.substr(first));
    std::string stamp, file, extra;
    fields >> stamp >> file;
    const auto where = name + ":" + std::to_string(line_no);
    if (file.empty()) throw std::runtime_error(where + ": expected 'timestamp file'");
    if (fields >> extra) throw std::runtime_error(where + ": unexpected third field " + quote_input(extra));
    double t = 0;
    auto [p, ec] = std::from_chars(stamp.data(), stamp.data() + stamp.size(), t);
    if (ec != std::errc() || p != stamp.data() + stamp.size() || !std::isfinite(t) || t < 0) {
      throw std::runtime_error(where + ": bad timestamp " + quote_input(stamp));
    }
    // Frame times are int64 microseconds: beyond ~9.2e12 s they cannot be represented.
    if (t > kMaxTumTimestamp) {
      throw std::runtime_error(where + ": timestamp " + quote_input(stamp) + " is beyond " +
                               std::to_string(static_cast<long long>(kMaxTumTimestamp)) +
                               " s (frame times are int64 microseconds)");
    }
    if (file.find('\0') != std::string::npos)
      throw std::runtime_error(where + ": file " + quote_input(file) + " has a NUL byte in its name");
    if (file.find("..") != std::string::npos || file.front() == '/') {
      throw std::runtime_error(where + ": file " + quote_input(file) + " must be a relative path inside the folder");
    }
    if (!entries.empty() && t < entries.back().timestamp) {
      throw std::runtime_error(where + ": timestamps go backwards");
    }
    entries.push_back({t, file});
  }
  return entries;
}

namespace {
std::string format_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// The shape of a camera file, checked from yaml-cpp's events before any node is built: a node
// tree costs hundreds of bytes a number, so 4 million distortion numbers (8 MB of text) cost about
// 2 GB once loaded. A camera file is a handful of keys, each a number, a name or a short list
// (plumb_bob has 5 coefficients, rational_polynomial 8, a matrix 9 or 12 numbers).
class CameraShapeCheck : public YAML::EventHandler {
 public:
  static constexpr int kMaxListEntries = 16;
  static constexpr int kMaxMapKeys = 64;
  static constexpr int kMaxDepth = 8;
  static constexpr int kMaxNodes = 1024;

  explicit CameraShapeCheck(const std::string& name) : name_(name) {}

  void OnDocumentStart(const YAML::Mark&) override {
    if (++documents_ > 1) throw std::runtime_error(name_ + ": more than one YAML document");
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override { value(); }
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override { value(); }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string& text) override {
    if (!stack_.empty() && stack_.back().map && stack_.back().expecting_key) {
      stack_.back().key = text.substr(0, 40);
    }
    value();
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(false);
  }
  void OnSequenceEnd() override { stack_.pop_back(); }
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(true);
  }
  void OnMapEnd() override { stack_.pop_back(); }

 private:
  struct Level {
    bool map = false;
    bool expecting_key = true;
    int entries = 0;
    std::string key;
  };
  // The keys leading to the current node; without the innermost map's own key for an error of
  // that map itself.
  std::string path(bool innermost_key = true) const {
    std::string out;
    for (size_t i = 0; i < stack_.size(); ++i) {
      const Level& l = stack_[i];
      if (!l.map || l.key.empty() || (!innermost_key && i + 1 == stack_.size())) continue;
      if (!out.empty()) out.push_back('.');
      out.append(l.key);
    }
    return out.empty() ? std::string("the top level") : quote_input(out);
  }
  // A node (scalar, null, alias, or a list or map just opened) inside the current level.
  void value() {
    if (++nodes_ > kMaxNodes) {
      throw std::runtime_error(name_ + ": more than " + std::to_string(kMaxNodes) + " YAML nodes: not a camera file");
    }
    if (stack_.empty()) return;
    Level& top = stack_.back();
    if (top.map) {
      if (top.expecting_key && ++top.entries > kMaxMapKeys) {
        throw std::runtime_error(name_ + ": " + path(false) + " has more than " + std::to_string(kMaxMapKeys) +
                                 " keys");
      }
      top.expecting_key = !top.expecting_key;
      return;
    }
    if (++top.entries > kMaxListEntries) {
      throw std::runtime_error(name_ + ": " + path() + " has more than " + std::to_string(kMaxListEntries) +
                               " entries (a camera file's lists are short: plumb_bob has 5 coefficients, a matrix 9 "
                               "or 12 numbers)");
    }
  }
  void open(bool map) {
    value();
    if (static_cast<int>(stack_.size()) >= kMaxDepth) {
      throw std::runtime_error(name_ + ": " + path() + " nests deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    Level level;
    level.map = map;
    stack_.push_back(level);
  }

  const std::string& name_;
  std::vector<Level> stack_;
  int documents_ = 0;
  int nodes_ = 0;
};

void check_camera_shape(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  CameraShapeCheck check(name);
  try {
    while (parser.HandleNextDocument(check)) {
    }
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(name + ": not valid YAML: " + e.what());
  }
}

TumCamera parse_camera(const std::string& text, const std::string& name) {
  TumCamera cam;
  YAML::Node root;
  check_camera_shape(text, name);
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(name + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error(name + ": expected a mapping");
  auto get_int = [&](const char* key) {
    const YAML::Node n = root[key];
    if (!n || !n.IsScalar()) throw std::runtime_error(name + ": missing " + key);
    try {
      return n.as<int>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(name + ": " + key + ": expected an integer");
    }
  };
  auto get_data = [&](const char* key, size_t count, bool required) {
    std::vector<double> out;
    const YAML::Node n = root[key];
    if (!n) {
      if (required) throw std::runtime_error(name + ": missing " + key);
      return out;
    }
    // operator[] on a scalar or a list throws yaml-cpp's own error, which would not name the file.
    if (!n.IsMap()) throw std::runtime_error(name + ": " + key + ": expected a mapping with 'data'");
    const YAML::Node data = n["data"];
    if (!data || !data.IsSequence()) throw std::runtime_error(name + ": " + key + ".data: expected a list");
    try {
      for (const auto& v : data) out.push_back(v.as<double>());
    } catch (const YAML::Exception&) {
      throw std::runtime_error(name + ": " + key + ".data: expected numbers");
    }
    if (count && out.size() != count) {
      throw std::runtime_error(name + ": " + key + ".data: expected " + std::to_string(count) + " numbers, got " +
                               std::to_string(out.size()));
    }
    for (double v : out) {
      if (!std::isfinite(v)) throw std::runtime_error(name + ": " + key + ".data: NaN or Inf");
    }
    return out;
  };
  cam.intrinsics.width = get_int("image_width");
  cam.intrinsics.height = get_int("image_height");
  const auto k = get_data("camera_matrix", 9, true);
  cam.intrinsics.fx = k[0];
  cam.intrinsics.cx = k[2];
  cam.intrinsics.fy = k[4];
  cam.intrinsics.cy = k[5];
  const auto dist = get_data("distortion_coefficients", 0, false);
  for (size_t i = 0; i < std::min<size_t>(5, dist.size()); ++i) cam.intrinsics.distortion[i] = dist[i];
  if (std::any_of(dist.begin(), dist.end(), [](double v) { return v != 0; })) {
    cam.warnings.push_back("distortion_coefficients are not zero and are ignored (the images are taken as rectified)");
  }
  if (k[1] != 0) cam.warnings.push_back("camera_matrix skew " + format_number(k[1]) + " is not zero and is ignored");
  if (const YAML::Node s = root["depth_scale"]) {
    try {
      cam.depth_scale = s.as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(name + ": depth_scale: expected a number");
    }
    if (!std::isfinite(cam.depth_scale) || cam.depth_scale <= 0) {
      throw std::runtime_error(name + ": depth_scale must be a positive number");
    }
    if (cam.depth_scale < kMinDepthScale || cam.depth_scale > kMaxDepthScale) {
      throw std::runtime_error(name + ": depth_scale " + format_number(cam.depth_scale) + " is out of range [" +
                               format_number(kMinDepthScale) + ", " + format_number(kMaxDepthScale) +
                               "] (depth units per metre)");
    }
  }
  std::string error;
  if (!cam.intrinsics.is_valid(&error)) throw std::runtime_error(name + ": " + error);
  return cam;
}
}  // namespace

TumCamera parse_tum_camera_yaml(const std::string& text, const std::string& name) {
  try {
    return parse_camera(text, name);
  } catch (const YAML::Exception& e) {  // any other yaml-cpp error: still name the file
    throw std::runtime_error(name + ": " + e.what());
  }
}

}  // namespace ropetrack::formats
