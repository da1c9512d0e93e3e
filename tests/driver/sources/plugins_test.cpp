// The `synthetic:` camera is a plugin module the driver loads on demand (driver/plugins.hpp).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "ropetrack/driver/source_factory.hpp"

using namespace ropetrack;

namespace {
struct PluginDir {
  std::string saved;
  bool had = false;
  explicit PluginDir(const std::string& dir) {
    if (const char* v = std::getenv("ROPETRACK_PLUGIN_DIR")) {
      saved = v;
      had = true;
    }
    setenv("ROPETRACK_PLUGIN_DIR", dir.c_str(), 1);
  }
  ~PluginDir() {
    if (had) setenv("ROPETRACK_PLUGIN_DIR", saved.c_str(), 1);
    else unsetenv("ROPETRACK_PLUGIN_DIR");
  }
};
}  // namespace

// One process loads the module once, so the missing case runs in a child (fork) first.
TEST_CASE("synthetic: without its plugin module is a fatal source error naming where it looked", "[sources]") {
  const auto empty = std::filesystem::temp_directory_path() / "ropetrack-no-plugins";
  std::filesystem::create_directories(empty);
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    PluginDir dir(empty.string());
    try {
      open_source("synthetic:static");
      _exit(2);  // opened: wrong
    } catch (const SourceError& e) {
      const std::string what = e.what();
      const bool named = what.find("libropetrack_synthetic_camera.so not found") != std::string::npos &&
                         what.find(empty.string()) != std::string::npos;
      _exit(e.kind() == SourceError::Kind::kFatal && named ? 0 : 3);
    }
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("synthetic: loads its plugin from ROPETRACK_PLUGIN_DIR and streams the scene", "[sources]") {
  PluginDir dir(std::string(ROPETRACK_BINARY_DIR) + "/lib/ropetrack");
  auto source = open_source("synthetic:static");
  CHECK(source->uri() == "synthetic:static");
  CHECK_FALSE(source->is_live());
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
  CHECK(frame.bgr.cols == 640);
  CHECK(frame.depth_mm.rows == 480);
}
