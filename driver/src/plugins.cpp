#include "ropetrack/driver/plugins.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

namespace ropetrack {
namespace {

using OpenSynthetic = FrameSource* (*)(const std::string*, const SourceOptions*, std::string*);

std::vector<std::string> plugin_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("ROPETRACK_PLUGIN_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back((exe.parent_path().parent_path() / "lib" / "ropetrack").string());
  dirs.emplace_back(ROPETRACK_INSTALL_PLUGIN_DIR);
  return dirs;
}

// Loaded once per process and never unloaded: sources made by it may outlive any caller.
OpenSynthetic load_synthetic(std::string& where) {
  static std::mutex mutex;
  static OpenSynthetic entry = nullptr;
  std::lock_guard lock(mutex);
  if (entry) return entry;
  std::string searched;
  for (const std::string& dir : plugin_dirs()) {
    const std::string path = dir + "/libropetrack_synthetic_camera.so";
    searched += (searched.empty() ? "" : ", ") + path;
    if (::access(path.c_str(), R_OK) != 0) continue;
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!handle) {
      const char* why = ::dlerror();
      where = path + ": " + (why ? why : "cannot load");
      return nullptr;
    }
    entry = reinterpret_cast<OpenSynthetic>(::dlsym(handle, "ropetrack_open_synthetic_camera"));
    if (!entry) {
      where = path + ": no ropetrack_open_synthetic_camera in it";
      return nullptr;
    }
    return entry;
  }
  where = "libropetrack_synthetic_camera.so not found (searched " + searched + ")";
  return nullptr;
}

}  // namespace

std::unique_ptr<FrameSource> open_synthetic_camera(const std::string& scene, const SourceOptions& options) {
  std::string error;
  const OpenSynthetic open = load_synthetic(error);
  if (!open) throw SourceError(SourceError::Kind::kFatal, "source 'synthetic:" + scene + "': " + error);
  std::unique_ptr<FrameSource> source(open(&scene, &options, &error));
  if (!source && error.rfind(kOutOfMemoryPrefix, 0) == 0) throw SourceOutOfMemory("source 'synthetic:" + scene + "': " + error);
  if (!source) throw SourceError(SourceError::Kind::kFatal, error);
  return source;
}

}  // namespace ropetrack
