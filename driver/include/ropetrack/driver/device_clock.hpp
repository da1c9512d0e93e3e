#pragma once
// Time for live cameras (docs/design.md, "Sources"): a frame's utime is the camera's own clock
// mapped onto the host's. The host side is the monotonic clock, labelled once with the wall
// clock: a wall-clock step (an administrator, NTP stepping at boot, a VM resumed) is not a
// camera event, and frames stay evenly spaced and in order through it (issue 23).
#include <cstdint>

namespace ropetrack::driver {

/// µs: the wall clock (µs since the Unix epoch) as read at the process's first call, advanced by
/// the monotonic clock since. Never goes back; after a wall-clock step it differs from the wall
/// clock by the step (the label is not re-anchored, which would be a step in frame times).
int64_t host_clock_us();

/// Maps a device clock (µs, arbitrary epoch) to host time (µs): the offset is fixed at the first
/// frame (host_now - device_ts) and then follows the smallest observed latency (an earlier-than-
/// predicted arrival lowers it at once; a later one raises it by `drift_gain` of the difference per
/// frame, which absorbs clock drift without following transport jitter).
class DeviceClockMapper {
 public:
  explicit DeviceClockMapper(double drift_gain = 1e-3) : drift_gain_(drift_gain) {}
  int64_t map(uint64_t device_us, int64_t host_now_us);
  void reset() { started_ = false; }
  bool started() const { return started_; }

 private:
  double drift_gain_;
  bool started_ = false;
  double offset_us_ = 0;
  uint64_t last_device_us_ = 0;
};

}  // namespace ropetrack::driver
