// ropetrackd as a subprocess: synthetic scene -> daemon -> LCM (file:// log, or UDP multicast
// inside a private network namespace with another process subscribing) -> rope states checked
// against ground truth; READY=1 / WATCHDOG=1 / STOPPING=1 on a test NOTIFY_SOCKET; SIGTERM exits
// 0 within a second; bad configs exit 78 with one line; a recording replays identically.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "ropetrack/estimator/registration/postprocess.hpp"
#include "ropetrack/point_cloud_t.hpp"
#include "ropetrack/rgbd_frame_t.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "ropetrack/tracker_status_t.hpp"
#include "service_test_util.hpp"

using namespace std::chrono_literals;
using svc_test::Child;
using svc_test::NotifySocket;
namespace fs = std::filesystem;

namespace {

fs::path write_config(const fs::path& dir, const std::string& text) {
  const fs::path path = dir / "ropetrack.yaml";
  std::ofstream(path) << text;
  return path;
}

// Mean distance between corresponding nodes, both resampled to the truth's N by arc length, the
// better of the two orderings (as the tracker's own tests score it).
double node_error(const Eigen::MatrixX3d& tracked, const Eigen::MatrixX3d& truth) {
  const Eigen::MatrixX3d r =
      ropetrack::registration::resample_equal_arc_length(tracked, static_cast<int>(truth.rows()));
  const double forward = (r - truth).rowwise().norm().mean();
  const double backward = (r.colwise().reverse() - truth).rowwise().norm().mean();
  return std::min(forward, backward);
}

Eigen::MatrixX3d nodes_of(const ropetrack::rope_state_t& m) {
  Eigen::MatrixX3d n(m.num_nodes, 3);
  for (int i = 0; i < m.num_nodes; ++i) n.row(i) << m.positions[i][0], m.positions[i][1], m.positions[i][2];
  return n;
}

struct Accuracy {
  std::vector<double> errors;
  double mean() const {
    double s = 0;
    for (double e : errors) s += e;
    return errors.empty() ? 0 : s / static_cast<double>(errors.size());
  }
  double p95() const {
    std::vector<double> v = errors;
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[static_cast<size_t>(0.95 * static_cast<double>(v.size() - 1))];
  }
};

Accuracy score(const std::vector<ropetrack::rope_state_t>& states, const std::string& scene_name) {
  const auto scene = ropetrack::synthetic::Scene::make(scene_name);
  Accuracy a;
  for (const auto& m : states) {
    if (m.num_nodes == 0 || m.sequence < 0 || m.sequence >= scene.frame_count()) continue;
    const auto truth = scene.render(static_cast<int>(m.sequence)).truth;
    if (!truth.rope_present) continue;
    a.errors.push_back(node_error(nodes_of(m), truth.nodes));
  }
  return a;
}

std::string one_line_error(const std::vector<std::string>& args, int* code) {
  const auto dir = svc_test::make_temp_dir("err");
  std::vector<std::string> argv{svc_test::ropetrackd_path()};
  argv.insert(argv.end(), args.begin(), args.end());
  Child child(argv, {"LCM_DEFAULT_URL=file://" + (dir / "x.lcmlog").string() + "?mode=w"}, dir / "out", dir / "err");
  const auto status = child.wait_exit(10s);
  REQUIRE(status);
  *code = svc_test::exit_code(*status);
  const std::string err = svc_test::read_text(dir / "err");
  fs::remove_all(dir);
  return err;
}

}  // namespace

