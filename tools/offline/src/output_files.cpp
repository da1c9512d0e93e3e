#include "ropetrack/offline/output_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <system_error>

#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/wire/lcm_log.hpp"

namespace ropetrack::offline {
using ropetrack::driver::SourceUri;

std::string errno_suffix(const char* fallback) {
  return std::string(": ") + (errno != 0 ? std::strerror(errno) : fallback);
}
namespace fs = std::filesystem;

std::vector<InputPath> source_inputs(const std::string& uri) {
  SourceUri u;
  try {
    u = SourceUri::parse(uri);
  } catch (const std::exception&) {
    return {};  // open_source reports a malformed URI
  }
  if (u.scheme == "lcmlog" || u.scheme == "oni") return {{u.rest, false, uri}};
  if (u.scheme == "tum") return {{u.rest, true, uri}};
  return {};
}

namespace {

struct Identity {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string where;  // resolved location (for files that do not exist yet)
};

Identity identify(const std::string& path) {
  Identity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
  } else {
    std::error_code ec;
    id.where = fs::weakly_canonical(fs::absolute(path, ec), ec).string();
    if (ec) id.where = fs::absolute(path).lexically_normal().string();
  }
  return id;
}

bool same(const Identity& a, const Identity& b) {
  if (a.exists != b.exists) return false;
  return a.exists ? a.dev == b.dev && a.ino == b.ino : a.where == b.where;
}

[[noreturn]] void refuse(const OutputPath& out, const std::string& other, const std::string& what) {
  throw std::runtime_error("output " + out.label + " (" + out.path + ") is the same file as " + what + " (" + other +
                           "): refused, nothing was written (give the output another name)");
}

}  // namespace

void check_outputs(const std::vector<InputPath>& inputs, const std::vector<OutputPath>& outputs) {
  // A FIFO, socket or device as an output: opening a FIFO with no reader would block without a
  // word, and the temporary-and-rename of AtomicOutput would replace the node with a plain file
  // (as root, /dev/null too). Outputs are files (or folders where a folder is written).
  for (const OutputPath& out : outputs) {
    // "-" is not standard output here: the commands print their summaries there, and a file of
    // that name is never what was meant.
    if (out.path == "-") {
      throw std::runtime_error("output " + out.label +
                               " -: writing to standard output is not supported (the command's "
                               "summary goes there); give a file name, e.g. ./track.txt");
    }
    struct stat st {};
    if (::stat(out.path.c_str(), &st) != 0 || S_ISREG(st.st_mode) || S_ISDIR(st.st_mode)) continue;
    const char* kind = S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISSOCK(st.st_mode) ? "a socket" : "a device";
    throw std::runtime_error("output " + out.label + " (" + out.path + ") is " + kind +
                             ": refused, nothing was written (outputs are regular files, written to a temporary and "
                             "renamed into place: write to a file, then copy it)");
  }
  std::vector<Identity> ids;
  for (const OutputPath& out : outputs) ids.push_back(identify(out.path));
  for (size_t i = 0; i < outputs.size(); ++i) {
    for (const InputPath& in : inputs) {
      if (in.path.empty()) continue;  // an optional input not given
      const Identity in_id = identify(in.path);
      if (!in_id.exists) continue;  // the source reports a missing input
      if (same(ids[i], in_id)) refuse(outputs[i], in.path, "the input " + in.label);
      if (!in.tree || !ids[i].exists) continue;
      std::error_code ec;
      for (fs::recursive_directory_iterator it(in.path, ec), end; !ec && it != end; it.increment(ec)) {
        if (same(ids[i], identify(it->path().string()))) {
          refuse(outputs[i], it->path().string(), "a file of the input " + in.label);
        }
      }
    }
    for (size_t j = 0; j < i; ++j) {
      if (same(ids[i], ids[j])) refuse(outputs[i], outputs[j].path, "the other output " + outputs[j].label);
    }
  }
}

// ---- AtomicOutput ----

/// A streambuf writing to an fd, keeping the first errno.
class AtomicOutput::FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd) { setp(buffer_.data(), buffer_.data() + buffer_.size()); }
  int fd() const { return fd_; }
  int error_number() const { return errno_; }
  bool failed() const { return failed_; }
  /// Writes the buffer out; false (errno kept) on failure.
  bool drain() {
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<size_t>(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        if (!failed_) errno_ = n < 0 ? errno : ENOSPC;
        failed_ = true;
        setp(buffer_.data(), buffer_.data() + buffer_.size());
        return false;
      }
      p += n;
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return true;
  }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  int fd_;
  int errno_ = 0;
  bool failed_ = false;
  std::array<char, 1 << 16> buffer_{};
};

