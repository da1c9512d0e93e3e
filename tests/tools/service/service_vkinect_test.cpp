// ropetrackd on the virtual Kinect (an OpenNI2 driver loaded from a private driver folder):
// tracking a synthetic scene through the live OpenNI path, READY/WATCHDOG/STATUS on a test
// NOTIFY_SOCKET; a frozen camera stops the watchdog pings; an unplugged camera gives DEVICE_LOST,
// the daemon stays up and streams again when it is plugged back; SIGTERM exits 0 within 1 s.
#include <catch2/catch.hpp>

#include <regex>

#include "ropetrack/estimator/registration/postprocess.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "ropetrack/tracker_status_t.hpp"
#include "service_test_util.hpp"

using namespace std::chrono_literals;
using svc_test::Child;
using svc_test::NotifySocket;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> vkinect_env(const fs::path& dir, const NotifySocket& notify, const std::string& extra = "") {
  std::vector<std::string> env{"LD_LIBRARY_PATH=" + std::string(ROPETRACK_OPENNI2_PRIVATE_DIR),
                               "ROPETRACK_VKINECT_SCENE=static",
                               "ROPETRACK_VKINECT_CONTROL=" + (dir / "control").string(),
                               "NOTIFY_SOCKET=" + notify.path(),
                               "WATCHDOG_USEC=1000000",
                               "LCM_DEFAULT_URL=file://" + (dir / "out.lcmlog").string() + "?mode=w"};
  if (!extra.empty()) env.push_back(extra);
  return env;
}

void control(const fs::path& dir, const std::string& commands) {
  const fs::path tmp = dir / "control.tmp";
  std::ofstream(tmp) << commands;
  fs::rename(tmp, dir / "control");  // the driver polls the file; replace it in one step
}

// Waits for a STATUS= line matching `pattern`.
bool wait_status(NotifySocket& notify, const std::string& pattern, std::chrono::milliseconds timeout) {
  const std::regex re(pattern);
  const auto deadline = svc_test::Clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - svc_test::Clock::now());
    if (left.count() <= 0) return false;
    const auto m = notify.receive(left);
    if (!m) return false;
    if (m->rfind("STATUS=", 0) == 0 && std::regex_search(*m, re)) return true;
  }
}

int frames_in_status(const std::string& status) {
  std::smatch m;
  static const std::regex re(", ([0-9]+) frames,");
  return std::regex_search(status, m, re) ? std::stoi(m[1]) : 0;
}

}  // namespace

TEST_CASE("virtual Kinect -> ropetrackd -> LCM: rope states within the tracker's targets, then SIGTERM", "[service]") {
  const auto dir = svc_test::make_temp_dir("vk");
  NotifySocket notify(dir / "notify.sock");
  std::ofstream(dir / "c.yaml") << "daemon:\n  source: openni\n  status_period: 0.5\n";
  control(dir, "plug\n");
  Child child({svc_test::ropetrackd_path(), "--config", (dir / "c.yaml").string()},
              vkinect_env(dir, notify, "ROPETRACK_VKINECT_LOOP=0"), dir / "out", dir / "err");
  INFO(svc_test::read_text(dir / "err"));
  REQUIRE(notify.wait_for("READY=1", 30s));
  REQUIRE(notify.wait_for("WATCHDOG=1", 5s));
  // The scene has 150 frames at 30 Hz and then stops (LOOP=0): wait until the tracked count in
  // STATUS= stops growing. (A loaded machine may track fewer than 150: a live source drops.)
  int last = -1;
  bool over = false;
  const auto deadline = svc_test::Clock::now() + 40s;
  while (!over && svc_test::Clock::now() < deadline) {
    const auto m = notify.receive(2s);
    if (!m || m->rfind("STATUS=", 0) != 0) continue;
    const int frames = frames_in_status(*m);
    over = frames == last && frames > 0;
    last = frames;
  }
  CHECK(over);
  CHECK(last >= 40);  // see below: a live source drops what the tracker cannot keep up with
  const auto before = svc_test::Clock::now();
  child.signal(SIGTERM);
  const auto status = child.wait_exit(1000ms);
  REQUIRE(status);
  CHECK(svc_test::Clock::now() - before < 1s);
  CHECK(svc_test::exit_code(*status) == 0);

  const auto events = svc_test::read_lcm_log(dir / "out.lcmlog");
  const auto states = svc_test::decode_channel<ropetrack::rope_state_t>(events, "ROPETRACK_ROPE_STATE");
  const auto scene = ropetrack::synthetic::Scene::make("static");
  const Eigen::MatrixX3d truth = scene.render(scene.frame_count() - 1).truth.nodes;  // a still rope
  std::vector<double> errors;
  for (const auto& m : states) {
    if (m.num_nodes == 0 || m.status != ropetrack::rope_state_t::STATUS_TRACKING) continue;
    Eigen::MatrixX3d n(m.num_nodes, 3);
    for (int i = 0; i < m.num_nodes; ++i) n.row(i) << m.positions[i][0], m.positions[i][1], m.positions[i][2];
    const Eigen::MatrixX3d r = ropetrack::registration::resample_equal_arc_length(n, static_cast<int>(truth.rows()));
    errors.push_back(
        std::min((r - truth).rowwise().norm().mean(), (r.colwise().reverse() - truth).rowwise().norm().mean()));
  }
  // A live source drops what the tracker cannot keep up with (the ASan build on a loaded machine
  // tracked 50-60 of the 150, and 39 beside another daemon test), so 30 tracked frames are
  // required here; the accounting of received = tracked + dropped is checked below.
  REQUIRE(errors.size() >= 30);
  double mean = 0;
  for (double e : errors) mean += e / static_cast<double>(errors.size());
  INFO("mean node error " << mean * 1e3 << " mm over " << errors.size() << " frames");
  CHECK(mean < 0.005);
  const auto statuses = svc_test::decode_channel<ropetrack::tracker_status_t>(events, "ROPETRACK_STATUS");
  REQUIRE_FALSE(statuses.empty());
  const auto& final_status = statuses.back();
  INFO(final_status.frames_received << " received, " << final_status.frames_tracked << " tracked, "
                                    << final_status.frames_dropped << " dropped");
  CHECK(final_status.frames_received == final_status.frames_tracked + final_status.frames_dropped);
  CHECK(final_status.frames_received >= 145);  // the camera delivered (nearly) the whole scene
  fs::remove_all(dir);
}

