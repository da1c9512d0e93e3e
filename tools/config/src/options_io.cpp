#include "ropetrack/config/options_io.hpp"

#include <fstream>
#include <sstream>

namespace ropetrack::tools {

std::string read_config_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw ConfigError(path + ": read error");
  return text.str();
}

}  // namespace ropetrack::tools