AtomicOutput::AtomicOutput(std::string path) : path_(std::move(path)) {
  const fs::path p(path_);
  dir_ = p.has_parent_path() ? p.parent_path().string() : ".";
  name_ = p.filename().string();
  if (name_.empty() || name_ == "." || name_ == "..") throw std::runtime_error(path_ + ": not a file name");
  dir_fd_ = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd_ < 0) throw std::runtime_error(path_ + ": cannot open for writing: " + dir_ + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstatat(dir_fd_, name_.c_str(), &st, 0) == 0 && S_ISDIR(st.st_mode)) {
    throw std::runtime_error(path_ + ": cannot open for writing: " + std::strerror(EISDIR));
  }
}

AtomicOutput::~AtomicOutput() {
  stream_.reset();
  if (buf_ && buf_->fd() >= 0) ::close(buf_->fd());
  if (created_ && !committed_) ::unlinkat(dir_fd_, temp_name_.c_str(), 0);
  if (dir_fd_ >= 0) ::close(dir_fd_);
}

namespace {
std::string random_suffix() {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  const unsigned v = rd() ^ (static_cast<unsigned>(::getpid()) << 8) ^ counter.fetch_add(1);
  char s[16];
  std::snprintf(s, sizeof s, "%08x", v);
  return s;
}
}  // namespace

int AtomicOutput::create_temp() {
  for (int attempt = 0; attempt < 100; ++attempt) {
    temp_name_ = "." + name_ + "." + random_suffix() + ".tmp";
    const int fd = ::openat(dir_fd_, temp_name_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                            wire::kCreatedFileMode);
    if (fd >= 0) {
      created_ = true;
      temp_display_ = (fs::path(dir_) / temp_name_).string();
      return fd;
    }
    if (errno != EEXIST) throw std::runtime_error(path_ + ": cannot open for writing: " + std::strerror(errno));
  }
  throw std::runtime_error(path_ + ": cannot open for writing: no free temporary name in " + dir_);
}

std::ostream& AtomicOutput::open_text() {
  buf_ = std::make_unique<FdBuf>(create_temp());
  stream_ = std::make_unique<std::ostream>(buf_.get());
  return *stream_;
}

std::unique_ptr<wire::LcmLogWriter> AtomicOutput::open_log() {
  for (int attempt = 0; attempt < 100; ++attempt) {
    temp_name_ = "." + name_ + "." + random_suffix() + ".tmp";
    std::string error;
    int e = 0;
    auto log = wire::LcmLogWriter::create_in(dir_fd_, temp_name_, path_, &error, &e);
    if (log) {
      created_ = true;
      temp_display_ = (fs::path(dir_) / temp_name_).string();
      return log;
    }
    if (e != EEXIST) throw std::runtime_error(path_ + ": cannot open for writing: " + std::strerror(e));
  }
  throw std::runtime_error(path_ + ": cannot open for writing: no free temporary name in " + dir_);
}

std::string AtomicOutput::error() const {
  if (buf_ && buf_->failed()) return "cannot write to " + path_ + ": " + std::strerror(buf_->error_number());
  return "";
}

void AtomicOutput::commit() {
  if (!created_) throw std::runtime_error(path_ + ": nothing was opened to commit");
  if (buf_) {
    stream_->flush();
    if (buf_->failed()) throw std::runtime_error(error());
    const int fd = buf_->fd();
    if (::fdatasync(fd) != 0 && errno != EINVAL) {
      const int e = errno;
      throw std::runtime_error("cannot complete " + path_ + ": " + std::strerror(e));
    }
    const int rc = ::close(fd);
    const int e = errno;
    stream_.reset();
    buf_.reset();
    if (rc != 0) throw std::runtime_error("cannot complete " + path_ + ": " + std::strerror(e));
  }
  if (::renameat(dir_fd_, temp_name_.c_str(), dir_fd_, name_.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + temp_display_ + " to " + path_ + ": " + std::strerror(errno));
  }
  committed_ = true;
  if (::fsync(dir_fd_) != 0 && errno != EINVAL) {
    throw std::runtime_error("cannot complete " + path_ + ": syncing " + dir_ + ": " + std::strerror(errno));
  }
}

// ---- interrupts ----

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_interrupt(int sig) {
  if (g_signal == 0) g_signal = sig;
}
constexpr std::array<int, 3> kSignals{SIGINT, SIGTERM, SIGHUP};
}  // namespace

InterruptHandlers::InterruptHandlers() {
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART
  for (size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], &sa, &old_[i]);
}

InterruptHandlers::~InterruptHandlers() {
  for (size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], &old_[i], nullptr);
}

int interrupt_signal() { return g_signal; }

std::string signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "signal " + std::to_string(sig);
  }
}

}  // namespace ropetrack::offline
