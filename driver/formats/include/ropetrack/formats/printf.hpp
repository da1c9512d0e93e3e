#pragma once
// printf-style formatting into a std::string (table rows, scene descriptions), any length.
#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <string>

namespace ropetrack::formats {

inline std::string printf_string(const char* format, ...) __attribute__((format(printf, 1, 2)));
inline std::string printf_string(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int size = std::vsnprintf(nullptr, 0, format, again);
  va_end(again);
  std::string out(static_cast<size_t>(std::max(size, 0)), '\0');
  if (size > 0) std::vsnprintf(out.data(), out.size() + 1, format, args);
  va_end(args);
  return out;
}

}  // namespace ropetrack::formats
