// Device-to-host timestamp mapping of the live sources (OpenNI, libfreenect), and the host clock.
#include <catch2/catch.hpp>

#include <chrono>

#include "ropetrack/driver/device_clock.hpp"

using ropetrack::driver::DeviceClockMapper;

TEST_CASE("device timestamps map to host time with the first frame's offset", "[driver]") {
  DeviceClockMapper mapper;
  const int64_t host0 = 1'700'000'000'000'000;
  CHECK(mapper.map(5'000'000, host0) == host0);
  // Later frames arriving with the same or more latency keep the spacing of the device clock.
  CHECK(mapper.map(5'033'333, host0 + 33'333) == host0 + 33'333);
  const int64_t late = mapper.map(5'066'666, host0 + 66'666 + 8'000);  // 8 ms transport jitter
  CHECK(std::abs(late - (host0 + 66'666)) < 20);  // barely follows it
  // A frame arriving with less latency than any before lowers the offset at once.
  CHECK(mapper.map(5'100'000, host0 + 100'000 - 2'000) == host0 + 100'000 - 2'000);
}

TEST_CASE("a slowly drifting device clock is followed, a reset restarts the mapping", "[driver]") {
  DeviceClockMapper mapper(0.05);
  const int64_t host0 = 1'000'000'000;
  int64_t mapped = 0;
  // The device clock runs 0.1 % slow: the host sees each frame 33 µs later than the device says.
  for (int i = 0; i < 600; ++i) {
    const uint64_t device = 1'000 + static_cast<uint64_t>(i) * 33'333;
    const int64_t host = host0 + static_cast<int64_t>(i) * 33'366;
    mapped = mapper.map(device, host);
    if (i == 599) CHECK(std::abs(mapped - host) < 1'000);
  }
  // Device reset: its clock starts again from a small value.
  CHECK(mapper.map(500, host0 + 50'000'000) == host0 + 50'000'000);
}

TEST_CASE("the host clock reads as Unix time and never goes back", "[driver]") {
  // It is the monotonic clock with a wall-clock label taken once (issue 23: a wall-clock step is
  // not a camera event); a step of the wall clock itself is tested on the daemon with libfaketime
  // (faults_vkinect_test).
  const auto wall_us = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const int64_t first = ropetrack::driver::host_clock_us();
  CHECK(std::abs(first - wall_us()) < 1'000'000);  // no step here: within a second of the wall clock
  int64_t previous = first;
  int back = 0;
  for (int i = 0; i < 100000; ++i) {
    const int64_t now = ropetrack::driver::host_clock_us();
    back += now < previous;
    previous = now;
  }
  CHECK(back == 0);
}
