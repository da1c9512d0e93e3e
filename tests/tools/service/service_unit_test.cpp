// Pieces of ropetrackd: the frame queue, the sd_notify protocol, logging, message conversion,
// the daemon options and the shipped default config.
#include <catch2/catch.hpp>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "ropetrack/config/config.hpp"
#include "ropetrack/config/daemon_options.hpp"
#include "ropetrack/service/frame_queue.hpp"
#include "ropetrack/service/lcm_publisher.hpp"
#include "ropetrack/service/logging.hpp"
#include "ropetrack/config/options_io.hpp"
#include "ropetrack/service/sd_notify.hpp"
#include "service_test_util.hpp"

using ropetrack::config::ConfigError;
using ropetrack::config::DaemonOptions;
using ropetrack::config::load_config;
using ropetrack::config::load_options_yaml_text;
using ropetrack::config::LogLevel;
using ropetrack::config::parse_log_level;
using ropetrack::config::RopetrackConfig;
using ropetrack::driver::DeviceState;

using namespace ropetrack;
using namespace ropetrack::service;
using namespace std::chrono_literals;

TEST_CASE("frame queue: live push drops the oldest and counts it", "[service]") {
  BoundedQueue<int> q(2);
  CHECK(q.push_drop_oldest(1));
  CHECK(q.push_drop_oldest(2));
  CHECK_FALSE(q.push_drop_oldest(3));  // 1 dropped
  CHECK(q.dropped() == 1);
  int v = 0;
  REQUIRE(q.pop_for(v, 0ms) == PopResult::kItem);
  CHECK(v == 2);
  REQUIRE(q.pop_for(v, 0ms) == PopResult::kItem);
  CHECK(v == 3);
  CHECK(q.pop_for(v, 1ms) == PopResult::kTimeout);
  q.close();
  CHECK(q.pop_for(v, 1s) == PopResult::kClosed);
  CHECK_FALSE(q.push_drop_oldest(4));
}

TEST_CASE("frame queue: offline push waits for room and loses nothing", "[service]") {
  BoundedQueue<int> q(1);
  REQUIRE(q.push_wait(1));
  std::atomic<bool> pushed{false};
  std::thread producer([&] {
    q.push_wait(2);  // blocks until the consumer takes 1
    pushed = true;
  });
  int v = 0;
  REQUIRE(q.pop_for(v, 1s) == PopResult::kItem);
  CHECK(v == 1);
  REQUIRE(q.pop_for(v, 5s) == PopResult::kItem);
  CHECK(v == 2);
  producer.join();
  CHECK(pushed);
  CHECK(q.dropped() == 0);
  // close() wakes a producer waiting for room; items queued before close are still delivered.
  REQUIRE(q.push_wait(3));
  std::thread blocked([&] { CHECK_FALSE(q.push_wait(4)); });
  q.close();
  blocked.join();
  REQUIRE(q.pop_for(v, 0ms) == PopResult::kItem);
  CHECK(v == 3);
  CHECK(q.pop_for(v, 0ms) == PopResult::kClosed);
}

TEST_CASE("sd_notify: datagrams reach a path socket and an abstract socket", "[service]") {
  const auto dir = svc_test::make_temp_dir("notify");
  svc_test::NotifySocket socket(dir / "notify.sock");
  std::string error;
  REQUIRE(send_notify_datagram(socket.path(), "READY=1\nSTATUS=hello", &error));
  CHECK(socket.receive(1s) == std::optional<std::string>("READY=1\nSTATUS=hello"));

  // Abstract namespace: '@' in NOTIFY_SOCKET stands for the leading NUL.
  const std::string name = "ropetrack-test-" + std::to_string(::getpid());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path + 1, name.data(), name.size());
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&a),
                 static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size())) == 0);
  SystemdNotifier notifier("@" + name, std::nullopt);
  REQUIRE(notifier.watchdog_ping());
  char buffer[64] = {};
  pollfd p{fd, POLLIN, 0};
  REQUIRE(::poll(&p, 1, 1000) == 1);
  const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
  CHECK(std::string(buffer, static_cast<size_t>(n)) == "WATCHDOG=1");
  ::close(fd);

  CHECK_FALSE(send_notify_datagram("relative.sock", "READY=1", &error));
  CHECK(error.find("absolute path") != std::string::npos);
  CHECK_FALSE(send_notify_datagram((dir / "nobody.sock").string(), "READY=1", &error));
  CHECK(SystemdNotifier("", std::nullopt).notify("READY=1"));  // disabled: a no-op
  std::filesystem::remove_all(dir);
}

