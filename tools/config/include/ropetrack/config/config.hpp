#pragma once
// The one config file of ropetrack: a `daemon:` section (ropetrackd only) and the tracker's
// sections (perception, registration, simulation, controller, tracking). Unknown keys, wrong types
// and out-of-range values are refused at load with a message naming the file and the key.
#include <string>
#include <vector>

#include "ropetrack/estimator/tracker/tracker_config.hpp"
#include "ropetrack/config/daemon_options.hpp"

namespace ropetrack::config {

struct RopetrackConfig {
  DaemonOptions daemon;
  tracker::TrackerConfig tracker;

  template <class V>
  void visit(V& v) {
    v.section("daemon", daemon);
    tracker.visit(v);
  }
  bool is_valid(std::string* error) const { return validate_options(*this, error); }
};

/// `defaults`, then `path` (if not empty), then each "key=value" override; the result is
/// validated once, after every override (cross-key rules do not depend on their order). Keys
/// renamed in this release are read under their new names, each with a line in `warnings` (or on
/// stderr when `warnings` is null). Throws ConfigError. A command whose defaults differ from the
/// tracker's (`register`) passes its own `defaults`; the file and --set still override them.
RopetrackConfig load_config(const std::string& path, const std::vector<std::string>& overrides = {},
                            std::vector<std::string>* warnings = nullptr, const RopetrackConfig& defaults = {});

/// A key renamed in this release: the old name still works, with a warning naming the new one.
/// `new_path` empty: the key is gone (its value now derives from another; said in `note`).
struct RenamedKey {
  const char* old_path;
  const char* new_path;
  const char* note;
};
const std::vector<RenamedKey>& renamed_keys();

/// The documented defaults as YAML (what `ropetrack config --defaults` prints, and etc/ ships).
std::string default_config_yaml();

}  // namespace ropetrack::config