TEST_CASE("ropetrackd: a synthetic scene through the daemon to an LCM log, within the tracker's targets", "[service]") {
  const auto dir = svc_test::make_temp_dir("e2e");
  NotifySocket notify(dir / "notify.sock");
  const auto config = write_config(dir, "daemon:\n  status_period: 0.2\n");
  const fs::path log = dir / "out.lcmlog";
  Child child({svc_test::ropetrackd_path(), "--config", config.string(), "--source", "synthetic:static", "--lcm-url",
               "file://" + log.string() + "?mode=w"},
              {"NOTIFY_SOCKET=" + notify.path(), "WATCHDOG_USEC=400000", "JOURNAL_STREAM="}, dir / "out", dir / "err");
  CHECK(notify.wait_for("READY=1", 30s));
  CHECK(notify.wait_for("WATCHDOG=1", 30s));
  const auto status = child.wait_exit(120s);  // the recording ends: exit 0
  REQUIRE(status);
  INFO(svc_test::read_text(dir / "err"));
  CHECK(svc_test::exit_code(*status) == 0);

  const auto events = svc_test::read_lcm_log(log);
  const auto states = svc_test::decode_channel<ropetrack::rope_state_t>(events, "ROPETRACK_ROPE_STATE");
  const auto scene = ropetrack::synthetic::Scene::make("static");
  REQUIRE(static_cast<int>(states.size()) == scene.frame_count());  // offline: not one frame lost
  for (size_t i = 0; i < states.size(); ++i) CHECK(states[i].sequence == static_cast<int64_t>(i));
  CHECK(svc_test::decode_channel<ropetrack::point_cloud_t>(events, "ROPETRACK_CLOUD").size() == states.size());
  const auto statuses = svc_test::decode_channel<ropetrack::tracker_status_t>(events, "ROPETRACK_STATUS");
  REQUIRE_FALSE(statuses.empty());
  CHECK(statuses.back().frames_tracked == scene.frame_count());
  CHECK(statuses.back().frames_dropped == 0);
  CHECK(statuses.back().source_uri == "synthetic:static");

  const Accuracy accuracy = score(states, "static");
  REQUIRE(accuracy.errors.size() > 100);
  INFO("mean node error " << accuracy.mean() * 1e3 << " mm, p95 " << accuracy.p95() * 1e3 << " mm");
  CHECK(accuracy.mean() < 0.005);
  CHECK(accuracy.p95() < 0.015);
  fs::remove_all(dir);
}

TEST_CASE("ropetrackd: SIGTERM gives STOPPING=1 and exit 0 within a second", "[service]") {
  const auto dir = svc_test::make_temp_dir("sigterm");
  NotifySocket notify(dir / "notify.sock");
  const auto config = write_config(dir, "daemon:\n  source: synthetic:slow_motion\n  realtime: true\n");
  Child child({svc_test::ropetrackd_path(), "--config", config.string()},
              {"NOTIFY_SOCKET=" + notify.path(), "WATCHDOG_USEC=1000000",
               "LCM_DEFAULT_URL=file://" + (dir / "out.lcmlog").string() + "?mode=w"},
              dir / "out", dir / "err");
  REQUIRE(notify.wait_for("READY=1", 30s));
  REQUIRE(notify.wait_for("WATCHDOG=1", 5s));
  const auto before = svc_test::Clock::now();
  child.signal(SIGTERM);
  const auto status = child.wait_exit(1000ms);
  REQUIRE(status);
  CHECK(svc_test::Clock::now() - before < 1s);
  INFO(svc_test::read_text(dir / "err"));
  CHECK(svc_test::exit_code(*status) == 0);
  CHECK(notify.wait_for("STOPPING=1", 100ms));
  const auto events = svc_test::read_lcm_log(dir / "out.lcmlog");  // written through, complete
  CHECK_FALSE(svc_test::decode_channel<ropetrack::rope_state_t>(events, "ROPETRACK_ROPE_STATE").empty());
  fs::remove_all(dir);
}