TEST_CASE("virtual Kinect faults: frozen stops the watchdog, unplugged is DEVICE_LOST and recovers", "[service]") {
  const auto dir = svc_test::make_temp_dir("vkfault");
  NotifySocket notify(dir / "notify.sock");
  std::ofstream(dir / "c.yaml") << "daemon:\n  source: openni\n  status_period: 0.5\n  read_timeout_ms: 300\n";
  control(dir, "plug\n");
  Child child({svc_test::ropetrackd_path(), "--config", (dir / "c.yaml").string()}, vkinect_env(dir, notify),
              dir / "out", dir / "err");
  INFO(svc_test::read_text(dir / "err"));
  REQUIRE(notify.wait_for("READY=1", 30s));
  CHECK(notify.count_for("WATCHDOG=1", 2s) >= 2);  // pings every 500 ms while streaming

  control(dir, "freeze\n");  // connected, no frames
  notify.count_for("WATCHDOG=1", 1500ms);  // pings for the frames still queued may come (slow under ASan)
  CHECK(notify.count_for("WATCHDOG=1", 2s) == 0);  // then none: systemd would restart us
  control(dir, "thaw\n");
  CHECK(notify.wait_for("WATCHDOG=1", 5s));

  control(dir, "unplug\n");
  CHECK(wait_status(notify, "device (lost|reconnecting)", 10s));
  CHECK(notify.wait_for("WATCHDOG=1", 3s));  // riding out a known fault: still alive
  CHECK_FALSE(child.wait_exit(0ms));
  control(dir, "plug\n");
  CHECK(wait_status(notify, "device streaming", 20s));
  CHECK(notify.wait_for("WATCHDOG=1", 5s));

  child.signal(SIGTERM);
  const auto status = child.wait_exit(1000ms);
  REQUIRE(status);
  CHECK(svc_test::exit_code(*status) == 0);
  const auto events = svc_test::read_lcm_log(dir / "out.lcmlog");
  std::vector<int8_t> states;
  for (const auto& st : svc_test::decode_channel<ropetrack::tracker_status_t>(events, "ROPETRACK_STATUS")) {
    if (states.empty() || states.back() != st.device_state) states.push_back(st.device_state);
  }
  const auto lost = std::find(states.begin(), states.end(),
                              +ropetrack::tracker_status_t::DEVICE_LOST);  // +: a value, no ODR-use (links at -O2)
  CHECK(lost != states.end());
  CHECK(std::find(lost, states.end(), +ropetrack::tracker_status_t::DEVICE_STREAMING) != states.end());
  fs::remove_all(dir);
}

TEST_CASE(
    "ropetrackd --check-config on the virtual Kinect: daemon.camera_info of another size is 78 and no camera is a note",
    "[service]") {
  const auto dir = svc_test::make_temp_dir("vkcheck");
  NotifySocket notify(dir / "notify.sock");
  const fs::path small = dir / "small.yaml";
  std::ofstream(small)
      << "image_width: 320\nimage_height: 240\ncamera_matrix: {data: [300, 0, 160, 0, 300, 120, 0, 0, 1]}\n";
  const fs::path good = dir / "good.yaml";
  std::ofstream(good)
      << "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [600, 0, 320, 0, 600, 240, 0, 0, 1]}\n";
  std::ofstream(dir / "c.yaml") << "daemon:\n  source: openni\n";
  auto check = [&](const fs::path& camera_info, int* code) {
    Child child({svc_test::ropetrackd_path(), "--config", (dir / "c.yaml").string(), "--check-config", "--set",
                 "daemon.camera_info=" + camera_info.string()},
                vkinect_env(dir, notify), dir / "out", dir / "err");
    const auto status = child.wait_exit(20s);
    REQUIRE(status);
    *code = svc_test::exit_code(*status);
    return svc_test::read_text(dir / "out") + svc_test::read_text(dir / "err");
  };
  control(dir, "plug\n");
  int code = -1;
  std::string output = check(small, &code);
  INFO(output);
  CHECK(code == 78);
  CHECK(output.find(small.string() + ": image 320x240, but the colour stream of openni is 640x480") !=
        std::string::npos);
  output = check(good, &code);
  CHECK(code == 0);
  CHECK(output.find(": OK (source openni") != std::string::npos);
  control(dir, "unplug\n");
  output = check(good, &code);
  CHECK(code == 0);  // the daemon would wait for the camera
  CHECK(output.find("note: waiting for camera: ") != std::string::npos);
  fs::remove_all(dir);
}
