#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <string>

#include "curves.hpp"
#include "ropetrack/formats/point_file.hpp"
#include "ropetrack/estimator/registration/registration.hpp"
#include "ropetrack/estimator/tracker/tracker_config.hpp"

using namespace ropetrack::registration;
using namespace ropetrack::registration::test;

namespace {
const std::string dir = std::string(ROPETRACK_BINARY_DIR) + "/registration_cli_test_";
void write(const std::string& path, const Eigen::MatrixX3d& points) {
  std::ofstream out(path);
  ropetrack::formats::write_xyz(out, points);
}
int run(const std::string& args) { return std::system((std::string(ROPETRACK_TOOL) + " register " + args).c_str()); }
}  // namespace

TEST_CASE("ropetrack register reproduces the library bit for bit", "[registration][cli]") {
  const Eigen::MatrixX3d prior = make_curve(Shape::kU, 1.0, 50);
  const Eigen::MatrixX3d cloud =
      tube_cloud(make_curve(Shape::kU, 1.0, 1000).rowwise() + Eigen::RowVector3d(0.005, 0, 0), 1000, 0.005, 0.001, 31);
  write(dir + "cloud.xyz", cloud);
  write(dir + "nodes.xyz", prior);
  // Through the text files (17 significant digits: the same doubles).
  const Eigen::MatrixX3d cloud_read = ropetrack::formats::read_point_file(dir + "cloud.xyz");
  REQUIRE(cloud_read == cloud);

  // The tool's defaults are one registration's (single_registration_defaults(), not the
  // tracker's), with SPR's surface offset off as in the tracker, which corrects the cloud itself.
  RegistrationOptions options = single_registration_defaults();
  options.spr.surface_offset = 0.0;
  const RegistrationResult expected = RopeRegistration(options).register_frame(cloud_read, prior);
  REQUIRE(expected.status == RegistrationStatus::kOk);
  REQUIRE(run("--cloud " + dir + "cloud.xyz --nodes " + dir + "nodes.xyz -o " + dir + "out.xyz") == 0);
  CHECK(ropetrack::formats::read_point_file(dir + "out.xyz") == expected.nodes);

  REQUIRE(run("--cloud " + dir + "cloud.xyz --nodes " + dir + "nodes.xyz --no-postprocess -o " + dir + "raw.xyz") == 0);
  CHECK(ropetrack::formats::read_point_file(dir + "raw.xyz") == expected.spr_nodes);

  options.spr.beta = 0.08;
  const RegistrationResult with_set = RopeRegistration(options).register_frame(cloud_read, prior);
  REQUIRE(run("--cloud " + dir + "cloud.xyz --nodes " + dir + "nodes.xyz --set registration.spr.beta=0.08 -o " + dir +
              "set.xyz") == 0);
  CHECK(ropetrack::formats::read_point_file(dir + "set.xyz") == with_set.nodes);

  std::ofstream(dir + "config.yaml") << "registration:\n  spr:\n    beta: 0.08\n";
  REQUIRE(run("--cloud " + dir + "cloud.xyz --nodes " + dir + "nodes.xyz --config " + dir + "config.yaml -o " + dir +
              "cfg.xyz") == 0);
  CHECK(ropetrack::formats::read_point_file(dir + "cfg.xyz") == with_set.nodes);

  // The file overrides the tool's defaults: the tracker's structure priors and rope.length.
  RegistrationOptions tracker_options = ropetrack::tracker::tracker_registration_defaults();
  tracker_options.spr.surface_offset = 0.0;
  const RegistrationResult as_tracker = RopeRegistration(tracker_options).register_frame(cloud_read, prior, 0.9);
  REQUIRE(as_tracker.nodes != expected.nodes);
  std::ofstream(dir + "tracker.yaml")
      << "rope:\n  length: 0.9\nregistration:\n  spr:\n    lambda: 1000\n    tau: 1000\n";
  REQUIRE(run("--cloud " + dir + "cloud.xyz --nodes " + dir + "nodes.xyz --config " + dir + "tracker.yaml -o " + dir +
              "tracker.xyz") == 0);
  CHECK(ropetrack::formats::read_point_file(dir + "tracker.xyz") == as_tracker.nodes);

  // A degenerate input gives a non-zero exit status and no nodes.
  write(dir + "few.xyz", cloud.topRows(5));
  CHECK(run("--cloud " + dir + "few.xyz --nodes " + dir + "nodes.xyz -o " + dir + "few_out.xyz 2>/dev/null") != 0);
  // A bad file is refused with its name and line.
  std::ofstream(dir + "bad.xyz") << "1 2 3\n4 5\n";
  CHECK(run("--cloud " + dir + "bad.xyz --nodes " + dir + "nodes.xyz 2>" + dir + "bad.err") != 0);
  std::ifstream err(dir + "bad.err");
  const std::string message((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  CHECK(message.find("bad.xyz:2: expected 3 numbers") != std::string::npos);
}
