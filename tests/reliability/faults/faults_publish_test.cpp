// LCM publishing failing. At start: a URL LCM cannot open (unknown provider, bad multicast
// address, a file:// log in a missing folder, udpm in a network namespace without a multicast
// route) ends ropetrackd with exit 1 (a runtime failure systemd restarts) and a line naming the
// URL, before READY=1. Mid-run: the multicast route is deleted inside the daemon's private network
// namespace (sendto fails with ENETUNREACH): the daemon logs (rate-limited), counts the failures
// in STATUS= and at exit, keeps tracking (its own recording holds every rope state) and publishes
// again once the route is back; SIGTERM exits 0.
#include <catch2/catch.hpp>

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

}  // namespace

TEST_CASE("faults: an LCM URL that cannot be opened at start exits 1 with a line naming the URL and no READY",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("badurl");
  std::ofstream(dir / "c.yaml") << "";
  std::vector<std::pair<std::vector<std::string>, std::string>> runs;  // argv prefix, URL
  for (const std::string& url : std::vector<std::string>{"bogus://x", "udpm://999.1.1.1:7667?ttl=0", "udpm://not_an_address",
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
    for (const std::string& a : {svc_test::ropetrackd_path(), std::string("--config"), (dir / "c.yaml").string(),
                                 std::string("--source"), std::string("synthetic:static"), std::string("--lcm-url"), url}) {
      argv.push_back(a);
    }
    Child child(argv, {"NOTIFY_SOCKET=" + notify.path()}, dir / "out", dir / "err");
    const auto status = child.wait_exit(20s);
    REQUIRE(status);
    const std::string err = svc_test::read_text(dir / "err");
    INFO(url << "\n" << err);
    CHECK(svc_test::exit_code(*status) == 1);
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
  std::ofstream(dir / "c.yaml") << "daemon:\n  status_period_s: 0.1\n";
  NotifySocket notify(dir / "notify.sock");
  StderrPipe err(dir / "err.fifo");
  // A private network namespace: lo up, multicast routed on lo (nothing leaves it), then the
  // daemon (exec: the child's pid is the daemon's).
  const std::string script = "ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec " + svc_test::ropetrackd_path() +
                             " --config " + (dir / "c.yaml").string() +
                             " --source synthetic:static --realtime --record-dir " + rec.string() +
                             " --lcm-url 'udpm://239.255.76.67:7667?ttl=0'";
  Child child({"/usr/bin/unshare", "-n", "sh", "-c", script}, {"NOTIFY_SOCKET=" + notify.path()}, dir / "out",
              err.path());
  const std::string netns = "nsenter -t " + std::to_string(child.pid()) + " -n ";
  REQUIRE(notify.wait_for("READY=1", 30s));
  const auto before = wait_status(notify, [](const Status& s) { return s.frames >= 5; }, 10s);
  REQUIRE(before);
  CHECK(before->not_published == 0);

  std::string output;
  REQUIRE(faults_test::shell_ok(netns + "ip route del 224.0.0.0/4 dev lo", &output));
  const auto failing = wait_status(notify, [](const Status& s) { return s.not_published > 0; }, 10s);
  REQUIRE(failing);
  REQUIRE(err.wait_for("LCM publish failed on udpm://239.255.76.67:7667?ttl=0", 5s));
  CHECK(err.wait_for("Network is unreachable; counted, tracking goes on", 1s));
  // Tracking goes on while nothing can be published: 20 more frames.
  const int64_t frames_at_failure = failing->frames;
  const auto tracking = wait_status(notify, [&](const Status& s) { return s.frames >= frames_at_failure + 20; }, 10s);
  REQUIRE(tracking);
  CHECK(tracking->not_published > failing->not_published);

  REQUIRE(faults_test::shell_ok(netns + "ip route add 224.0.0.0/4 dev lo", &output));
  // Publishing again: the failure count stops while frames are still tracked. (The second status
  // after the route is back: a publish that failed just before is counted by then.)
  REQUIRE(wait_status(notify, [](const Status&) { return true; }, 5s));
  const auto first = wait_status(notify, [](const Status&) { return true; }, 5s);
  REQUIRE(first);
  const auto later = wait_status(notify, [&](const Status& s) { return s.frames >= first->frames + 10; }, 10s);
  REQUIRE(later);
  CHECK(later->not_published == first->not_published);

  child.signal(SIGTERM);
  const auto status = child.wait_exit(2s);
  REQUIRE(status);
  err.drain(1s);
  INFO(err.text());
  CHECK(svc_test::exit_code(*status) == 0);
  const int64_t failures = faults_test::find_number(err.text(), "([0-9]+) publish failures");
  CHECK(failures >= later->not_published);
  // Rate-limited: one warning per 10 s however many messages failed.
  int warnings = 0;
  for (const auto& line : svc_test::lines_of(err.text())) warnings += line.find("LCM publish failed") != std::string::npos;
  CHECK(warnings <= 2);
  CHECK(failures > 10 * warnings);
  // The daemon's own recording does not depend on the network: every tracked frame's state is in it.
  const auto states = svc_test::decode_channel<ropetrack::rope_state_t>(faults_test::read_recordings(rec),
                                                                        "ROPETRACK_ROPE_STATE");
  CHECK(static_cast<int64_t>(states.size()) == faults_test::find_number(err.text(), " ([0-9]+) tracked,"));
  for (size_t i = 0; i < states.size(); ++i) CHECK(states[i].sequence == static_cast<int64_t>(i));
  const auto statuses = svc_test::decode_channel<ropetrack::tracker_status_t>(faults_test::read_recordings(rec),
                                                                             "ROPETRACK_STATUS");
  REQUIRE_FALSE(statuses.empty());
  CHECK(statuses.back().publish_failures >= later->not_published);
  fs::remove_all(dir);
}
