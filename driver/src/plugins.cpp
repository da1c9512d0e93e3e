#include "ropetrack/driver/plugins.hpp"

#include <dlfcn.h>
#include <elf.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <vector>

namespace ropetrack::driver {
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
    if (const std::string bad = check_shared_object(path); !bad.empty()) {
      where = path + ": " + bad + " (reinstall the package, or rebuild)";
      return nullptr;
    }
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

// pread of exactly `size` bytes at `offset`.
bool read_at(int fd, void* out, size_t size, off_t offset) {
  return ::pread(fd, out, size, offset) == static_cast<ssize_t>(size);
}

}  // namespace

std::string check_shared_object(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::string("cannot open: ") + std::strerror(errno);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return std::string("cannot stat: ") + std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return "not a regular file";
  const auto file_size = static_cast<uint64_t>(st.st_size);
  const std::string size_text = " (the file is " + std::to_string(file_size) + " bytes: cut short?)";
  Elf64_Ehdr header{};
  if (file_size < SELFMAG || !read_at(fd, &header, SELFMAG, 0) || std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0) {
    return "not an ELF file";
  }
  if (file_size < sizeof header || !read_at(fd, &header, sizeof header, 0))
    return "shorter than an ELF header" + size_text;
  if (header.e_ident[EI_CLASS] != ELFCLASS64) return "not a 64-bit ELF module";
#if defined(__x86_64__)
  if (header.e_machine != EM_X86_64) return "not an x86-64 ELF module";
#elif defined(__aarch64__)
  if (header.e_machine != EM_AARCH64) return "not an AArch64 ELF module";
#endif
  if (header.e_type != ET_DYN) return "not a shared object";
  // Sizes are checked in 64 bits against the file: an offset plus a count times an entry size.
  const auto table_fits = [&](uint64_t offset, uint64_t count, uint64_t entry) {
    return entry != 0 && count <= file_size / entry && offset <= file_size && count * entry <= file_size - offset;
  };
  if (header.e_phentsize != sizeof(Elf64_Phdr) || !table_fits(header.e_phoff, header.e_phnum, header.e_phentsize)) {
    return "its program headers run past the end of the file" + size_text;
  }
  if (header.e_shnum != 0 && !table_fits(header.e_shoff, header.e_shnum, header.e_shentsize)) {
    return "its section header table runs past the end of the file" + size_text;
  }
  for (uint16_t i = 0; i < header.e_phnum; ++i) {
    Elf64_Phdr segment{};
    if (!read_at(fd, &segment, sizeof segment, static_cast<off_t>(header.e_phoff + uint64_t{i} * sizeof segment))) {
      return "cannot read its program headers" + size_text;
    }
    if (segment.p_type != PT_LOAD && segment.p_type != PT_DYNAMIC) continue;
    if (segment.p_offset > file_size || segment.p_filesz > file_size - segment.p_offset) {
      return "segment " + std::to_string(i) + " runs past the end of the file" + size_text;
    }
  }
  return {};
}

std::unique_ptr<FrameSource> open_synthetic_camera(const std::string& scene, const SourceOptions& options) {
  std::string error;
  const OpenSynthetic open = load_synthetic(error);
  if (!open) throw SourceError(SourceError::Kind::kFatal, "source 'synthetic:" + scene + "': " + error);
  std::unique_ptr<FrameSource> source(open(&scene, &options, &error));
  if (!source && error.rfind(kOutOfMemoryPrefix, 0) == 0)
    throw SourceOutOfMemory("source 'synthetic:" + scene + "': " + error);
  if (!source) throw SourceError(SourceError::Kind::kFatal, error);
  return source;
}

}  // namespace ropetrack::driver
