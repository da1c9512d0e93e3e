// The clients of the bus: the types' jars decode every channel as lcm-spy does (type found by
// fingerprint in lcm.spy.LCMTypeDatabase over the class path; bot_core.image_t from
// ropetrack_bot_core_compat.jar), and the Python example prints the rope state from a daemon's log
// (bot_core from the ropetrack package's private fallback).
#include <catch2/catch.hpp>

#include "service_test_util.hpp"
#include "ropetrack/estimator/tracker/track_result.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/wire/lcm_log.hpp"
#include "ropetrack/gripper_state_t.hpp"

#include <fstream>

using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// One daemon run of a synthetic scene with raw frames, shared by the tests below.
const fs::path& session_log() {
  static const fs::path dir = svc_test::make_temp_dir("clients");
  static const fs::path log = [] {
    const fs::path path = dir / "session.lcmlog";
    std::ofstream(dir / "c.yaml") << "daemon:\n  status_period: 0.2\n";
    svc_test::Child child({svc_test::ropetrackd_path(), "--config", (dir / "c.yaml").string(), "--source",
                           "synthetic:static", "--publish-frames", "--lcm-url", "file://" + path.string() + "?mode=w"},
                          {}, dir / "out", dir / "err");
    const auto status = child.wait_exit(120s);
    if (!status || svc_test::exit_code(*status) != 0)
      throw std::runtime_error("ropetrackd failed: " + svc_test::read_text(dir / "err"));
    return path;
  }();
  return log;
}

}  // namespace

TEST_CASE("lcm-spy's type lookup decodes every channel of a daemon session with the types jar", "[service]") {
  const fs::path log = session_log();
  const auto classes = svc_test::make_temp_dir("javac");
  // The class path ropetrack-spy gives lcm-spy without libbot2: our types, then our bot_core copies.
  const std::string classpath = std::string(ROPETRACK_LCM_JAR) + ":" + ROPETRACK_JCHART2D_JAR + ":" +
                                ROPETRACK_TYPES_JAR + ":" + ROPETRACK_BOT_CORE_COMPAT_JAR;
  std::string output;
  REQUIRE(svc_test::run_command("javac -nowarn -cp " + classpath + " -d " + classes.string() + " " +
                                    ROPETRACK_SOURCE_DIR + "/tests/tools/service/java/DecodeLog.java",
                                &output) == 0);
  const int status =
      svc_test::run_command("java -cp " + classes.string() + ":" + classpath + " DecodeLog " + log.string(), &output);
  INFO(output);
  REQUIRE(status == 0);
  CHECK(output.find("ROPETRACK_ROPE_STATE ropetrack.rope_state_t 150") != std::string::npos);
  CHECK(output.find("ROPETRACK_CLOUD ropetrack.point_cloud_t 150") != std::string::npos);
  CHECK(output.find("ROPETRACK_FRAME ropetrack.rgbd_frame_t 150") != std::string::npos);
  CHECK(output.find("ROPETRACK_STATUS ropetrack.tracker_status_t") != std::string::npos);
  fs::remove_all(classes);
}

namespace {

// The Python examples need the `lcm` module (scripts/setup.sh's venv); without it they are not run.
bool python_has_lcm() {
  std::string output;
  if (svc_test::run_command(std::string(ROPETRACK_PYTHON) + " -c 'import lcm'", &output) == 0) return true;
  WARN(std::string(ROPETRACK_PYTHON) +
       " has no `lcm` module (scripts/setup.sh makes that venv): the Python example is not run");
  return false;
}

// A log of `count` TRACKING rope states a second apart (and a message that is not one after the
// first, with `junk`).
void write_states(const fs::path& log, int count, bool junk) {
  std::string error;
  auto writer = ropetrack::wire::LcmLogWriter::create_path(log.string(), &error);
  REQUIRE(writer);
  ropetrack::tracker::TrackResult r;
  r.has_state = true;
  r.status = ropetrack::tracker::TrackingStatus::kTracking;
  r.nodes = Eigen::MatrixX3d::Random(5, 3);
  r.velocities = Eigen::MatrixX3d::Zero(5, 3);
  r.node_visible.assign(5, 1);
  const std::string not_a_state = "not a rope state";
  for (int i = 0; i < count; ++i) {
    r.utime = 1000000 * (i + 1);
    const auto msg = ropetrack::wire::make_rope_state_msg(r, "camera", r.utime, 0.0f);
    std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    REQUIRE(writer->write("ROPETRACK_ROPE_STATE", r.utime, buf.data(), buf.size(), &error));
    if (junk && i == 0)
      REQUIRE(writer->write("ROPETRACK_ROPE_STATE", r.utime + 1, not_a_state.data(), not_a_state.size(), &error));
  }
  REQUIRE(writer->close(&error));
}

// The Python example on a file:// log with `args`; its stdout and stderr, and how many rope states
// it printed. REQUIREs that it exits 0.
std::string run_client_on_log(const fs::path& log, const std::string& args, int* states) {
  std::string output;
  const std::string command = "PYTHONPATH=" + std::string(ROPETRACK_LCM_PYTHON_DIR) + " " +
                              std::string(ROPETRACK_PYTHON) + " " + ROPETRACK_SOURCE_DIR +
                              "/examples/python/rope_state_client.py --url 'file://" + log.string() + "?mode=r' " +
                              args + " 2>&1";
  REQUIRE(svc_test::run_command(command, &output) == 0);
  *states = 0;
  for (const auto& line : svc_test::lines_of(output)) *states += line.rfind("t=", 0) == 0;
  return output;
}

}  // namespace

