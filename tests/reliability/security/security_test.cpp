// Security checks of ropetrackd (issue 8): it opens no listening socket, and its default LCM URL
// keeps ttl=0 — in the code, in the shipped config and unit, in the daemon's own log, and on the
// wire (every LCM datagram it sends, captured on the loopback of a private network namespace,
// has IP TTL 0).
//
// Not here, on purpose: the systemd unit's exposure score (<= 2.0 in `systemd-analyze security
// --offline=yes`) is checked by tests/tools/service/service_systemd_test.cpp; resolve_lcm_url's order
// (config, then LCM_DEFAULT_URL, then kDefaultLcmUrl) by tests/tools/service/service_unit_test.cpp.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <regex>
#include <thread>

#include "../../tools/service/service_test_util.hpp"
#include "ropetrack/config/daemon_options.hpp"
#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/service/logging.hpp"
#include "socket_inspect.hpp"

using namespace std::chrono_literals;
using security_test::socket_violations;
using security_test::SocketPolicy;
using svc_test::Child;
using svc_test::NotifySocket;
namespace fs = std::filesystem;

namespace {

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

bool unshare_available() { return svc_test::run_command("unshare -n true", nullptr) == 0; }

// A config with no lcm_url (so neither config nor flag names one) and a short status period.
fs::path write_config(const fs::path& dir) {
  const fs::path path = dir / "ropetrack.yaml";
  std::ofstream(path) << "daemon:\n  status_period: 0.2\n";
  return path;
}

}  // namespace

TEST_CASE("the socket inspection sees a TCP listener, a UDP socket on a fixed port and a unix listener", "[security]") {
  // Our own process, with three sockets the daemon must never have: the check can fail.
  const int tcp = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in any{};
  any.sin_family = AF_INET;
  any.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(tcp, reinterpret_cast<sockaddr*>(&any), sizeof any) == 0);
  REQUIRE(::listen(tcp, 1) == 0);
  const int udp = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in fixed = any;
  fixed.sin_port = htons(7669);  // below the ephemeral range, not LCM's port
  REQUIRE(::bind(udp, reinterpret_cast<sockaddr*>(&fixed), sizeof fixed) == 0);
  const auto dir = svc_test::make_temp_dir("sec-inspect");
  const int unix_fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un path{};
  path.sun_family = AF_UNIX;
  std::strncpy(path.sun_path, (dir / "listen.sock").c_str(), sizeof path.sun_path - 1);
  REQUIRE(::bind(unix_fd, reinterpret_cast<sockaddr*>(&path), sizeof path) == 0);
  REQUIRE(::listen(unix_fd, 1) == 0);

  const auto found = socket_violations(::getpid(), SocketPolicy{true});
  const std::string text = joined(found);
  INFO(text);
  CHECK(text.find("TCP LISTEN") != std::string::npos);
  CHECK(text.find("a UDP socket LCM's udpm provider does not make") != std::string::npos);
  CHECK(text.find("a listening unix socket") != std::string::npos);
  ::close(tcp);
  ::close(udp);
  ::close(unix_fd);
  CHECK(socket_violations(::getpid(), SocketPolicy{true}).size() + 3 == found.size());
  fs::remove_all(dir);
}