TEST_CASE("ropetrackd: a bad config, a missing file or an unknown source exits 78 with one line naming it",
          "[service]") {
  const auto dir = svc_test::make_temp_dir("badcfg");
  struct Case {
    std::string yaml;
    std::vector<std::string> extra;
    std::string expect;
  };
  const std::vector<Case> cases{
      {"daemon:\n  queue_depth: 5\n", {}, "daemon.queue_depth = 5 is out of range [1, 2]"},
      {"daemon:\n  publish_frame: true\n", {}, "daemon.publish_frame: unknown key"},
      {"daemon:\n  status_period: often\n", {}, "daemon.status_period: expected a number"},
      {"tracking:\n  num_nodes: 1\n", {}, "tracking.num_nodes"},
      {"daemon:\n  source: synthetic:static\n", {"--set", "daemon.channel_prefix=A B"}, "daemon.channel_prefix"},
      {"", {"--source", "kinect:0"}, "unknown scheme 'kinect'"},
      {"", {"--source", "lcmlog:/nonexistent/session.lcmlog"}, "/nonexistent/session.lcmlog"},
      {"", {"--source", "synthetic:no_such_scene"}, "no_such_scene"},
  };
  for (const auto& c : cases) {
    const auto config = write_config(dir, c.yaml);
    std::vector<std::string> args{"--config", config.string()};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    int code = 0;
    const std::string err = one_line_error(args, &code);
    INFO("config:\n" << c.yaml << "stderr:\n" << err);
    CHECK(code == 78);
    CHECK(svc_test::lines_of(err).size() == 1);
    CHECK(err.find(c.expect) != std::string::npos);
  }
  int code = 0;
  const std::string err = one_line_error({"--config", (dir / "missing.yaml").string()}, &code);
  CHECK(code == 78);
  CHECK(svc_test::lines_of(err).size() == 1);
  CHECK(err.find("missing.yaml: cannot open config file") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("ropetrackd --check-config opens the source and tries the LCM URL: 78 naming what is unusable", "[service]") {
  const auto dir = svc_test::make_temp_dir("checkcfg");
  const auto config = write_config(dir, "daemon:\n  source: synthetic:static\n");
  const std::string log = (dir / "out.lcmlog").string();
  struct Case {
    std::vector<std::string> extra;
    std::string expect;
  };
  const std::vector<Case> cases{
      {{"--source", "synthetic:no_such_scene"}, "no_such_scene"},
      {{"--source", "lcmlog:" + (dir / "absent.lcmlog").string()}, (dir / "absent.lcmlog").string()},
      {{"--source", "tum:" + (dir / "no_folder").string()}, "not a directory"},
      {{"--lcm-url", "bogus://"}, "LCM URL 'bogus://': cannot initialise LCM with it"},
      {{"--lcm-url", "udpm://999.1.1.1:7667?ttl=0"}, "LCM URL 'udpm://999.1.1.1:7667?ttl=0': cannot initialise LCM"},
      {{"--lcm-url", "file://" + (dir / "no_dir" / "x.lcmlog").string() + "?mode=w"}, "cannot create a file in"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args{"--config", config.string(), "--check-config"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    int code = 0;
    const std::string err = one_line_error(args, &code);
    INFO("args: " << c.extra.back() << "\nstderr:\n" << err);
    CHECK(code == 78);
    // One line of ours (LCM itself may print its own before it, e.g. "LCM provider not found").
    const auto lines = svc_test::lines_of(err);
    CHECK(std::count_if(lines.begin(), lines.end(),
                        [](const std::string& l) { return l.rfind("ropetrackd", 0) == 0; }) == 1);
    CHECK(err.find(c.expect) != std::string::npos);
  }
  // Usable: OK, and the file:// log is neither created nor truncated by the check.
  Child child({svc_test::ropetrackd_path(), "--config", config.string(), "--check-config", "--lcm-url",
               "file://" + log + "?mode=w"},
              {}, dir / "out", dir / "err");
  const auto status = child.wait_exit(10s);
  REQUIRE(status);
  INFO(svc_test::read_text(dir / "err"));
  CHECK(svc_test::exit_code(*status) == 0);
  CHECK(svc_test::read_text(dir / "out").find(": OK (source synthetic:static, LCM file://") != std::string::npos);
  CHECK_FALSE(fs::exists(log));
  fs::remove_all(dir);
}

TEST_CASE("ropetrackd: UDP multicast in a private network namespace, another process subscribing", "[service]") {
  std::string output;
  if (svc_test::run_command("unshare -n true", &output) != 0) {
    WARN("unshare -n is not permitted here (" << output << "); the multicast path is not exercised");
    return;
  }
  const auto dir = svc_test::make_temp_dir("udpm");
  const fs::path log = dir / "logger.lcmlog";
  const std::string url = "udpm://239.255.76.67:7667?ttl=0";
  // The subscriber (lcm-logger) starts first; ropetrackd paces the 150-frame scene at 30 Hz.
  // Debian's lcm-logger (liblcm-bin), not a pip `lcm` wrapper script that may shadow it on PATH
  // (that one does not pass SIGINT on to the logger it starts).
  const std::string logger = fs::exists("/usr/bin/lcm-logger") ? "/usr/bin/lcm-logger" : "lcm-logger";
  const fs::path script = dir / "netns.sh";
  std::ofstream(script) << "set -e\n"
                           "ip link set lo up\n"
                           "ip route add 224.0.0.0/4 dev lo\n"
                        << logger << " --quiet --lcm-url='" << url
                        << "' --channel='ROPETRACK_ROPE_STATE|ROPETRACK_STATUS' " << log.string()
                        << " &\n"
                           "logger=$!\n"
                           "status=0\n"
                           "env -u LCM_DEFAULT_URL "
                        << svc_test::ropetrackd_path() << " --config " << write_config(dir, "").string()
                        << " --source synthetic:static --realtime --lcm-url '" << url
                        << "' || status=$?\n"
                           "kill -INT $logger\n"
                           "wait $logger || true\n"
                           "exit $status\n";
  const int status = svc_test::run_command("timeout 120 unshare -n sh " + script.string(), &output);
  INFO(output);
  REQUIRE(status == 0);
  const auto events = svc_test::read_lcm_log(log);
  const auto states = svc_test::decode_channel<ropetrack::rope_state_t>(events, "ROPETRACK_ROPE_STATE");
  CHECK(states.size() >= 140);  // the first few may go out before the logger has joined the group
  const Accuracy accuracy = score(states, "static");
  INFO("mean node error " << accuracy.mean() * 1e3 << " mm");
  REQUIRE(accuracy.errors.size() > 100);
  CHECK(accuracy.mean() < 0.005);
  CHECK_FALSE(svc_test::decode_channel<ropetrack::tracker_status_t>(events, "ROPETRACK_STATUS").empty());
  fs::remove_all(dir);
}

TEST_CASE("recording with --publish-frames replays through `ropetrack play` to the same states, twice identically",
          "[service]") {
  const auto dir = svc_test::make_temp_dir("replay");
  const fs::path recording = dir / "session.lcmlog";
  {
    Child child({svc_test::ropetrackd_path(), "--config", write_config(dir, "").string(), "--source",
                 "synthetic:slow_motion", "--publish-frames", "--lcm-url", "file://" + recording.string() + "?mode=w"},
                {}, dir / "out", dir / "err");
    const auto status = child.wait_exit(120s);
    REQUIRE(status);
    REQUIRE(svc_test::exit_code(*status) == 0);
  }
  const auto recorded = svc_test::read_lcm_log(recording);
  const auto live_states = svc_test::decode_channel<ropetrack::rope_state_t>(recorded, "ROPETRACK_ROPE_STATE");
  REQUIRE(svc_test::decode_channel<ropetrack::rgbd_frame_t>(recorded, "ROPETRACK_FRAME").size() == live_states.size());

  std::string replay_bytes[2], track_text[2];
  for (int run = 0; run < 2; ++run) {
    const fs::path out = dir / ("replay" + std::to_string(run) + ".lcmlog");
    const fs::path track = dir / ("replay" + std::to_string(run) + ".txt");
    Child play({svc_test::ropetrack_path(), "play", "--quiet", "--source", "lcmlog:" + recording.string(), "--out-log",
                out.string(), "--out-track", track.string()},
               {}, dir / "play_out", dir / "play_err");
    const auto status = play.wait_exit(120s);
    REQUIRE(status);
    INFO(svc_test::read_text(dir / "play_err"));
    REQUIRE(svc_test::exit_code(*status) == 0);
    replay_bytes[run] = svc_test::read_text(out);
    track_text[run] = svc_test::read_text(track);
  }
  CHECK_FALSE(replay_bytes[0].empty());
  CHECK(replay_bytes[0] == replay_bytes[1]);
  CHECK(track_text[0] == track_text[1]);
  const auto replayed = svc_test::decode_channel<ropetrack::rope_state_t>(
      svc_test::read_lcm_log(dir / "replay0.lcmlog"), "ROPETRACK_ROPE_STATE");
  // The tracker is deterministic and the frame codec lossless: the replay computes what the daemon
  // published (play writes only frames with a state; the daemon publishes every frame).
  std::map<int64_t, const ropetrack::rope_state_t*> live_by_sequence;
  for (const auto& m : live_states) {
    if (m.num_nodes > 0) live_by_sequence[m.sequence] = &m;
  }
  REQUIRE(replayed.size() == live_by_sequence.size());
  REQUIRE(replayed.size() > 100);
  for (const auto& m : replayed) {
    REQUIRE(live_by_sequence.count(m.sequence));
    CHECK(m.positions == live_by_sequence[m.sequence]->positions);
  }
  fs::remove_all(dir);
}
