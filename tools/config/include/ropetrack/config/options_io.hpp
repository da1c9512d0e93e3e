#pragma once
// YAML <-> Options structs, through the visit protocol of ropetrack/estimator/params.hpp.
// One loader for every stage: unknown keys, wrong types and out-of-range values are refused with a
// message naming the key path (e.g. "config.yaml: registration.spr.beta: expected a number").
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "ropetrack/estimator/params.hpp"
#include "ropetrack/estimator/printable.hpp"

namespace ropetrack::config {

/// Thrown for a bad config file or override; what() names the file and the key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

/// "; did you mean 'PREFIX+KEY'?" for the candidate nearest to `key` by edit distance (at most a
/// quarter of the key's last component, 1 to 3), else "".
std::string did_you_mean(const std::string& key, const std::vector<std::string>& candidates,
                         const std::string& prefix = "");

/// A number as the shortest text that reads back to the same value (std::to_chars): 0.005, not
/// 0.0050000000000000001.
std::string shortest_number(double value);

template <class T>
bool parse_scalar(const YAML::Node& node, T& out) {
  if (!node.IsScalar()) return false;
  const std::string text = node.Scalar();
  if constexpr (std::is_same_v<T, bool>) {
    if (text == "true" || text == "True" || text == "yes" || text == "on") {
      out = true;
      return true;
    }
    if (text == "false" || text == "False" || text == "no" || text == "off") {
      out = false;
      return true;
    }
    return false;
  } else {
    try {
      out = node.as<T>();
    } catch (const YAML::Exception&) {
      return false;
    }
    return true;
  }
}

template <class T>
const char* type_name() {
  if constexpr (std::is_same_v<T, bool>)
    return "true or false";
  else if constexpr (std::is_integral_v<T>)
    return "an integer";
  else
    return "a number";
}

/// Reads fields from a YAML map; records which keys were used so the rest can be refused.
class YamlLoadVisitor {
 public:
  YamlLoadVisitor(const YAML::Node& node, std::string where, std::string prefix)
      : node_(node), where_(std::move(where)), prefix_(std::move(prefix)) {}

  template <class T>
  void operator()(const char* name, T& value, const char* /*doc*/, T /*min*/, T /*max*/) {
    known_.push_back(name);
    const YAML::Node field = node_[name];
    if (!field) return;
    used_.insert(name);
    if (!parse_scalar(field, value)) {
      throw ConfigError(where_ + ": " + prefix_ + name + ": expected " + type_name<T>() + ", got '" + describe(field) +
                        "'");
    }
  }
  void operator()(const char* name, std::string& value, const char* /*doc*/) {
    known_.push_back(name);
    const YAML::Node field = node_[name];
    if (!field) return;
    used_.insert(name);
    if (!field.IsScalar()) throw ConfigError(where_ + ": " + prefix_ + name + ": expected a string");
    value = field.Scalar();
  }
  template <NamedEnum E>
  void operator()(const char* name, E& value, const char* /*doc*/) {
    known_.push_back(name);
    const YAML::Node field = node_[name];
    if (!field) return;
    used_.insert(name);
    if (!field.IsScalar() || !parse_enum(field.Scalar(), value)) {
      throw ConfigError(where_ + ": " + prefix_ + name + ": expected " + enum_choices(value) + ", got '" +
                        describe(field) + "'");
    }
  }
  template <class Options>
  void section(const char* name, Options& options) {
    known_.push_back(name);
    const YAML::Node sub = node_[name];
    if (!sub) return;
    used_.insert(name);
    if (sub.IsNull()) return;  // "section:" with nothing under it keeps the defaults
    if (!sub.IsMap()) throw ConfigError(where_ + ": " + prefix_ + name + ": expected a mapping");
    YamlLoadVisitor inner(sub, where_, prefix_ + name + ".");
    options.visit(inner);
    inner.refuse_unknown();
  }
  void refuse_unknown() const {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      // A list or mapping as a key ("? [a, b]: 1") has no string form: yaml-cpp's conversion would
      // throw its own exception, which names neither the file nor the section.
      if (!it->first.IsScalar()) {
        throw ConfigError(where_ + ": " + prefix_ + "(" + describe(it->first) + " as a key): unknown key");
      }
      const std::string key = it->first.Scalar();
      if (!used_.count(key)) {
        throw ConfigError(where_ + ": " + prefix_ + printable(key) + ": unknown key" +
                          did_you_mean(key, known_, prefix_));
      }
    }
  }

 private:
  static std::string describe(const YAML::Node& n) {
    if (n.IsScalar()) return printable(n.Scalar());
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "null";
  }
  const YAML::Node& node_;
  std::string where_;
  std::string prefix_;
  std::set<std::string> used_;
  std::vector<std::string> known_;  // every key of this section, for "did you mean"
};

