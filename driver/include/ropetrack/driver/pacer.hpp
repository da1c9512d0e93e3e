#pragma once
// Paces an offline source by its frame timestamps (--realtime): frame i is released no earlier
// than start + (utime_i − utime_0).
#include <chrono>
#include <cstdint>
#include <thread>

namespace ropetrack::driver {

class Pacer {
 public:
  explicit Pacer(bool enabled) : enabled_(enabled) {}
  void wait_for(int64_t utime) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!started_) {
      started_ = true;
      start_ = now;
      first_utime_ = utime;
      return;
    }
    const auto due = start_ + std::chrono::microseconds(utime - first_utime_);
    if (due > now) std::this_thread::sleep_until(due);
  }

 private:
  bool enabled_;
  bool started_ = false;
  std::chrono::steady_clock::time_point start_;
  int64_t first_utime_ = 0;
};

}  // namespace ropetrack::driver
