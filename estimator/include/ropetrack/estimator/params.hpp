#pragma once
// Options structs describe their fields through a visitor, so that one generic YAML loader, the
// `--set key=value` overrides, the documentation of defaults and the range checks are written once.
//
//   struct FooOptions {
//     double beta = 0.05;
//     template <class V> void visit(V& v) { v("beta", beta, "kernel width, m", 1e-4, 10.0); }
//   };
//
// A visitor is called as v(name, field&, doc, min, max) for arithmetic fields (bool and enums-as-int
// included; min/max inclusive) and v(name, std::string&, doc) for strings. Nested sections are
// visited with v.section(name, options) which calls options.visit(v) under that name; enum fields
// (see EnumName) with v(name, field, doc).
#include <array>
#include <cmath>
#include <concepts>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

namespace ropetrack {

/// Enum options are written by name: an enum E becomes an option by declaring, next to it,
///   constexpr std::array<EnumName<E>, K> enum_names(E) { return {{{E::kA, "a"}, ...}}; }
/// and is visited as v(name, field, doc).
template <class E>
struct EnumName {
  E value;
  const char* name;
};
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  enum_names(e);
};

template <NamedEnum E>
const char* enum_name(E value) {
  for (const auto& n : enum_names(value)) {
    if (n.value == value) return n.name;
  }
  return "?";
}
template <NamedEnum E>
bool parse_enum(const std::string& text, E& value) {
  for (const auto& n : enum_names(value)) {
    if (text == n.name) {
      value = n.value;
      return true;
    }
  }
  return false;
}
/// "a, b or c", for messages.
template <NamedEnum E>
std::string enum_choices(E value) {
  std::string out;
  const auto names = enum_names(value);
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i].name;
  }
  return out;
}

/// Options structs with rules across fields declare `bool check_fields(std::string* error) const`,
/// whose message starts with the (relative) key it blames; the validator prefixes the key path.
template <class Options>
concept HasFieldChecks = requires(const Options& o, std::string* e) {
  { o.check_fields(e) } -> std::convertible_to<bool>;
};

/// Checks every visited field against its range, then each section's cross-field rules, and
/// names the first fault by its full key path (e.g. "registration.spr.beta = 100 is out of range").
class ValidateVisitor {
 public:
  template <class T>
  void operator()(const char* name, T& value, const char* /*doc*/, T min, T max) {
    if (!error_.empty()) return;
    bool bad = false;
    if constexpr (std::is_floating_point_v<T>) bad = !std::isfinite(value);
    if (bad || value < min || value > max) {
      std::ostringstream os;
      os << prefix_ << name << " = " << +value << " is out of range [" << +min << ", " << +max << "]";
      error_ = os.str();
    }
  }
  void operator()(const char*, std::string&, const char*) {}
  template <NamedEnum E>
  void operator()(const char* name, E& value, const char* /*doc*/) {
    if (!error_.empty()) return;
    if (std::string(enum_name(value)) == "?") {
      error_ = prefix_ + name + " = " + std::to_string(static_cast<long long>(value)) + " is not one of " +
               enum_choices(value);
    }
  }
  template <class Options>
  void section(const char* name, Options& options) {
    const std::string saved = prefix_;
    prefix_ += std::string(name) + ".";
    visit_checked(options);
    prefix_ = saved;
  }
  template <class Options>
  void visit_checked(Options& options) {
    options.visit(*this);
    if constexpr (HasFieldChecks<Options>) {
      std::string e;
      if (error_.empty() && !options.check_fields(&e)) error_ = prefix_ + e;
    }
  }
  const std::string& error() const { return error_; }

 private:
  std::string prefix_;
  std::string error_;
};

/// Validates all fields of `options` and of its sections (a copy is visited, so `options` stays
/// const). The `is_valid` of every options struct is this.
template <class Options>
bool validate_options(const Options& options, std::string* error) {
  Options copy = options;
  ValidateVisitor check;
  check.visit_checked(copy);
  if (!check.error().empty()) {
    if (error) *error = check.error();
    return false;
  }
  return true;
}

}  // namespace ropetrack
