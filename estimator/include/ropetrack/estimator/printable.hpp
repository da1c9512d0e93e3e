#pragma once
// Input quoted in an error message: control bytes (NUL, newline, escape, DEL) become \xNN, so a
// NUL cannot cut the message (what() is a C string) and a file cannot write to the terminal; long
// input is cut with a count of the bytes left out.
#include <cstddef>
#include <string>
#include <string_view>

namespace ropetrack {

inline std::string printable(std::string_view text, size_t max_bytes = 200) {
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  const size_t shown = text.size() > max_bytes ? max_bytes : text.size();
  out.reserve(shown + 16);
  for (size_t i = 0; i < shown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (shown < text.size()) {
    out.append("... (").append(std::to_string(text.size() - shown)).append(" more bytes)");
  }
  return out;
}

/// printable() in single quotes (not named `quoted`: ADL would find std::quoted): 'text'.
inline std::string quote_input(std::string_view text, size_t max_bytes = 200) {
  std::string out(1, '\'');
  out.append(printable(text, max_bytes)).push_back('\'');
  return out;
}

}  // namespace ropetrack
