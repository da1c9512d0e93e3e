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
// visited with v.section(name, options) which calls options.visit(v) under that name.
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

namespace ropetrack {

/// Checks every visited field against its range. Used by `validate_options`.
class RangeCheckVisitor {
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
  template <class Options>
  void section(const char* name, Options& options) {
    const std::string saved = prefix_;
    prefix_ += std::string(name) + ".";
    options.visit(*this);
    prefix_ = saved;
  }
  const std::string& error() const { return error_; }

 private:
  std::string prefix_;
  std::string error_;
};

/// Range-checks all fields of `options` (a copy is visited, so `options` stays const). Structs
/// with cross-field rules add them in their own `is_valid` after calling this.
template <class Options>
bool validate_options(const Options& options, std::string* error) {
  Options copy = options;
  RangeCheckVisitor check;
  copy.visit(check);
  if (!check.error().empty()) {
    if (error) *error = check.error();
    return false;
  }
  return true;
}

}  // namespace ropetrack
