#pragma once
// Checks of command-line numbers.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <string>

namespace ropetrack::commands {

/// Number checks whose message shows the value and the rule, not CLI11's 309-digit bound of a double.
inline CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return "'" + text + "' is not a number";
        return v >= 0 ? std::string() : "must be 0 or more, got " + text;
      },
      "NUMBER >= 0");
}
inline CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return "'" + text + "' is not a number";
        return v > 0 ? std::string() : "must be more than 0, got " + text;
      },
      "NUMBER > 0");
}

}  // namespace ropetrack::commands
