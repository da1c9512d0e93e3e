// The one config file: defaults, unknown keys, wrong types, ranges, --set, the documented dump.
#include <catch2/catch.hpp>

#include "ropetrack/tools/config.hpp"
#include "ropetrack/tools/options_io.hpp"

using namespace ropetrack::tools;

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
  load_options_yaml_text("registration:\n  spr:\n    max_iterations: 7\ntracking:\n  num_nodes: 40\n"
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
  CHECK(load_error("trackin:\n  num_nodes: 40\n") == "test.yaml: trackin: unknown key");
  CHECK(load_error("tracking:\n  num_nodes: forty\n") == "test.yaml: tracking.num_nodes: expected an integer, got 'forty'");
  CHECK(load_error("perception:\n  recovery:\n    enabled: maybe\n").find("expected true or false") != std::string::npos);
  CHECK(load_error("tracking: 3\n") == "test.yaml: tracking: expected a mapping");
  CHECK(load_error("tracking:\n  gate_distance: .nan\n").find("tracking.gate_distance") != std::string::npos);
  CHECK(load_error("[1, 2]\n") == "test.yaml: expected a mapping at the top level");
  CHECK(load_error("tracking: {num_nodes: [1,2]}\n").find("tracking.num_nodes: expected an integer") != std::string::npos);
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
  CHECK(c.tracker.controller.kp_n_per_m == RopetrackConfig{}.tracker.controller.kp_n_per_m);
}

TEST_CASE("a missing config file names the path", "[config]") {
  CHECK_THROWS_WITH(load_config("/nonexistent/ropetrack.yaml"), "/nonexistent/ropetrack.yaml: cannot open config file");
}
