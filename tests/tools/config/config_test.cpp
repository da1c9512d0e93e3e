// The one config file: defaults, unknown keys, wrong types, ranges, --set, the documented dump.
#include <catch2/catch.hpp>

#include "ropetrack/config/colour_hint.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/config/options_io.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>

#include <cstdlib>
#include <sstream>

using namespace ropetrack::config;

namespace {
std::string load_error(const std::string& yaml) {
  RopetrackConfig c;
  try {
    load_options_yaml_text(yaml, c, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("a config file sets the keys it names and keeps the other defaults", "[config]") {
  RopetrackConfig c;
  load_options_yaml_text(
      "registration:\n  spr:\n    max_iterations: 7\ntracking:\n  num_nodes: 40\n"
      "perception:\n  recovery:\n    enabled: false\ndaemon:\n  channel_prefix: CAM2\n",
      c, "test.yaml");
  CHECK(c.tracker.registration.spr.max_iterations == 7);
  CHECK(c.tracker.tracking.num_nodes == 40);
  CHECK_FALSE(c.tracker.perception.recovery.enabled);
  CHECK(c.daemon.channel_prefix == "CAM2");
  CHECK(c.tracker.simulation.num_links == RopetrackConfig{}.tracker.simulation.num_links);
}

TEST_CASE("bad config files are refused with the file and the key", "[config]") {
  CHECK(load_error("tracking:\n  num_nodes: 2\n").find("test.yaml: tracking.num_nodes = 2 is out of range") == 0);
  CHECK(load_error("tracking:\n  nodes: 40\n") == "test.yaml: tracking.nodes: unknown key");
  CHECK(load_error("trackin:\n  num_nodes: 40\n").find("test.yaml: trackin: unknown key") == 0);  // + a guess, below
  CHECK(load_error("tracking:\n  num_nodes: forty\n") ==
        "test.yaml: tracking.num_nodes: expected an integer, got 'forty'");
  CHECK(load_error("perception:\n  recovery:\n    enabled: maybe\n").find("expected true or false") !=
        std::string::npos);
  CHECK(load_error("tracking: 3\n") == "test.yaml: tracking: expected a mapping");
  CHECK(load_error("tracking:\n  gate_distance: .nan\n").find("tracking.gate_distance") != std::string::npos);
  CHECK(load_error("[1, 2]\n") == "test.yaml: expected a mapping at the top level");
  CHECK(load_error("tracking: {num_nodes: [1,2]}\n").find("tracking.num_nodes: expected an integer") !=
        std::string::npos);
  CHECK(load_error("a: b: c\n").find("not valid YAML") != std::string::npos);
  CHECK(load_error("daemon:\n  channel_prefix: \"bad prefix!\"\n").find("daemon.") != std::string::npos);
  CHECK(load_error("").empty());
}

TEST_CASE("set overrides by dotted key (--set)", "[config]") {
  RopetrackConfig c;
  apply_option_override(c, "registration.spr.max_iterations=12");
  CHECK(c.tracker.registration.spr.max_iterations == 12);
  apply_option_override(c, "tracking.simulation_enabled=false");
  CHECK_FALSE(c.tracker.tracking.simulation_enabled);
  CHECK_THROWS_WITH(apply_option_override(c, "tracking.nope=1"), "--set tracking.nope: unknown key");
  CHECK_THROWS_WITH(apply_option_override(c, "tracking.num_nodes=x"), Catch::Contains("expected an integer"));
  CHECK_THROWS_WITH(apply_option_override(c, "tracking.num_nodes=1"), Catch::Contains("out of range"));
  CHECK_THROWS_WITH(apply_option_override(c, "novalue"), Catch::Contains("expected key=value"));
}

TEST_CASE("the documented defaults load back to the defaults", "[config]") {
  const std::string yaml = default_config_yaml();
  CHECK(yaml.find("# ") != std::string::npos);
  RopetrackConfig c;
  c.tracker.tracking.num_nodes = 77;
  load_options_yaml_text(yaml, c, "defaults");
  CHECK(c.tracker.tracking.num_nodes == RopetrackConfig{}.tracker.tracking.num_nodes);
  CHECK(c.tracker.registration.spr.max_iterations == RopetrackConfig{}.tracker.registration.spr.max_iterations);
  CHECK(c.tracker.controller.kp == RopetrackConfig{}.tracker.controller.kp);
}

TEST_CASE("a missing config file names the path", "[config]") {
  CHECK_THROWS_WITH(load_config("/nonexistent/ropetrack.yaml"), "/nonexistent/ropetrack.yaml: cannot open config file");
}

namespace {
std::string load_config_error(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  char path[] = "/tmp/ropetrack-config-test-XXXXXX";
  const int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  REQUIRE(write(fd, yaml.data(), yaml.size()) == static_cast<ssize_t>(yaml.size()));
  close(fd);
  std::string error;
  try {
    std::vector<std::string> warnings;
    load_config(path, sets, &warnings);
  } catch (const ConfigError& e) {
    error = e.what();
  }
  unlink(path);
  return error;
}
}  // namespace

TEST_CASE("an out-of-range value is named by its full key path in every section", "[config]") {
  // One nested key per section (and sub-section): the message must carry the whole path.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"rope:\n  radius: 1.0\n", "rope.radius = 1"},
      {"perception:\n  segmentation:\n    value_min: 999\n", "perception.segmentation.value_min = 999"},
      {"perception:\n  background:\n    frames: -1\n", "perception.background.frames = -1"},
      {"perception:\n  downsample:\n    voxel_size: -1\n", "perception.downsample.voxel_size = -1"},
      {"registration:\n  spr:\n    beta: 100\n", "registration.spr.beta = 100"},
      {"registration:\n  postprocess:\n    max_iterations: -5\n", "registration.postprocess.max_iterations = -5"},
      {"simulation:\n  num_links: 1\n", "simulation.num_links = 1"},
      {"controller:\n  kp: -1\n", "controller.kp = -1"},
      {"tracking:\n  lost_frames: 0\n", "tracking.lost_frames = 0"},
      {"daemon:\n  status_period: 1000\n", "daemon.status_period = 1000"},
  };
  for (const auto& [yaml, expected] : cases) {
    INFO(yaml);
    CHECK_THAT(load_error(yaml), Catch::Contains(expected));
  }
  // Cross-field rules are named by their section's path too.
  CHECK_THAT(load_error("registration:\n  spr:\n    min_iterations: 20\n    max_iterations: 10\n"),
             Catch::Contains("registration.spr.min_iterations: must not exceed max_iterations"));
  CHECK_THAT(load_error("perception:\n  segmentation:\n    value_min: 200\n    value_max: 100\n"),
             Catch::Contains("perception.segmentation.value_min"));
  CHECK_THAT(load_error("daemon:\n  channel_prefix: 'a b'\n"), Catch::Contains("daemon.channel_prefix"));
}

TEST_CASE("enum options are written by name, and numbers or unknown names are refused", "[config]") {
  RopetrackConfig c;
  load_options_yaml_text("controller:\n  law: pd\nregistration:\n  postprocess:\n    linear_solver: dense_qr\n", c,
                         "t.yaml");
  CHECK(c.tracker.controller.law == ropetrack::simulation::ControlLaw::kPd);
  CHECK(c.tracker.registration.postprocess.linear_solver == ropetrack::registration::LinearSolver::kDenseQr);
  CHECK_THAT(load_error("controller:\n  law: 1\n"),
             Catch::Contains("controller.law: expected feedback_linearization or pd, got '1'"));
  CHECK_THAT(load_error("registration:\n  spr:\n    sigma2_init_mode: warm\n"),
             Catch::Contains("registration.spr.sigma2_init_mode: expected all_pairs or nearest_node"));
  apply_option_override(c, "controller.law=feedback_linearization");
  CHECK(c.tracker.controller.law == ropetrack::simulation::ControlLaw::kFeedbackLinearization);
  CHECK_THROWS_WITH(apply_option_override(c, "controller.law=0"),
                    Catch::Contains("expected feedback_linearization or pd"));
  const std::string dump = default_config_yaml();
  CHECK_THAT(dump, Catch::Contains("law: feedback_linearization"));
  CHECK_THAT(dump, Catch::Contains("linear_solver: sparse_normal_cholesky"));
}

TEST_CASE("one rope section describes the rope and the old keys still work with a warning", "[config]") {
  const std::string dump = default_config_yaml();
  CHECK_THAT(dump, Catch::Contains("rope:\n"));
  // The five old keys are gone from the file format.
  for (const char* gone : {"rope_radius:", "radius_m:", "rope_length_m:", "surface_offset:", "  rope_length:"}) {
    INFO(gone);
    CHECK(dump.find(gone) == std::string::npos);
  }
  char path[] = "/tmp/ropetrack-config-test-XXXXXX";
  const int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  const std::string yaml =
      "tracking:\n  rope_radius: 0.004\nsimulation:\n  rope_length_m: 0.8\ncontroller:\n  kp_n_per_m: 12\n";
  REQUIRE(write(fd, yaml.data(), yaml.size()) == static_cast<ssize_t>(yaml.size()));
  close(fd);
  std::vector<std::string> warnings;
  const RopetrackConfig c = load_config(path, {"daemon.status_period_s=0.5"}, &warnings);
  unlink(path);
  CHECK(c.tracker.rope.radius == 0.004);
  CHECK(c.tracker.rope.length == 0.8);
  CHECK(c.tracker.controller.kp == 12.0);
  CHECK(c.daemon.status_period_s == 0.5);
  REQUIRE(warnings.size() == 4);
  CHECK_THAT(warnings[0], Catch::Contains("tracking.rope_radius is deprecated: read as rope.radius"));
  CHECK_THAT(warnings[3], Catch::Contains("--set daemon.status_period_s is deprecated: read as daemon.status_period"));
  // An old and a new name for one key: refused, naming both.
  CHECK_THAT(load_config_error("rope:\n  radius: 0.004\ntracking:\n  rope_radius: 0.003\n"),
             Catch::Contains("both tracking.rope_radius (deprecated) and rope.radius are set"));
}

TEST_CASE("cross-key rules are checked after every --set, whatever their order", "[config]") {
  // min_iterations 20 alone breaks min <= max; with max 30 set after it the result is valid.
  CHECK(load_config_error("", {"registration.spr.min_iterations=20", "registration.spr.max_iterations=30"}).empty());
  CHECK(load_config_error("", {"registration.spr.max_iterations=30", "registration.spr.min_iterations=20"}).empty());
  CHECK_THAT(load_config_error("", {"registration.spr.min_iterations=40"}),
             Catch::Contains("registration.spr.min_iterations: must not exceed max_iterations"));
}

TEST_CASE("a channel prefix LCM cannot publish and an oversized frame name are refused", "[config]") {
  CHECK_THAT(load_error("daemon:\n  channel_prefix: " + std::string(100, 'A') + "\n"),
             Catch::Contains("daemon.channel_prefix: 100 characters is too long"));
  CHECK(load_error("daemon:\n  channel_prefix: " + std::string(52, 'A') + "\n").empty());  // 52 + 11 = 63
  CHECK_THAT(load_error("daemon:\n  channel_prefix: " + std::string(53, 'A') + "\n"), Catch::Contains("too long"));
  CHECK_THAT(load_error("daemon:\n  frame_name: " + std::string(1000, 'f') + "\n"),
             Catch::Contains("daemon.frame_name: 1000 characters is too long"));
}

TEST_CASE("a config file is read with a size limit and a directory or FIFO is named", "[config]") {
  char dir_template[] = "/tmp/ropetrack-config-bounds-XXXXXX";
  const std::string dir = mkdtemp(dir_template);
  const std::string big = dir + "/big.yaml";
  {
    FILE* f = std::fopen(big.c_str(), "w");
    REQUIRE(f);
    std::fputs("# ", f);
    for (int i = 0; i < (2 << 20); ++i) std::fputc('x', f);
    std::fclose(f);
  }
  CHECK_THROWS_WITH(load_config(big), Catch::Contains("larger than the 1 MB limit of a config file"));
  CHECK_THROWS_WITH(load_config(dir), Catch::Contains("is a directory, expected a config file"));
  const std::string fifo = dir + "/fifo.yaml";
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(load_config(fifo), Catch::Contains("not a regular file"));
  unlink(fifo.c_str());
  unlink(big.c_str());
  rmdir(dir.c_str());
}

TEST_CASE("an unknown key is answered with the nearest known key of its section", "[config]") {
  CHECK(load_error("daemon:\n  publish_frame: true\n") ==
        "test.yaml: daemon.publish_frame: unknown key; did you mean 'daemon.publish_frames'?");
  CHECK(load_error("trackin:\n  num_nodes: 40\n") == "test.yaml: trackin: unknown key; did you mean 'tracking'?");
  CHECK(load_error("tracking:\n  num_nods: 40\n") ==
        "test.yaml: tracking.num_nods: unknown key; did you mean 'tracking.num_nodes'?");
  // Nothing near: no guess.
  CHECK(load_error("tracking:\n  colour_of_the_sky: 1\n") == "test.yaml: tracking.colour_of_the_sky: unknown key");
  RopetrackConfig c;
  CHECK_THROWS_WITH(apply_option_override(c, "tracking.num_node=40"),
                    "--set tracking.num_node: unknown key; did you mean 'tracking.num_nodes'?");
  CHECK_THROWS_WITH(apply_option_override(c, "trackng.num_nodes=40"),
                    "--set trackng.num_nodes: unknown key; did you mean 'tracking.num_nodes'?");
  CHECK_THROWS_WITH(apply_option_override(c, "tracking.nope=1"), "--set tracking.nope: unknown key");
}

TEST_CASE("config --defaults writes the shortest numbers that read back exactly", "[config]") {
  CHECK(detail::shortest_number(0.005) == "0.005");
  CHECK(detail::shortest_number(1.0 / 30.0) == "0.03333333333333333");
  CHECK(detail::shortest_number(1e-6) == "1e-06");
  CHECK(detail::shortest_number(2.0) == "2");
  const std::string dump = default_config_yaml();
  CHECK(dump.find("0.0050000000000000001") == std::string::npos);
  // No number of the dump has more significant digits than its value needs: every value line
  // re-printed by the shortest form is unchanged.
  std::istringstream lines(dump);
  std::string line;
  int numbers = 0;
  while (std::getline(lines, line)) {
    const auto colon = line.find(": ");
    if (line.find('#') != std::string::npos || colon == std::string::npos) continue;
    const std::string value = line.substr(colon + 2);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0') continue;
    CHECK(detail::shortest_number(v) == value);
    ++numbers;
  }
  CHECK(numbers > 50);
}

TEST_CASE("the hand-eye calibration is a rigid transform of 7 or 16 numbers, named when wrong", "[config]") {
  const std::string base = "daemon:\n  robot_frame: base\n";
  CHECK(load_error(base + "  camera_from_robot: \"0.1 0 0.5 0 0 0 1\"\n").empty());
  CHECK(load_error(base + "  camera_from_robot: \"0 -1 0 0.1  1 0 0 0  0 0 1 0.5  0 0 0 1\"\n").empty());
  CHECK_THAT(load_error(base + "  camera_from_robot: \"0.1 0 0.5 0 0 0 2\"\n"),
             Catch::Contains("daemon.camera_from_robot") && Catch::Contains("norm 2"));
  CHECK_THAT(load_error(base + "  camera_from_robot: \"1 2 3\"\n"), Catch::Contains("3 numbers: expected 7"));
  CHECK_THAT(load_error(base + "  camera_from_robot: \"0.1 0 x 0 0 0 1\"\n"),
             Catch::Contains("'x' is not a finite number"));
  CHECK_THAT(load_error(base + "  camera_from_robot: \"2 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1\"\n"),
             Catch::Contains("is not a rotation"));
  CHECK_THAT(load_error("daemon:\n  robot_frame: base\n"), Catch::Contains("needs camera_from_robot"));
  CHECK_THAT(load_error("daemon:\n  camera_from_robot: \"0 0 0 0 0 0 1\"\n"), Catch::Contains("robot_frame is empty"));
  Eigen::Isometry3d t;
  REQUIRE(parse_rigid_transform("0.1 0.2 0.3 0 0 0.7071067811865476 0.7071067811865476", t, nullptr));
  CHECK((t * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0.1, 1.2, 0.3), 1e-9));  // 90° about z
}

TEST_CASE("colour hint text: what is seen, and the keys that would take it for the rope", "[config][colour]") {
  ropetrack::tracker::ColourHint hint;
  hint.seconds = 3.25;
  hint.survey.foreground_pixels = 2161;
  hint.survey.rope_colour_pixels = 3;
  hint.survey.coloured_pixels = 2000;
  hint.survey.dominant_hues.resize(2);
  hint.survey.dominant_hues[0].hue_min = 114;
  hint.survey.dominant_hues[0].hue_max = 123;
  hint.survey.dominant_hues[0].share = 0.9;
  hint.survey.dominant_hues[1].hue_min = 10;
  hint.survey.dominant_hues[1].hue_max = 19;
  hint.survey.dominant_hues[1].share = 0.1;
  ropetrack::perception::SegmentationOptions current;
  hint.survey.proposed = current;
  hint.survey.proposed.hue_min = 116;
  hint.survey.proposed.hue_max = 124;
  const std::string text = ropetrack::config::colour_hint_text(hint, current);
  CHECK(text ==
        "no rope colour in view for 3.2 s: 3 of 2161 foreground pixels match perception.segmentation "
        "(hue 170..10, saturation >= 120, value 50..255); the foreground's hues: 114..123 90 % 10..19 10 %; "
        "if the largest is the rope, set perception.segmentation hue_min: 116, hue_max: 124 (OpenCV hue "
        "0..179; `ropetrack config --defaults` explains the keys)");
  hint.survey.proposed.saturation_min = 80;
  CHECK(ropetrack::config::colour_hint_text(hint, current).find(", saturation_min: 80 (") != std::string::npos);
  // Nothing coloured, or nothing in front of the background: said so, no proposal.
  hint.survey.dominant_hues.clear();
  CHECK(ropetrack::config::colour_hint_text(hint, current).find("no strong colour") != std::string::npos);
  hint.survey.foreground_pixels = 0;
  CHECK(ropetrack::config::colour_hint_text(hint, current).find("is the rope in view?") != std::string::npos);
}
