#include "ropetrack/driver/device_clock.hpp"

#include <chrono>
#include <cmath>

namespace ropetrack::driver {

int64_t host_clock_us() {
  using std::chrono::duration_cast;
  using std::chrono::microseconds;
  const auto monotonic_us = [] {
    return duration_cast<microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  // The label: wall minus monotonic, once (thread-safe static initialisation).
  static const int64_t label_us =
      duration_cast<microseconds>(std::chrono::system_clock::now().time_since_epoch()).count() - monotonic_us();
  return monotonic_us() + label_us;
}

int64_t DeviceClockMapper::map(uint64_t device_us, int64_t host_now_us) {
  const double observed = static_cast<double>(host_now_us) - static_cast<double>(device_us);
  // A device clock that jumps back (device reset) starts the mapping afresh.
  if (!started_ || device_us < last_device_us_) {
    started_ = true;
    offset_us_ = observed;
  } else if (observed < offset_us_) {
    offset_us_ = observed;  // this frame came with less latency than any before
  } else {
    offset_us_ += drift_gain_ * (observed - offset_us_);
  }
  last_device_us_ = device_us;
  return static_cast<int64_t>(std::llround(static_cast<double>(device_us) + offset_us_));
}

}  // namespace ropetrack::driver
