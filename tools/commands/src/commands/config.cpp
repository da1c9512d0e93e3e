// `ropetrack config --defaults | --check FILE`: print the documented defaults, or validate a file.
#include <CLI/CLI.hpp>

#include <iostream>

#include "command.hpp"
#include "ropetrack/config/config.hpp"

namespace ropetrack::commands {
using ropetrack::config::default_config_yaml;
using ropetrack::config::load_config;

namespace {

const CommandRegistration registration{
    "config", "print the default config (documented) or check a config file", [](CLI::App& sub) {
      auto check = std::make_shared<std::string>();
      auto sets = std::make_shared<std::vector<std::string>>();
      auto defaults = std::make_shared<bool>(false);
      sub.add_flag("--defaults", *defaults, "print every key with its default, range and meaning");
      sub.add_option("--check", *check, "validate this config file (exit 1 with the bad key)");
      sub.add_option("--set", *sets, "key=value overrides to validate with --check");
      return [=]() {
        if (*defaults) {
          std::cout << default_config_yaml();
          return 0;
        }
        if (check->empty() && sets->empty()) throw std::runtime_error("give --defaults or --check FILE");
        load_config(*check, *sets);
        std::cout << (check->empty() ? std::string("overrides") : *check) << ": ok\n";
        return 0;
      };
    }};

}  // namespace
}  // namespace ropetrack::commands
