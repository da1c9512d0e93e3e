// Fuzz target: the YAML config (the whole RopetrackConfig from text) and --set overrides.
// Contract: a valid config, or ConfigError whose message starts with the file name (or "--set").
// Any other exception (yaml-cpp's own, std::bad_alloc, ...) escaping is a bug: ropetrackd maps
// ConfigError to exit 78, and a message without the file and key is no help to anyone.
#include <string>

#include "fuzz_util.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/config/options_io.hpp"

using namespace ropetrack;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes bytes(data, size);
  const unsigned mode = bytes.pick(4);
  const std::string text = bytes.rest_text();
  config::RopetrackConfig config;
  try {
    if (mode == 0) {
      // Overrides: one per line, applied to the defaults.
      std::string line;
      for (char c : text + "\n") {
        if (c != '\n') {
          line += c;
          continue;
        }
        config::apply_option_override(config, line);
        line.clear();
      }
    } else {
      config::load_options_yaml_text(text, config, "fuzz.yaml");
    }
  } catch (const config::ConfigError& e) {
    const char* expected = mode == 0 ? "--set " : "fuzz.yaml: ";
    if (!fuzz::names_input(e.what(), expected))
      fuzz::violation(std::string("error does not name the input: ") + e.what());
    return 0;
  }
  std::string error;
  if (!config.is_valid(&error)) fuzz::violation("a config that loaded is invalid: " + error);
  return 0;
}