/// Sets one field by its dotted path; `found` tells whether any field matched.
class OverrideVisitor {
 public:
  OverrideVisitor(std::string path, std::string value) : path_(std::move(path)), value_(std::move(value)) {}
  template <class T>
  void operator()(const char* name, T& field, const char*, T, T) {
    paths_.push_back(prefix_ + name);
    if (prefix_ + name != path_) return;
    found_ = true;
    YAML::Node node;
    try {
      node = YAML::Load(value_);
    } catch (const YAML::Exception&) {
    }
    if (!parse_scalar(node, field)) {
      throw ConfigError("--set " + printable(path_) + "=" + printable(value_) + ": expected " + type_name<T>());
    }
  }
  void operator()(const char* name, std::string& field, const char*) {
    paths_.push_back(prefix_ + name);
    if (prefix_ + name != path_) return;
    found_ = true;
    field = value_;
  }
  template <NamedEnum E>
  void operator()(const char* name, E& field, const char*) {
    paths_.push_back(prefix_ + name);
    if (prefix_ + name != path_) return;
    found_ = true;
    if (!parse_enum(value_, field)) {
      throw ConfigError("--set " + printable(path_) + "=" + printable(value_) + ": expected " + enum_choices(field));
    }
  }
  template <class Options>
  void section(const char* name, Options& options) {
    const std::string saved = prefix_;
    prefix_ += std::string(name) + ".";
    options.visit(*this);
    prefix_ = saved;
  }
  bool found() const { return found_; }
  /// Every key path visited, for "did you mean".
  const std::vector<std::string>& paths() const { return paths_; }

 private:
  std::string path_, value_, prefix_;
  bool found_ = false;
  std::vector<std::string> paths_;
};

/// Writes defaults with their documentation as commented YAML.
class YamlDumpVisitor {
 public:
  explicit YamlDumpVisitor(std::ostream& out) : out_(out) {}
  template <class T>
  void operator()(const char* name, T& value, const char* doc, T min, T max) {
    if constexpr (std::is_floating_point_v<T>) {
      out_ << indent() << "# " << doc << " [" << shortest_number(min) << ", " << shortest_number(max) << "]\n";
    } else {
      out_ << indent() << "# " << doc << " [" << +min << ", " << +max << "]\n";
    }
    out_ << indent() << name << ": ";
    if constexpr (std::is_same_v<T, bool>)
      out_ << (value ? "true" : "false");
    else if constexpr (std::is_floating_point_v<T>)
      out_ << shortest_number(value);
    else
      out_ << +value;
    out_ << "\n";
  }
  void operator()(const char* name, std::string& value, const char* doc) {
    out_ << indent() << "# " << doc << "\n" << indent() << name << ": \"" << value << "\"\n";
  }
  template <NamedEnum E>
  void operator()(const char* name, E& value, const char* doc) {
    out_ << indent() << "# " << doc << "\n" << indent() << name << ": " << enum_name(value) << "\n";
  }
  template <class Options>
  void section(const char* name, Options& options) {
    out_ << indent() << name << ":\n";
    ++depth_;
    options.visit(*this);
    --depth_;
  }

 private:
  std::string indent() const { return std::string(2 * depth_, ' '); }
  std::ostream& out_;
  int depth_ = 0;
};

template <class Options>
void validate_or_throw(const Options& options, const std::string& where) {
  std::string error;
  if (!options.is_valid(&error)) throw ConfigError(where + ": " + error);
}

}  // namespace detail

/// Loads `options` from the YAML text of a file (`where` names it in messages). Keys absent keep
/// their defaults; unknown keys, wrong types and invalid values throw ConfigError.
template <class Options>
void load_options_yaml_text(const std::string& text, Options& options, const std::string& where, bool validate = true) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ": not valid YAML: " + e.what());
  }
  if (root.IsNull()) {
    if (validate) detail::validate_or_throw(options, where);
    return;
  }
  if (!root.IsMap()) throw ConfigError(where + ": expected a mapping at the top level");
  detail::YamlLoadVisitor visitor(root, where, "");
  options.visit(visitor);
  visitor.refuse_unknown();
  if (validate) detail::validate_or_throw(options, where);
}

/// Reads the file at `path`, then load_options_yaml_text. Throws ConfigError naming the path.
std::string read_config_file(const std::string& path);
template <class Options>
void load_options_yaml(const std::string& path, Options& options) {
  load_options_yaml_text(read_config_file(path), options, path);
}

/// Applies "dotted.key=value" (as given to --set). Throws ConfigError for an unknown key, a bad
/// value or an invalid result.
template <class Options>
void apply_option_override(Options& options, const std::string& assignment, bool validate = true) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set " + printable(assignment) + ": expected key=value");
  }
  detail::OverrideVisitor visitor(assignment.substr(0, eq), assignment.substr(eq + 1));
  options.visit(visitor);
  if (!visitor.found()) {
    const std::string key = assignment.substr(0, eq);
    throw ConfigError("--set " + printable(key) + ": unknown key" + detail::did_you_mean(key, visitor.paths()));
  }
  if (validate) detail::validate_or_throw(options, "--set " + printable(assignment));
}

/// The defaults of `options` as commented YAML (the documented default config file).
template <class Options>
std::string dump_options_yaml(Options options) {
  std::ostringstream out;
  detail::YamlDumpVisitor visitor(out);
  options.visit(visitor);
  return out.str();
}

}  // namespace ropetrack::config
