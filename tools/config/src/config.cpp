#include "ropetrack/config/config.hpp"

#include <iostream>

#include "ropetrack/config/options_io.hpp"

namespace ropetrack::config {
namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

const RenamedKey* find_renamed(const std::string& path) {
  for (const RenamedKey& r : renamed_keys()) {
    if (path == r.old_path) return &r;
  }
  return nullptr;
}

std::string rename_message(const RenamedKey& r) {
  if (*r.new_path == '\0') return std::string(r.old_path) + " is deprecated and ignored: " + r.note;
  return std::string(r.old_path) + " is deprecated: read as " + r.new_path + " (" + r.note + ")";
}

// Moves each old key of the YAML tree to its new place. Both given: refused (which one is meant
// is not for the loader to guess).
void rename_keys(YAML::Node& root, const std::string& where, std::vector<std::string>& warnings) {
  for (const RenamedKey& r : renamed_keys()) {
    const auto old_parts = split_path(r.old_path);
    YAML::Node parent = root;
    bool present = true;
    for (size_t i = 0; i + 1 < old_parts.size(); ++i) {
      if (!parent.IsMap() || !parent[old_parts[i]] || !parent[old_parts[i]].IsMap()) {
        present = false;
        break;
      }
      parent.reset(parent[old_parts[i]]);  // rebind (operator= would assign the value)
    }
    if (!present || !parent.IsMap() || !parent[old_parts.back()]) continue;
    const YAML::Node value = YAML::Clone(parent[old_parts.back()]);
    parent.remove(old_parts.back());
    warnings.push_back(where + ": " + rename_message(r));
    if (*r.new_path == '\0') continue;
    const auto new_parts = split_path(r.new_path);
    YAML::Node target = root;
    for (size_t i = 0; i + 1 < new_parts.size(); ++i) {
      if (!target[new_parts[i]] || target[new_parts[i]].IsNull())
        target[new_parts[i]] = YAML::Node(YAML::NodeType::Map);
      if (!target[new_parts[i]].IsMap()) throw ConfigError(where + ": " + new_parts[i] + ": expected a mapping");
      target.reset(target[new_parts[i]]);
    }
    if (target[new_parts.back()]) {
      throw ConfigError(where + ": both " + r.old_path + " (deprecated) and " + r.new_path + " are set; keep " +
                        r.new_path);
    }
    target[new_parts.back()] = value;
  }
}

}  // namespace

const std::vector<RenamedKey>& renamed_keys() {
  static const std::vector<RenamedKey> keys = {
      // One rope, one section.
      {"tracking.rope_radius", "rope.radius", "the rope section holds the rope's geometry"},
      {"simulation.radius_m", "rope.radius", "the rope section holds the rope's geometry"},
      {"simulation.rope_length_m", "rope.length", "the rope section holds the rope's geometry"},
      {"registration.postprocess.rope_length", "rope.length", "the rope section holds the rope's geometry"},
      {"registration.spr.surface_offset", "", "the tracker corrects the cloud for rope.radius itself"},
      // SI units are not written in key names (non-SI ones are: depth_mm, read_timeout_ms).
      {"simulation.nominal_frame_period_s", "simulation.nominal_frame_period", "SI units are not in key names"},
      {"simulation.max_frame_gap_s", "simulation.max_frame_gap", "SI units are not in key names"},
      {"simulation.table_clearance_m", "simulation.table_clearance", "SI units are not in key names"},
      {"simulation.max_joint_angle_rad", "simulation.max_joint_angle", "SI units are not in key names"},
      {"simulation.density_kg_m3", "simulation.density", "SI units are not in key names"},
      {"simulation.gravity_m_s2", "simulation.gravity", "SI units are not in key names"},
      {"controller.kp_n_per_m", "controller.kp", "SI units are not in key names"},
      {"controller.kd_n_s_per_m", "controller.kd", "SI units are not in key names"},
      {"controller.implicit_refresh_m", "", "the implicit system is factorised at every sub-step"},
      {"controller.implicit_refresh", "",
       "the implicit system is factorised at every sub-step (a reused factor let the rope run away at 2 sub-steps)"},
      {"controller.derivative_filter_s", "controller.derivative_filter", "SI units are not in key names"},
      {"controller.max_node_error_m", "controller.max_node_error", "SI units are not in key names"},
      {"controller.max_target_jump_m", "controller.max_target_jump", "SI units are not in key names"},
      {"controller.max_below_table_m", "controller.max_below_table", "SI units are not in key names"},
      {"daemon.status_period_s", "daemon.status_period", "SI units are not in key names"},
      {"daemon.reopen_interval_s", "daemon.reopen_interval", "SI units are not in key names"},
  };
  return keys;
}

RopetrackConfig load_config(const std::string& path, const std::vector<std::string>& overrides,
                            std::vector<std::string>* warnings, const RopetrackConfig& defaults) {
  std::vector<std::string> notes;
  RopetrackConfig config = defaults;
  if (!path.empty()) {
    const std::string text = read_config_file(path);
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(path + ": not valid YAML: " + e.what());
    }
    if (root.IsMap()) {
      rename_keys(root, path, notes);
      load_options_yaml_text(YAML::Dump(root), config, path, /*validate=*/false);
    } else {
      load_options_yaml_text(text, config, path, /*validate=*/false);  // its own message
    }
  }
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    const RenamedKey* renamed = eq == std::string::npos ? nullptr : find_renamed(o.substr(0, eq));
    if (!renamed) {
      apply_option_override(config, o, /*validate=*/false);
      continue;
    }
    notes.push_back("--set " + rename_message(*renamed));
    if (*renamed->new_path != '\0') {
      apply_option_override(config, std::string(renamed->new_path) + o.substr(eq), /*validate=*/false);
    }
  }
  std::string error;
  if (!config.is_valid(&error)) {
    std::string where = path.empty() ? "" : path;
    if (!overrides.empty()) where += std::string(where.empty() ? "" : " with ") + "--set";
    throw ConfigError((where.empty() ? "config" : where) + ": " + error);
  }
  for (const auto& n : notes) {
    if (warnings)
      warnings->push_back(n);
    else
      std::cerr << "warning: " << n << "\n";
  }
  return config;
}

std::string default_config_yaml() {
  return "# ropetrack configuration: every key with its default, range and meaning.\n"
         "# Generated by `ropetrack config --defaults`; unknown keys are refused at load.\n" +
         dump_options_yaml(RopetrackConfig{});
}

}  // namespace ropetrack::config
