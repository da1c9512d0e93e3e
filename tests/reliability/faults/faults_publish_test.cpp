// LCM publishing failing. At start: a URL LCM cannot open (unknown provider, bad multicast
// address, a file:// log in a missing folder, udpm in a network namespace without a multicast
// route) ends ropetrackd with exit 1 (a runtime failure systemd restarts) and a line naming the
// URL, before READY=1. Mid-run: the multicast route is deleted inside the daemon's private network
// namespace (sendto fails with ENETUNREACH): the daemon logs (rate-limited), counts the failures
// in STATUS= and at exit, keeps tracking (its own recording holds every rope state) and publishes
// again once the route is back; SIGTERM exits 0. A full socket send buffer: lo is throttled (tc
// tbf) under a live camera, so LCM's send blocks with the socket's buffer full; the tracker goes
// on, the results the LCM thread cannot take are dropped and counted, publishing resumes when the
// buffer drains, and the daemon's recording holds every tracked state.
#include <catch2/catch.hpp>

#include <regex>

#include "faults_util.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/tracker_status_t.hpp"

using namespace std::chrono_literals;
using faults_test::StderrPipe;
using svc_test::Child;
using svc_test::NotifySocket;
namespace fs = std::filesystem;

namespace {

bool netns_available(std::string* why) { return faults_test::shell_ok("unshare -n true", why); }

struct Status {
  int64_t frames = -1;
  int64_t not_published = 0;
};

Status parse_status(const std::string& m) {
  Status s;
  s.frames = faults_test::find_number(m, ", ([0-9]+) frames,");
  const int64_t n = faults_test::find_number(m, ", ([0-9]+) not published");
  s.not_published = n < 0 ? 0 : n;
  return s;
}

// The next STATUS= line satisfying `done`, within `timeout`.
template <class Pred>
std::optional<Status> wait_status(NotifySocket& notify, Pred done, std::chrono::milliseconds timeout) {
  const auto deadline = svc_test::Clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - svc_test::Clock::now());
    if (left.count() <= 0) return std::nullopt;
    const auto m = notify.receive(left);
    if (!m) return std::nullopt;
    if (m->rfind("STATUS=", 0) != 0) continue;
    const Status s = parse_status(*m);
    if (done(s)) return s;
  }
}

// ropetrackd in a private network namespace: lo up, multicast routed on lo (nothing leaves it);
// exec, so the child's pid is the daemon's.
std::string daemon_in_netns(const fs::path& config, const fs::path& rec, const std::string& source_args) {
  return "ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec " + svc_test::ropetrackd_path() + " --config " +
         config.string() + source_args + " --record-dir " + rec.string() +
         " --lcm-url 'udpm://239.255.76.67:7667?ttl=0'";
}

// READY=1, then 5 frames tracked with everything published.
void wait_publishing(NotifySocket& notify) {
  REQUIRE(notify.wait_for("READY=1", 30s));
  const auto before = wait_status(
      notify, [](const Status& s) { return s.frames >= 5; }, 10s);
  REQUIRE(before);
  CHECK(before->not_published == 0);
}

// Once the fault is gone: the not-published count stops while frames are still tracked. (From the
// second status on: a publish that failed or was dropped just before is counted by then.)
Status publishing_again(NotifySocket& notify) {
  REQUIRE(wait_status(
      notify, [](const Status&) { return true; }, 5s));
  const auto first = wait_status(
      notify, [](const Status&) { return true; }, 5s);
  REQUIRE(first);
  const auto later = wait_status(
      notify, [&](const Status& s) { return s.frames >= first->frames + 10; }, 10s);
  REQUIRE(later);
  CHECK(later->not_published == first->not_published);
  return *later;
}

}  // namespace

