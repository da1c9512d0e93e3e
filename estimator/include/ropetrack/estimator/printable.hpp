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

/// A whole message for a terminal or the journal: every control byte as \xNN, as printable()
/// does, but a newline kept (a message of several lines) and nothing cut. Used where a command or
/// the daemon prints an error or a log line, so that input quoted raw anywhere inside (a file
/// name, a key, a device string) cannot move the cursor or forge a line.
inline std::string escape_control_bytes(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  size_t start = 0;
  for (size_t i = 0; i <= text.size(); ++i) {
    if (i < text.size() && text[i] != '\n') continue;
    out.append(printable(text.substr(start, i - start), text.size()));
    if (i < text.size()) out.push_back('\n');
    start = i + 1;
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