TEST_CASE("sd_notify: WATCHDOG_USEC counts only for the process named by WATCHDOG_PID", "[service]") {
  setenv("NOTIFY_SOCKET", "/run/test.sock", 1);
  setenv("WATCHDOG_USEC", "3000000", 1);
  unsetenv("WATCHDOG_PID");
  {
    SystemdNotifier n;
    CHECK(n.enabled());
    REQUIRE(n.watchdog_timeout());
    CHECK(n.watchdog_timeout()->count() == 3000000);
  }
  setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  CHECK(SystemdNotifier().watchdog_timeout());
  setenv("WATCHDOG_PID", "1", 1);
  CHECK_FALSE(SystemdNotifier().watchdog_timeout());
  setenv("WATCHDOG_USEC", "soon", 1);
  unsetenv("WATCHDOG_PID");
  CHECK_FALSE(SystemdNotifier().watchdog_timeout());
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  CHECK_FALSE(SystemdNotifier().enabled());
}

TEST_CASE("logging: journal lines carry the priority and no timestamp, rate limiting counts", "[service]") {
  int pipe_fds[2];
  REQUIRE(::pipe(pipe_fds) == 0);
  LogConfig config;
  config.fd = pipe_fds[1];
  config.journal = true;
  config.level = LogLevel::kInfo;
  configure_logging(config);
  log_warning("camera\nlost");
  log_debug("not shown at info");
  log_error("boom");
  config.journal = false;
  configure_logging(config);
  log_info("plain");
  RateLimitedLog limited(10s);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(limited.log_at(LogLevel::kWarning, "drop", t0));
  CHECK_FALSE(limited.log_at(LogLevel::kWarning, "drop", t0 + 1s));
  CHECK_FALSE(limited.log_at(LogLevel::kWarning, "drop", t0 + 2s));
  CHECK(limited.log_at(LogLevel::kWarning, "drop", t0 + 11s));
  configure_logging(LogConfig{});
  ::close(pipe_fds[1]);
  std::string text;
  char buffer[4096];
  ssize_t n;
  while ((n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0) text.append(buffer, static_cast<size_t>(n));
  ::close(pipe_fds[0]);
  const auto lines = svc_test::lines_of(text);
  REQUIRE(lines.size() == 5);
  CHECK(lines[0] == "<4>camera lost");
  CHECK(lines[1] == "<3>boom");
  CHECK(lines[2].find(" ropetrackd info: plain") != std::string::npos);
  CHECK(lines[2][4] == '-');  // starts with the date
  CHECK(lines[3].find("warning: drop") != std::string::npos);
  CHECK(lines[4].find("drop (2 more since the last report)") != std::string::npos);
  LogLevel level;
  CHECK(parse_log_level("warn", level));
  CHECK(level == LogLevel::kWarning);
  CHECK_FALSE(parse_log_level("loud", level));
}

TEST_CASE("messages: a track result becomes rope_state_t and point_cloud_t", "[service]") {
  tracker::TrackResult r;
  r.utime = 1234567;
  r.sequence = 42;
  r.status = tracker::TrackingStatus::kOccluded;
  r.has_state = true;
  r.nodes = Eigen::MatrixX3d::Random(3, 3);
  r.velocities = Eigen::MatrixX3d::Constant(3, 3, 0.5);
  r.registered_nodes = r.nodes * 2;
  r.node_visible = {1, 0, 1};
  r.rope_length = 0.9;
  r.cloud.points = Eigen::MatrixX3d::Random(2, 3);
  r.cloud.recovered = {0, 1};

  const auto state = wire::make_rope_state_msg(r, "camera_optical", 2000000, 3.5f);
  CHECK(state.utime == 1234567);
  CHECK(state.publish_utime == 2000000);
  CHECK(state.sequence == 42);
  CHECK(state.status == +ropetrack::rope_state_t::STATUS_OCCLUDED);
  REQUIRE(state.num_nodes == 3);
  CHECK(state.positions[2][1] == r.nodes(2, 1));
  CHECK(state.velocities[1][0] == 0.5);
  CHECK(state.registered_positions[0][2] == r.registered_nodes(0, 2));
  CHECK(state.visible == std::vector<int8_t>{1, 0, 1});
  CHECK(state.latency_ms == 3.5f);
  // Round trip through the wire format.
  std::vector<uint8_t> bytes(static_cast<size_t>(state.getEncodedSize()));
  REQUIRE(state.encode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
  ropetrack::rope_state_t back;
  REQUIRE(back.decode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
  CHECK(back.positions == state.positions);

  const auto cloud = wire::make_point_cloud_msg(r, "camera_optical");
  REQUIRE(cloud.num_points == 2);
  CHECK(cloud.points[1][2] == static_cast<float>(r.cloud.points(1, 2)));
  CHECK(cloud.source ==
        std::vector<int8_t>{ropetrack::point_cloud_t::SOURCE_OBSERVED, ropetrack::point_cloud_t::SOURCE_RECOVERED});

  tracker::TrackResult empty;  // no state yet (background capture)
  const auto none = wire::make_rope_state_msg(empty, "camera_optical", 0, 0);
  CHECK(none.num_nodes == 0);
  CHECK(none.status == +ropetrack::rope_state_t::STATUS_CAPTURING_BACKGROUND);
  bytes.resize(static_cast<size_t>(none.getEncodedSize()));
  CHECK(none.encode(bytes.data(), 0, static_cast<int>(bytes.size())) > 0);
}

TEST_CASE("messages: the status snapshot becomes tracker_status_t", "[service]") {
  StatusSnapshot s;
  s.utime = 5;
  s.source_uri = "openni:VK0001";
  s.device = DeviceState::kLost;
  s.tracking = tracker::TrackingStatus::kTracking;
  s.frame_rate_hz = 29.5;
  s.frames_received = 100;
  s.frames_tracked = 99;
  s.frames_dropped = 1;
  s.stages = {{"segmentation", 1.0, 2.0}, {"total", 5.0, 8.0}};
  s.table.valid = true;
  s.table.plane = Eigen::Vector4d(0, -0.6, -0.8, 1.0);
  s.table.camera_to_world.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  const auto m = make_status_msg(s);
  CHECK(m.device_state == +ropetrack::tracker_status_t::DEVICE_LOST);
  CHECK(m.tracking_status == +ropetrack::rope_state_t::STATUS_TRACKING);
  CHECK(m.frames_dropped == 1);
  REQUIRE(m.num_stages == 2);
  CHECK(m.stage_names[1] == "total");
  CHECK(m.stage_p99_ms[0] == 2.0f);
  CHECK(m.table_valid == 1);
  CHECK(m.table_plane[2] == -0.8);
  CHECK(m.camera_to_world[1][3] == 0.2);  // row-major: translation in the last column
  CHECK(m.camera_to_world[3][3] == 1.0);
  CHECK(wire::ChannelNames::with_prefix("CAM2").status == "CAM2_STATUS");
}

TEST_CASE("daemon options: ranges, prefix, log level, and the key named in errors", "[service]") {
  DaemonOptions d;
  std::string error;
  CHECK(d.is_valid(&error));
  d.channel_prefix = "CAM-1";
  CHECK_FALSE(d.is_valid(&error));
  CHECK(error.find("channel_prefix") != std::string::npos);
  d = DaemonOptions{};
  d.log_level = "loud";
  CHECK_FALSE(d.is_valid(&error));
  d = DaemonOptions{};
  d.queue_depth = 3;
  CHECK_FALSE(d.is_valid(&error));

  RopetrackConfig config;
  try {
    load_options_yaml_text("daemon:\n  queue_depth: 3\n", config, "test.yaml");
    FAIL("accepted queue_depth 3");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find("test.yaml: daemon.queue_depth = 3 is out of range [1, 2]") != std::string::npos);
  }
  config = RopetrackConfig{};  // a failed load leaves the struct half-written
  CHECK_THROWS_WITH(load_options_yaml_text("daemon:\n  publish_frame: true\n", config, "t.yaml"),
                    Catch::Contains("daemon.publish_frame: unknown key"));
  config = RopetrackConfig{};
  CHECK_THROWS_WITH(load_options_yaml_text("daemon:\n  status_period: often\n", config, "t.yaml"),
                    Catch::Contains("daemon.status_period: expected a number"));
  config = RopetrackConfig{};
  CHECK_THROWS_WITH(load_options_yaml_text("daemon:\n  channel_prefix: 'A B'\n", config, "t.yaml"),
                    Catch::Contains("daemon.channel_prefix"));
}

TEST_CASE("LCM URL: configured, else LCM_DEFAULT_URL, else udpm with ttl=0", "[service]") {
  unsetenv("LCM_DEFAULT_URL");
  CHECK(resolve_lcm_url("") == "udpm://239.255.76.67:7667?ttl=0");
  setenv("LCM_DEFAULT_URL", "memq://", 1);
  CHECK(resolve_lcm_url("") == "memq://");
  CHECK(resolve_lcm_url("file:///tmp/x.lcmlog?mode=w") == "file:///tmp/x.lcmlog?mode=w");
  unsetenv("LCM_DEFAULT_URL");
}

TEST_CASE("the shipped /etc/ropetrack/ropetrack.yaml loads and keeps the documented defaults", "[service]") {
  const RopetrackConfig config = load_config(std::string(ROPETRACK_SOURCE_DIR) + "/etc/ropetrack.yaml");
  CHECK(config.daemon.source == "openni");
  CHECK(config.daemon.channel_prefix == "ROPETRACK");
  CHECK(config.daemon.lcm_url.empty());
  CHECK_FALSE(config.daemon.publish_frames);
  std::string error;
  CHECK(config.is_valid(&error));
}
