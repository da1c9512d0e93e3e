// The systemd units: `systemd-analyze verify` passes (on copies whose ExecStart is the binary in
// this build tree) and `systemd-analyze security --offline=yes` scores at most 2.0.
#include <catch2/catch.hpp>

#include <regex>

#include "service_test_util.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kUnits = fs::path(ROPETRACK_BINARY_DIR) / "systemd" / "build-tree";

double exposure(const std::string& output) {
  std::smatch m;
  static const std::regex score("Overall exposure level for [^:]+: ([0-9.]+)");
  if (!std::regex_search(output, m, score)) return 99.0;
  return std::stod(m[1]);
}

}  // namespace

TEST_CASE("systemd units verify and score at most 2.0 in systemd-analyze security", "[service]") {
  const auto dir = svc_test::make_temp_dir("units");
  fs::copy_file(kUnits / "ropetrackd.service", dir / "ropetrackd.service");
  fs::copy_file(kUnits / "ropetrackd@.service", dir / "ropetrackd@.service");
  fs::create_symlink("ropetrackd@.service", dir / "ropetrackd@kinect0.service");
  REQUIRE(fs::exists(svc_test::ropetrackd_path()));
  for (const std::string unit : {"ropetrackd.service", "ropetrackd@kinect0.service"}) {
    std::string output;
    const int verify = svc_test::run_command("systemd-analyze verify " + (dir / unit).string(), &output);
    INFO(unit << ": " << output);
    CHECK(verify == 0);
    CHECK(output.find("Unknown key") == std::string::npos);
    const int security =
        svc_test::run_command("systemd-analyze security --offline=yes " + (dir / unit).string(), &output);
    CHECK(security == 0);
    const double score = exposure(output);
    INFO("exposure " << score);
    CHECK(score <= 2.0);
    CHECK(svc_test::run_command("systemd-analyze security --offline=yes --threshold=20 " + (dir / unit).string(),
                                nullptr) == 0);
  }
  const std::string text = svc_test::read_text(dir / "ropetrackd@.service");
  CHECK(text.find("--config /etc/ropetrack/%i.yaml") != std::string::npos);
  CHECK(text.find("Type=notify") != std::string::npos);
  CHECK(text.find("WatchdogSec=") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("the unit checks can fail: a missing ExecStart and a weak unit are caught", "[service]") {
  const auto dir = svc_test::make_temp_dir("badunit");
  std::string text = svc_test::read_text(kUnits / "ropetrackd.service");
  const auto exec = text.find("ExecStart=");
  REQUIRE(exec != std::string::npos);
  std::string missing = text;
  missing.insert(exec + std::string("ExecStart=").size(), "/nonexistent");
  std::ofstream(dir / "ropetrackd.service") << missing;
  std::string output;
  CHECK(svc_test::run_command("systemd-analyze verify " + (dir / "ropetrackd.service").string(), &output) != 0);
  // The same service without its [Service] hardening.
  std::ofstream(dir / "weak.service") << "[Service]\nType=notify\nExecStart=" << svc_test::ropetrackd_path() << "\n";
  svc_test::run_command("systemd-analyze security --offline=yes " + (dir / "weak.service").string(), &output);
  CHECK(exposure(output) > 5.0);
  fs::remove_all(dir);
}
