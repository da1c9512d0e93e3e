#include "ropetrack/config/options_io.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace ropetrack::tools {

std::string read_config_file(const std::string& path) {
  // Bounded: a config is a few kB; a huge file or one that never ends is refused by name.
  constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::is_directory(status)) throw ConfigError(path + ": is a directory, expected a config file");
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

}  // namespace ropetrack::tools