TEST_CASE("the Python client example prints the rope nodes from the daemon's output", "[service]") {
  std::string output;
  if (!python_has_lcm()) return;
  const fs::path log = session_log();
  const std::string command = "PYTHONPATH=" + std::string(ROPETRACK_LCM_PYTHON_DIR) + " " +
                              std::string(ROPETRACK_PYTHON) + " " + ROPETRACK_SOURCE_DIR +
                              "/examples/python/rope_state_client.py --url 'file://" + log.string() +
                              "?mode=r' --count 150";
  REQUIRE(svc_test::run_command(command, &output) == 0);
  int states = 0, tracking = 0, node_lines = 0;
  for (const auto& line : svc_test::lines_of(output)) {
    if (line.rfind("t=", 0) == 0) ++states;
    if (line.find(" TRACKING ") != std::string::npos) ++tracking;
    if (line.find("  node ") == 0) ++node_lines;
  }
  INFO(output.substr(0, 2000));
  CHECK(states == 150);
  CHECK(tracking > 100);
  CHECK(node_lines >= 3 * tracking);
}

TEST_CASE("the Python client refuses an LCM URL it cannot open with a message, not a traceback", "[service]") {
  if (!python_has_lcm()) return;
  std::string output;
  const std::string command = "PYTHONPATH=" + std::string(ROPETRACK_LCM_PYTHON_DIR) + " " +
                              std::string(ROPETRACK_PYTHON) + " " + ROPETRACK_SOURCE_DIR +
                              "/examples/python/rope_state_client.py --url nonsense:// --count 1";
  CHECK(svc_test::run_command(command, &output) == 1);
  INFO(output);
  CHECK(output.find("rope_state_client: --url 'nonsense://': LCM cannot open it") != std::string::npos);
  CHECK(output.find("Traceback") == std::string::npos);
}

