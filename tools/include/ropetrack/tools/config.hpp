#pragma once
// The one config file of ropetrack: a `daemon:` section (ropetrackd only) and the tracker's
// sections (perception, registration, simulation, controller, tracking). Unknown keys, wrong types
// and out-of-range values are refused at load with a message naming the file and the key.
#include <string>
#include <vector>

#include "ropetrack/estimator/tracker/tracker_config.hpp"
#include "ropetrack/tools/daemon_options.hpp"

namespace ropetrack::tools {

struct RopetrackConfig {
  DaemonOptions daemon;
  TrackerConfig tracker;

  template <class V>
  void visit(V& v) {
    v.section("daemon", daemon);
    tracker.visit(v);
  }
  bool is_valid(std::string* error) const {
    std::string e;
    if (!daemon.is_valid(&e)) {
      if (error) *error = "daemon." + e;
      return false;
    }
    return tracker.is_valid(error);
  }
};

/// Defaults, then `path` (if not empty), then each "key=value" override. Throws ConfigError.
RopetrackConfig load_config(const std::string& path, const std::vector<std::string>& overrides = {});

/// The documented defaults as YAML (what `ropetrack config --defaults` prints, and etc/ ships).
std::string default_config_yaml();

}  // namespace ropetrack::tools