TEST_CASE("the default LCM URL is udpm with ttl=0, and nothing shipped overrides it", "[security]") {
  const std::string url = ropetrack::config::kDefaultLcmUrl;
  CHECK(url.rfind("udpm://", 0) == 0);
  // Exactly one ttl parameter, and it is 0.
  const std::regex ttl("[?&]ttl=([0-9]+)(&|$)");
  std::smatch m;
  REQUIRE(std::regex_search(url, m, ttl));
  CHECK(m[1] == "0");
  CHECK(url.find("ttl=", url.find("ttl=") + 1) == std::string::npos);
  // The shipped config leaves lcm_url empty and the units set no LCM_DEFAULT_URL, so an installed
  // daemon uses kDefaultLcmUrl.
  const fs::path source = ROPETRACK_SOURCE_DIR;
  const std::string config = svc_test::read_text(source / "etc" / "ropetrack.yaml");
  CHECK(std::regex_search(config, std::regex("\n  lcm_url: \"\"\n")));
  for (const auto* unit : {"ropetrackd.service.in", "ropetrackd@.service.in", "service-common.conf"}) {
    const std::string text = svc_test::read_text(source / "systemd" / unit);
    INFO(unit);
    REQUIRE_FALSE(text.empty());
    CHECK(text.find("LCM_DEFAULT_URL") == std::string::npos);
    CHECK(text.find("udpm://") == std::string::npos);
  }
}

TEST_CASE("ropetrackd on a file:// LCM URL holds no TCP or UDP socket, and no listening one", "[security]") {
  const auto dir = svc_test::make_temp_dir("sec-file");
  NotifySocket notify(dir / "notify.sock");
  Child child({svc_test::ropetrackd_path(), "--config", write_config(dir).string(), "--source", "synthetic:slow_motion",
               "--realtime", "--lcm-url", "file://" + (dir / "out.lcmlog").string() + "?mode=w"},
              {"NOTIFY_SOCKET=" + notify.path(), "JOURNAL_STREAM="}, dir / "out", dir / "err");
  REQUIRE(notify.wait_for("READY=1", 60s));  // tracking: the first frame went through the tracker
  std::this_thread::sleep_for(500ms);  // and a few more, with the status thread publishing
  const auto found = socket_violations(child.pid(), SocketPolicy{false});
  INFO(joined(found) << svc_test::read_text(dir / "err"));
  CHECK(found.empty());
  child.signal(SIGTERM);
  const auto status = child.wait_exit(30s);
  REQUIRE(status);
  CHECK(svc_test::exit_code(*status) == 0);
  fs::remove_all(dir);
}