TEST_CASE("the Python client skips and counts a malformed message from anyone on the channel", "[service]") {
  std::string output;
  if (!python_has_lcm()) return;
  const fs::path dir = svc_test::make_temp_dir("pyclient-malformed");
  const fs::path log = dir / "mixed.lcmlog";
  write_states(log, 3, true);
  int states = 0;
  output = run_client_on_log(log, "--count 3", &states);
  INFO(output);
  CHECK(states == 3);
  CHECK(output.find("skipped a malformed message on ROPETRACK_ROPE_STATE (1 so far)") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("the Python client reads a file:// log with a corrupt event claiming 2 GB: skipped and said, no crash",
          "[service]") {
  // Issue 23, item 8: liblcm's own log reader (under lcm.LCM("file://...")) segfaulted on one
  // event whose length field is 0x7fffffff; the example now reads logs with the lengths checked.
  std::string output;
  if (!python_has_lcm()) return;
  const fs::path dir = svc_test::make_temp_dir("pyclient-corrupt");
  const fs::path log = dir / "good.lcmlog";
  write_states(log, 4, false);
  const fs::path bad = dir / "bad.lcmlog";
  REQUIRE(svc_test::run_command("python3 " + std::string(ROPETRACK_SOURCE_DIR) +
                                    "/tests/tools/commands/corrupt_lcmlog.py " + log.string() + " " + bad.string() +
                                    " 1",
                                &output) == 0);
  int states = 0;
  output = run_client_on_log(bad, "", &states);
  INFO(output);
  CHECK(states == 3);  // the events before and after the corrupt one
  CHECK(output.find("skipped a corrupt region of " + bad.string() + ": byte ") != std::string::npos);
  CHECK(output.find("event of 2147483") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("the Python gripper publisher writes gripper_state_t the daemon decodes, and replays a grippers.txt",
          "[service][grippers]") {
  if (!python_has_lcm()) return;
  const fs::path dir = svc_test::make_temp_dir("gripper-publisher");
  const std::string run = "PYTHONPATH=" + std::string(ROPETRACK_LCM_PYTHON_DIR) + " " + std::string(ROPETRACK_PYTHON) +
                          " " + ROPETRACK_SOURCE_DIR + "/examples/python/gripper_publisher.py ";
  std::string output;
  const fs::path one = dir / "one.lcmlog";
  REQUIRE(svc_test::run_command(
              run + "--url 'file://" + one.string() + "?mode=w' --gripper 2 1 0.1 0.05 0.9 --rate 500 --count 5 2>&1",
              &output) == 0);
  auto check_log = [](const fs::path& log, size_t expected, int id, const Eigen::Vector3d& at) {
    const auto messages =
        svc_test::decode_channel<ropetrack::gripper_state_t>(svc_test::read_lcm_log(log), "ROPETRACK_GRIPPERS");
    REQUIRE(messages.size() == expected);
    int64_t last = 0;
    for (const auto& m : messages) {
      std::vector<ropetrack::GripperSample> samples;
      std::string error;
      REQUIRE(ropetrack::wire::from_lcm(m, samples, &error));
      REQUIRE(samples.size() >= 1);
      CHECK(m.frame_name == "camera_optical");
      CHECK(m.utime > last);  // host clock, increasing
      last = m.utime;
      CHECK(samples[0].state.id == id);
      CHECK(samples[0].state.closed);
      CHECK(samples[0].state.position.isApprox(at));
    }
  };
  check_log(one, 5, 2, {0.1, 0.05, 0.9});
  // The C++ example writes the same messages.
  const fs::path cpp = dir / "cpp.lcmlog";
  REQUIRE(svc_test::run_command(std::string(ROPETRACK_BINARY_DIR) + "/examples/gripper_publisher 'file://" +
                                    cpp.string() + "?mode=w' ROPETRACK 2 1 0.1 0.05 0.9 4 500 2>&1",
                                &output) == 0);
  check_log(cpp, 4, 2, {0.1, 0.05, 0.9});
  CHECK(svc_test::run_command(
            std::string(ROPETRACK_BINARY_DIR) + "/examples/gripper_publisher memq:// P 1 3 0 0 1 2>&1", &output) == 2);
  CHECK_THAT(output, Catch::Contains("CLOSED must be 0 or 1"));
  // A grippers.txt of three times (the second with two grippers) replays as three messages.
  std::ofstream(dir / "grippers.txt") << "# test\n1000.00 1 1 0.2 0.0 1.0\n1000.01 1 1 0.2 0.0 1.0\n1000.01 3 0 0 0 1\n"
                                         "1000.02 1 1 0.2 0.0 1.0 0 0 0 1\n";
  const fs::path replayed = dir / "replayed.lcmlog";
  REQUIRE(svc_test::run_command(run + "--url 'file://" + replayed.string() + "?mode=w' --replay " +
                                    (dir / "grippers.txt").string() + " 2>&1",
                                &output) == 0);
  check_log(replayed, 3, 1, {0.2, 0.0, 1.0});
  // Bad input: named, exit 2 (argparse) or 1.
  CHECK(svc_test::run_command(run + "--gripper 0 5 0 0 1 --count 1 2>&1", &output) != 0);
  CHECK_THAT(output, Catch::Contains("CLOSED must be 0 or 1"));
  std::ofstream(dir / "bad.txt") << "1000.0 1 1 0.2\n";
  CHECK(svc_test::run_command(run + "--url 'file://" + (dir / "b.lcmlog").string() + "?mode=w' --replay " +
                                  (dir / "bad.txt").string() + " 2>&1",
                              &output) != 0);
  CHECK_THAT(output, Catch::Contains("bad.txt:1: expected 6 or 10 fields, got 4"));
  fs::remove_all(dir);
}
