// The `synthetic:` camera is a plugin module the driver loads on demand (driver/plugins.hpp).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "ropetrack/driver/plugins.hpp"
#include "ropetrack/driver/source_factory.hpp"

using ropetrack::driver::check_shared_object;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceStatus;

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
    if (had)
      setenv("ROPETRACK_PLUGIN_DIR", saved.c_str(), 1);
    else
      unsetenv("ROPETRACK_PLUGIN_DIR");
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

TEST_CASE("synthetic: a plugin module cut short is refused by name before dlopen, not a SIGBUS", "[sources]") {
  // Issue 23, item 9: a truncated libropetrack_synthetic_camera.so (an interrupted copy) killed
  // play and ropetrackd with SIGBUS and nothing on stderr.
  const std::filesystem::path whole =
      std::string(ROPETRACK_BINARY_DIR) + "/lib/ropetrack/libropetrack_synthetic_camera.so";
  CHECK(check_shared_object(whole.string()).empty());
  const auto dir = std::filesystem::temp_directory_path() / ("ropetrack-cut-plugin-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto cut = dir / "libropetrack_synthetic_camera.so";
  const auto size = std::filesystem::file_size(whole);
  for (const uintmax_t keep : {uintmax_t{10}, uintmax_t{100}, uintmax_t{4096}, size / 2, size - 1}) {
    INFO("kept " << keep << " of " << size << " bytes");
    std::filesystem::copy_file(whole, cut, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(cut, keep);
    const std::string why = check_shared_object(cut.string());
    CHECK_THAT(why, Catch::Contains("the file is " + std::to_string(keep) + " bytes: cut short?"));
  }
  {
    std::ofstream(dir / "text.so") << "not a module\n";
    CHECK(check_shared_object((dir / "text.so").string()) == "not an ELF file");
    CHECK(check_shared_object(dir.string()) == "not a regular file");
  }
  // Through a command (a new process: this one may have loaded the module already): exit 1 with
  // the file named; the code before died here by SIGBUS.
  const auto err = dir / "err.txt";
  const std::string command = "ROPETRACK_PLUGIN_DIR=" + dir.string() + " " + ROPETRACK_BINARY_DIR +
                              "/tools/ropetrack play --source synthetic:static 2>" + err.string();
  const int status = std::system(command.c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains(cut.string() + ": segment") || Catch::Contains(cut.string() + ": its"));
  CHECK_THAT(text, Catch::Contains("cut short?"));
  std::filesystem::remove_all(dir);
}