TEST_CASE("faults: an LCM URL that cannot be opened at start exits 78 with a line naming the URL and no READY",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("badurl");
  std::ofstream(dir / "c.yaml") << "";
  std::vector<std::pair<std::vector<std::string>, std::string>> runs;  // argv prefix, URL
  for (const std::string& url :
       std::vector<std::string>{"bogus://x", "udpm://999.1.1.1:7667?ttl=0", "udpm://not_an_address",
                                "file://" + (dir / "missing" / "x.lcmlog").string() + "?mode=w"}) {
    runs.push_back({{}, url});
  }
  std::string why;
  if (netns_available(&why)) {
    // lo down, no route: LCM's udpm provider refuses to start.
    runs.push_back({{"/usr/bin/unshare", "-n"}, "udpm://239.255.76.67:7667?ttl=0"});
  } else {
    WARN("unshare -n is not permitted here (" << why << "): the no-route case is not run");
  }
  for (const auto& [prefix, url] : runs) {
    NotifySocket notify(dir / "notify.sock");
    std::vector<std::string> argv = prefix;
    for (const std::string& a :
         {svc_test::ropetrackd_path(), std::string("--config"), (dir / "c.yaml").string(), std::string("--source"),
          std::string("synthetic:static"), std::string("--lcm-url"), url}) {
      argv.push_back(a);
    }
    Child child(argv, {"NOTIFY_SOCKET=" + notify.path()}, dir / "out", dir / "err");
    const auto status = child.wait_exit(20s);
    REQUIRE(status);
    const std::string err = svc_test::read_text(dir / "err");
    INFO(url << "\n" << err);
    CHECK(svc_test::exit_code(*status) == 78);  // EX_CONFIG: not restarted by the unit
    CHECK(err.find("ropetrackd error: LCM URL '" + url + "': cannot initialise LCM with it") != std::string::npos);
    CHECK_FALSE(notify.wait_for("READY=1", 0ms));
  }
  fs::remove_all(dir);
}

TEST_CASE("faults: LCM publish failing mid-run (multicast route removed) is logged and counted and tracking goes on",
          "[faults]") {
  std::string why;
  if (!netns_available(&why)) {
    WARN("unshare -n is not permitted here (" << why << "); the mid-run publish failure is not exercised");
    return;
  }
  const auto dir = svc_test::make_temp_dir("pubfail");
  const fs::path rec = dir / "rec";
  fs::create_directory(rec);
  std::ofstream(dir / "c.yaml") << "daemon:\n  status_period: 0.1\n";
  NotifySocket notify(dir / "notify.sock");
  StderrPipe err(dir / "err.fifo");
  const std::string script = daemon_in_netns(dir / "c.yaml", rec, " --source synthetic:static --realtime");
  Child child({"/usr/bin/unshare", "-n", "sh", "-c", script}, {"NOTIFY_SOCKET=" + notify.path()}, dir / "out",
              err.path());
  const std::string netns = "nsenter -t " + std::to_string(child.pid()) + " -n ";
  wait_publishing(notify);

  std::string output;
  REQUIRE(faults_test::shell_ok(netns + "ip route del 224.0.0.0/4 dev lo", &output));
  const auto failing = wait_status(
      notify, [](const Status& s) { return s.not_published > 0; }, 10s);
  REQUIRE(failing);
  REQUIRE(err.wait_for("LCM publish failed on udpm://239.255.76.67:7667?ttl=0", 5s));
  CHECK(err.wait_for("Network is unreachable; counted, tracking goes on", 1s));
  // Tracking goes on while nothing can be published: 20 more frames.
  const int64_t frames_at_failure = failing->frames;
  const auto tracking = wait_status(
      notify, [&](const Status& s) { return s.frames >= frames_at_failure + 20; }, 10s);
  REQUIRE(tracking);
  CHECK(tracking->not_published > failing->not_published);

  REQUIRE(faults_test::shell_ok(netns + "ip route add 224.0.0.0/4 dev lo", &output));
  const Status later = publishing_again(notify);

  const auto exit_code = faults_test::stop_daemon(child, err);
  REQUIRE(exit_code);
  INFO(err.text());
  CHECK(*exit_code == 0);
  const int64_t failures = faults_test::find_number(err.text(), "([0-9]+) publish failures");
  CHECK(failures >= later.not_published);
  // Rate-limited: one warning per 10 s however many messages failed.
  int warnings = 0;
  for (const auto& line : svc_test::lines_of(err.text()))
    warnings += line.find("LCM publish failed") != std::string::npos;
  CHECK(warnings <= 2);
  CHECK(failures > 10 * warnings);
  // The daemon's own recording does not depend on the network: every tracked frame's state is in it.
  const auto states =
      svc_test::decode_channel<ropetrack::rope_state_t>(faults_test::read_recordings(rec), "ROPETRACK_ROPE_STATE");
  CHECK(static_cast<int64_t>(states.size()) == faults_test::find_number(err.text(), " ([0-9]+) tracked,"));
  for (size_t i = 0; i < states.size(); ++i) CHECK(states[i].sequence == static_cast<int64_t>(i));
  const auto statuses =
      svc_test::decode_channel<ropetrack::tracker_status_t>(faults_test::read_recordings(rec), "ROPETRACK_STATUS");
  REQUIRE_FALSE(statuses.empty());
  CHECK(statuses.back().publish_failures >= later.not_published);
  fs::remove_all(dir);
}

