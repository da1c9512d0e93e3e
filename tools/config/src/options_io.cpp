#include "ropetrack/config/options_io.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ropetrack::config {

namespace detail {

namespace {
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}
}  // namespace

std::string did_you_mean(const std::string& key, const std::vector<std::string>& candidates,
                         const std::string& prefix) {
  // The allowance grows with the last component of the key (a section prefix is not a typo's room).
  const size_t dot = key.rfind('.');
  const size_t tail = dot == std::string::npos ? key.size() : key.size() - dot - 1;
  const size_t limit = std::clamp<size_t>(tail / 4, 1, 3);
  size_t best = limit + 1;
  std::string nearest;
  for (const std::string& c : candidates) {
    const size_t d = edit_distance(key, c);
    if (d < best) {
      best = d;
      nearest = c;
    }
  }
  return nearest.empty() ? std::string() : "; did you mean '" + prefix + nearest + "'?";
}

std::string shortest_number(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

}  // namespace detail

std::string read_config_file(const std::string& path) {
  // Bounded: a config is a few kB; a huge file or one that never ends is refused by name.
  constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::is_directory(status))
    throw ConfigError(path + ": is a directory, expected a config file");
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw ConfigError(path + ": not a regular file (a FIFO or device is not read)");
  }
  if (const auto size = std::filesystem::file_size(path, ec); !ec && size > kMaxConfigBytes) {
    throw ConfigError(path + ": " + std::to_string(size) + " bytes is larger than the 1 MB limit of a config file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw ConfigError(path + ": read error");
  return text.str();
}

}  // namespace ropetrack::config