TEST_CASE("ropetrackd with no LCM URL configured: logs ttl=0, sends only TTL-0 datagrams, listens nowhere",
          "[security]") {
  if (!unshare_available()) {
    WARN("unshare -n is not permitted here; the udpm checks need a private network namespace");
    return;
  }
  const auto dir = svc_test::make_temp_dir("sec-udpm");
  NotifySocket notify(dir / "notify.sock");  // a path socket: reachable from the other namespace
  const fs::path capture = fs::path(ROPETRACK_SOURCE_DIR) / "tests/reliability/security/ttl_capture.py";
  const fs::path counts = dir / "ttl_counts.txt";
  const fs::path ready = dir / "capture_ready";
  // In a private network namespace: loopback up with the multicast route, the capture started,
  // then the shell becomes the daemon (exec: the child's pid is ropetrackd's). No config lcm_url,
  // no --lcm-url, no LCM_DEFAULT_URL: the daemon must fall back to kDefaultLcmUrl.
  const fs::path script = dir / "netns.sh";
  std::ofstream(script) << "set -e\n"
                           "ip link set lo up\n"
                           "ip route add 224.0.0.0/4 dev lo\n"
                           "python3 "
                        << capture.string() << " " << counts.string() << " " << ready.string()
                        << " 60 60 &\n"
                           "n=0; while [ ! -e "
                        << ready.string()
                        << " ] && [ $n -lt 200 ]; do sleep 0.05; n=$((n+1)); done\n"
                           "exec env -u LCM_DEFAULT_URL "
                        << svc_test::ropetrackd_path() << " --config " << write_config(dir).string()
                        << " --source synthetic:slow_motion --realtime\n";
  Child child({"/usr/bin/unshare", "-n", "/bin/sh", script.string()},
              {"NOTIFY_SOCKET=" + notify.path(), "JOURNAL_STREAM="}, dir / "out", dir / "err");
  REQUIRE(notify.wait_for("READY=1", 60s));
  std::this_thread::sleep_for(500ms);
  // The whole namespace holds only the daemon's sockets (and the capture's packet socket).
  const auto found = socket_violations(child.pid(), SocketPolicy{true});
  INFO(joined(found));
  CHECK(found.empty());
  const auto inodes = security_test::socket_inodes(child.pid());
  const auto tables = security_test::socket_tables(child.pid());
  int udp = 0;
  for (const auto inode : inodes) udp += tables.count(inode) && tables.at(inode).table == "udp";
  CHECK(udp == 1);  // LCM's send socket; no receive socket: the daemon subscribes to nothing
  for (const auto& [inode, s] : tables) {
    INFO(s.table << " " << s.local_address);
    CHECK_FALSE(s.listening);
  }

  // The capture ends after 60 datagrams to the LCM port (about 1 s of rope states and clouds).
  for (int i = 0; i < 600 && !fs::exists(counts); ++i) std::this_thread::sleep_for(100ms);
  REQUIRE(fs::exists(counts));
  int lcm_ttl0 = 0, lcm_other = 0, control_ttl1 = 0;
  for (const auto& line : svc_test::lines_of(svc_test::read_text(counts))) {
    std::istringstream f(line);
    std::string group;
    int port = 0, ttl = 0, n = 0;
    f >> group >> port >> ttl >> n;
    if (port == 7667 && group == "239.255.76.67" && ttl == 0)
      lcm_ttl0 += n;
    else if (port == 7667)
      lcm_other += n;
    if (port == 7668 && ttl == 1) control_ttl1 += n;
  }
  INFO(svc_test::read_text(counts));
  CHECK(control_ttl1 == 1);  // the capture reads TTLs: it saw its own TTL-1 control datagram as 1
  CHECK(lcm_ttl0 >= 60);
  CHECK(lcm_other == 0);

  child.signal(SIGTERM);
  const auto status = child.wait_exit(30s);
  REQUIRE(status);
  CHECK(svc_test::exit_code(*status) == 0);
  const std::string log = svc_test::read_text(dir / "err");
  INFO(log);
  CHECK(log.find("LCM udpm://239.255.76.67:7667?ttl=0,") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("errors and log lines show the control bytes of an input escaped, never raw", "[security]") {
  // Issue 23: control bytes appeared raw in some errors (a terminal escape in a path could clear
  // the screen or forge a line). One mechanism at the edges: every command's error line, the
  // daemon's start-up error and every daemon log line escape them.
  const std::string escape = "\x1b[2J\x1b]0;forged\x07";
  CHECK(ropetrack::escape_control_bytes("a\x1b[2Jb\nsecond\tline") == "a\\x1b[2Jb\nsecond\\x09line");
  CHECK(ropetrack::service::format_log_line(ropetrack::config::LogLevel::kError, "file " + escape).find('\x1b') ==
        std::string::npos);
  const auto dir = svc_test::make_temp_dir("controls");
  std::ofstream(dir / "empty.yaml").close();
  for (const std::string& command :
       {svc_test::ropetrack_path() + " play --source 'tum:" + dir.string() + "/" + escape + "'",
        svc_test::ropetrackd_path() + " --config " + (dir / "empty.yaml").string() +
            " --source 'lcmlog:" + dir.string() + "/" + escape + "' --lcm-url memq://",
        svc_test::ropetrack_path() + " export '" + dir.string() + "/" + escape + "' --csv " +
            (dir / "out.csv").string()}) {
    std::string output;
    const int status = svc_test::run_command(command + " 2>&1", &output);
    INFO(command << "\n" << output);
    CHECK(status != 0);
    CHECK(output.find('\x1b') == std::string::npos);
    CHECK(output.find('\x07') == std::string::npos);
    CHECK(output.find("\\x1b[2J\\x1b]0;forged\\x07") != std::string::npos);
  }
  std::filesystem::remove_all(dir);
}