#ifdef ROPETRACK_OPENNI2_PRIVATE_DIR
TEST_CASE(
    "faults: a full socket send buffer (lo throttled) - the tracker goes on, dropped results are counted, "
    "publishing resumes",
    "[faults]") {
  std::string why;
  if (!netns_available(&why) || !faults_test::shell_ok("unshare -n tc qdisc show dev lo", &why)) {
    WARN("unshare -n or tc is not available here (" << why << "); the full socket buffer is not exercised");
    return;
  }
  const auto dir = svc_test::make_temp_dir("sndbuf");
  const fs::path rec = dir / "rec";
  fs::create_directory(rec);
  std::ofstream(dir / "c.yaml") << "daemon:\n  source: openni\n  status_period: 0.1\n";
  std::ofstream(dir / "control") << "plug\n";
  NotifySocket notify(dir / "notify.sock");
  StderrPipe err(dir / "err.fifo");
  const std::string script = daemon_in_netns(dir / "c.yaml", rec, "");
  // The virtual Kinect (daemon.source: openni): a live source, so a slow consumer makes the
  // daemon drop, not wait.
  Child child({"/usr/bin/unshare", "-n", "sh", "-c", script},
              {"NOTIFY_SOCKET=" + notify.path(), "LD_LIBRARY_PATH=" + std::string(ROPETRACK_OPENNI2_PRIVATE_DIR),
               "ROPETRACK_VKINECT_SCENE=static", "ROPETRACK_VKINECT_CONTROL=" + (dir / "control").string()},
              dir / "out", err.path());
  const std::string netns = "nsenter -t " + std::to_string(child.pid()) + " -n ";
  wait_publishing(notify);

  // 200 kbit/s on lo with room for the largest datagram (a point cloud): the queue behind the
  // shaper holds what the socket sent, so the socket's send buffer fills and LCM's send blocks.
  std::string output;
  REQUIRE(
      faults_test::shell_ok(netns + "tc qdisc add dev lo root tbf rate 200kbit burst 70000 limit 2000000", &output));
  const auto full = wait_status(
      notify, [](const Status& s) { return s.not_published > 0; }, 10s);
  REQUIRE(full);
  REQUIRE(faults_test::shell_ok(netns + "ss -u -a -m", &output));
  INFO(output);
  // skmem: t = bytes the socket has in flight, tb = its send buffer. A send blocks when the next
  // datagram does not fit, so the queue is within one datagram (at most 64 kB) of the buffer.
  std::smatch m;
  REQUIRE(std::regex_search(output, m, std::regex("skmem:\\(r[0-9]+,rb[0-9]+,t([0-9]+),tb([0-9]+)")));
  CHECK(std::stoll(m[1]) > std::stoll(m[2]) - 65536);
  // Tracking goes on at the camera's rate meanwhile: 30 more frames.
  const auto tracking = wait_status(
      notify, [&](const Status& s) { return s.frames >= full->frames + 30; }, 10s);
  REQUIRE(tracking);
  CHECK(tracking->not_published > full->not_published);

  REQUIRE(faults_test::shell_ok(netns + "tc qdisc del dev lo root", &output));  // the buffer drains
  const Status later = publishing_again(notify);

  const auto exit_code = faults_test::stop_daemon(child, err);
  REQUIRE(exit_code);
  INFO(err.text());
  CHECK(*exit_code == 0);
  CHECK(faults_test::find_number(err.text(), " ([0-9]+) by the publish queue") >= later.not_published);
  CHECK(faults_test::find_number(err.text(), " ([0-9]+) publish failures") == 0);  // blocked, not failed
  // The daemon's recording does not go through the socket: every tracked frame's state is in it.
  const auto states =
      svc_test::decode_channel<ropetrack::rope_state_t>(faults_test::read_recordings(rec), "ROPETRACK_ROPE_STATE");
  CHECK(static_cast<int64_t>(states.size()) == faults_test::find_number(err.text(), " ([0-9]+) tracked,"));
  WARN("full socket buffer: send queue " << m[1] << " of " << m[2] << " bytes; "
                                         << faults_test::find_number(err.text(), " ([0-9]+) by the publish queue")
                                         << " results dropped from the network, " << states.size()
                                         << " states recorded = tracked");
  fs::remove_all(dir);
}
#endif
