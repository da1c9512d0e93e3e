// Publishes one gripper's state to ropetrackd (PREFIX_GRIPPERS, ropetrack.gripper_state_t), as a
// robot controller would from its own loop (docs/design.md, "Grippers"; the daemon reads them with
// `daemon.grippers: true`). Only LCM and the generated header are needed:
//
//   gripper_publisher URL PREFIX ID CLOSED X Y Z [COUNT [RATE_HZ]]
//   gripper_publisher 'udpm://239.255.76.67:7667?ttl=0' ROPETRACK 0 1 0.10 0.05 0.90 90 30
//
// X Y Z: the tool centre point in the camera optical frame, metres. Times are the host clock
// (µs since the epoch), the clock ropetrackd stamps live frames with.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "ropetrack/gripper_state_t.hpp"

namespace {

bool number(const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(out);
}

int usage(const char* why) {
  std::fprintf(stderr, "gripper_publisher: %s\nusage: gripper_publisher URL PREFIX ID CLOSED X Y Z [COUNT [RATE_HZ]]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 8 || argc > 10) return usage("expected 7 to 9 arguments");
  double id = 0, closed = 0, x = 0, y = 0, z = 0, count = 30, rate = 30;
  if (!number(argv[3], id) || id < 0 || id != std::floor(id)) return usage("ID must be a whole number >= 0");
  if (!number(argv[4], closed) || (closed != 0 && closed != 1)) return usage("CLOSED must be 0 or 1");
  if (!number(argv[5], x) || !number(argv[6], y) || !number(argv[7], z))
    return usage("X Y Z must be finite numbers (m)");
  if (argc > 8 && (!number(argv[8], count) || count < 1)) return usage("COUNT must be at least 1");
  if (argc > 9 && (!number(argv[9], rate) || rate <= 0)) return usage("RATE_HZ must be positive");
  lcm::LCM bus(argv[1]);
  if (!bus.good()) {
    std::fprintf(stderr, "gripper_publisher: LCM URL '%s': cannot initialise LCM with it\n", argv[1]);
    return 1;
  }
  const std::string channel = std::string(argv[2]) + "_GRIPPERS";
  ropetrack::gripper_state_t msg;
  msg.frame_name = "camera_optical";
  msg.num_grippers = 1;
  msg.id = {static_cast<int32_t>(id)};
  msg.closed = {closed != 0};
  msg.position = {{x, y, z}};
  msg.orientation = {{0.0, 0.0, 0.0, 1.0}};
  const auto period = std::chrono::duration<double>(1.0 / rate);
  for (int k = 0; k < static_cast<int>(count); ++k) {
    msg.utime =
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count();
    if (bus.publish(channel, &msg) != 0) {
      std::fprintf(stderr, "gripper_publisher: publishing on %s failed\n", channel.c_str());
      return 1;
    }
    std::this_thread::sleep_for(period);  // the controller's period
  }
  std::fprintf(stderr, "gripper_publisher: %d messages on %s\n", static_cast<int>(count), channel.c_str());
  return 0;
}
