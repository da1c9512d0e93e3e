#pragma once
// Shared by the fuzz targets: a contract violation aborts (libFuzzer and the replay runner both
// report an abort as a crash), and a small reader that turns fuzz bytes into choices.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace ropetrack::fuzz {

[[noreturn]] inline void violation(const std::string& what) {
  std::fprintf(stderr, "fuzz contract violated: %s\n", what.c_str());
  std::abort();
}

/// True when `text` starts with `prefix`: every error must name its input first.
inline bool names_input(const std::string& text, const std::string& prefix) {
  return text.compare(0, prefix.size(), prefix) == 0;
}

/// The contract of a text reader's error: it names the file (`prefix`, e.g. "fuzz.txt:") and
/// shows no control byte of the input raw.
inline void check_text_error(const std::string& what, const std::string& prefix) {
  if (!names_input(what, prefix)) violation("error does not name the file: " + what);
  for (const char c : what) {
    if (static_cast<unsigned char>(c) < 0x20) violation("control byte in the error: " + what);
  }
}

/// Consumes the fuzz input front to back; past the end every read returns 0.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint16_t u16() { return static_cast<uint16_t>(byte() | (byte() << 8)); }
  uint32_t u32() { return static_cast<uint32_t>(u16()) | (static_cast<uint32_t>(u16()) << 16); }
  int64_t i64() { return static_cast<int64_t>(static_cast<uint64_t>(u32()) | (static_cast<uint64_t>(u32()) << 32)); }
  double f64() {
    const uint64_t bits = static_cast<uint64_t>(i64());
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  /// 0..n-1
  unsigned pick(unsigned n) { return n ? byte() % n : 0; }
  size_t left() const { return size_ - pos_; }
  const uint8_t* rest() const { return data_ + pos_; }
  std::string rest_text() const { return std::string(reinterpret_cast<const char*>(data_ + pos_), size_ - pos_); }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace ropetrack::fuzz
