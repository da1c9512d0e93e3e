#include "ropetrack/wire/lcm_log.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <utility>

namespace ropetrack::wire {
namespace {

constexpr uint32_t kMagic = 0xEDA1DA01u;
constexpr int64_t kHeaderBytes = 4 + 8 + 8 + 4 + 4;

uint64_t big_endian(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

std::string errno_text(int error_number) { return error_number ? std::strerror(error_number) : "short write"; }

// ELOOP from O_NOFOLLOW means "the last component is a symlink", which strerror does not say.
std::string open_error_text(int error_number) {
  if (error_number == ELOOP) return "is a symbolic link (refused: recordings never write through one)";
  return std::strerror(error_number);
}

// LCM's event framing (eventlog.c): magic, event number, timestamp, channel length, data length.
constexpr int64_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;

}  // namespace

LcmLogReader::LcmLogReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {
  in_.seekg(0, std::ios::end);
  size_ = in_ ? static_cast<int64_t>(in_.tellg()) : 0;
  in_.clear();
  in_.seekg(0, std::ios::beg);
  if (size_ < 0) size_ = 0;
}

void LcmLogReader::fault(int64_t offset, const std::string& what) {
  ++corrupt_;
  last_error_ = name_ + ": byte " + std::to_string(offset) + ": " + what;
}

bool LcmLogReader::starts_with_event() {
  std::array<uint8_t, 4> magic{};
  const bool ok =
      static_cast<bool>(in_.read(reinterpret_cast<char*>(magic.data()), 4)) && big_endian(magic.data(), 4) == kMagic;
  in_.clear();
  in_.seekg(0);
  return ok;
}

bool LcmLogReader::next(LcmLogEvent& event) {
  for (;;) {
    // Find the magic; anything before it is a skipped region.
    const int64_t scan_start = static_cast<int64_t>(in_.tellg());
    if (scan_start < 0 || scan_start >= size_) return false;
    uint32_t window = 0;
    int64_t pos = scan_start;
    bool found = false;
    while (pos < size_) {
      const int c = in_.get();
      if (c == std::char_traits<char>::eof()) break;
      ++pos;
      window = (window << 8) | static_cast<uint32_t>(c);
      if (pos - scan_start >= 4 && window == kMagic) {
        found = true;
        break;
      }
    }
    const int64_t start = pos - 4;  // of the magic
    // After a corrupt header the bytes up to the next magic belong to that fault (already
    // reported); otherwise they are a region of their own.
    const bool resyncing = resyncing_;
    resyncing_ = false;
    if (!found) {
      if (!resyncing)
        fault(scan_start, std::to_string(size_ - scan_start) + " bytes without an event header at the end");
      return false;
    }
    if (start > scan_start && !resyncing) {
      fault(scan_start, std::to_string(start - scan_start) + " bytes without an event header skipped");
    }
    std::array<uint8_t, kHeaderBytes - 4> header{};
    if (size_ - pos < static_cast<int64_t>(header.size()) ||
        !in_.read(reinterpret_cast<char*>(header.data()), static_cast<std::streamsize>(header.size()))) {
      fault(start, "event header truncated (" + std::to_string(size_ - pos) + " of 24 bytes)");
      return false;
    }
    pos += static_cast<int64_t>(header.size());
    const auto channel_length = static_cast<int32_t>(big_endian(header.data() + 16, 4));
    const auto data_length = static_cast<int32_t>(big_endian(header.data() + 20, 4));
    const int64_t left = size_ - pos;
    std::string bad;
    if (channel_length < 1 || channel_length > kMaxChannelLength) {
      bad = "channel length " + std::to_string(channel_length) + " not in 1.." + std::to_string(kMaxChannelLength);
    } else if (data_length < 0) {
      bad = "negative data length " + std::to_string(data_length);
    } else if (int64_t{channel_length} + data_length > left) {
      bad = "event of " + std::to_string(int64_t{channel_length} + data_length) + " bytes but only " +
            std::to_string(left) + " left (truncated, or an oversize length field)";
    }
    if (!bad.empty()) {
      fault(start, bad);
      in_.clear();
      in_.seekg(start + 1);  // resynchronise at the next magic
      resyncing_ = true;
      continue;
    }
    event.eventnum = static_cast<int64_t>(big_endian(header.data(), 8));
    event.timestamp = static_cast<int64_t>(big_endian(header.data() + 8, 8));
    event.channel.resize(static_cast<size_t>(channel_length));
    event.data.resize(static_cast<size_t>(data_length));
    in_.read(event.channel.data(), channel_length);
    if (data_length > 0) in_.read(reinterpret_cast<char*>(event.data.data()), data_length);
    if (!in_) {
      fault(start, "read error");
      return false;
    }
    return true;
  }
}

// ---------------------------------------------------------------------------------------------
// LcmLogWriter

LcmLogWriter::LcmLogWriter(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}

LcmLogWriter::~LcmLogWriter() { close(nullptr); }

std::unique_ptr<LcmLogWriter> LcmLogWriter::create_in(int dir_fd, const std::string& name,
                                                      const std::string& display_path, std::string* error,
                                                      int* error_number) {
  if (error_number) *error_number = 0;
  // O_EXCL: a new file (with O_CREAT it never follows a symlink, dangling or not); the name is
  // generated by the caller and holds no '/', so the file is in dir_fd itself.
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
    if (error) *error = "cannot create '" + display_path + "': not a plain file name";
    return nullptr;
  }
  const int fd = ::openat(dir_fd, name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, kCreatedFileMode);
  if (fd < 0) {
    const int e = errno;
    if (error_number) *error_number = e;
    if (error) *error = "cannot create " + display_path + ": " + open_error_text(e);
    return nullptr;
  }
  std::unique_ptr<LcmLogWriter> writer(new LcmLogWriter(fd, display_path));
  if (!writer->reopen_stream()) {
    const int e = errno;
    if (error_number) *error_number = e;
    if (error) *error = "cannot open a stream on " + display_path + ": " + std::strerror(e);
    return nullptr;
  }
  return writer;
}

std::unique_ptr<LcmLogWriter> LcmLogWriter::create_path(const std::string& path, std::string* error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, kCreatedFileMode);
  if (fd < 0) {
    if (error) *error = "cannot create " + path + ": " + open_error_text(errno);
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    if (error) *error = "cannot record to " + path + ": not a regular file";
    return nullptr;
  }
  std::unique_ptr<LcmLogWriter> writer(new LcmLogWriter(fd, path));
  if (!writer->reopen_stream()) {
    if (error) *error = "cannot open a stream on " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  return writer;
}

std::unique_ptr<LcmLogWriter> LcmLogWriter::create_locked(const std::string& path, bool overwrite, std::string* error) {
  const int flags = O_WRONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC | (overwrite ? 0 : O_EXCL);
  const int fd = ::open(path.c_str(), flags, kCreatedFileMode);
  if (fd < 0) {
    const int e = errno;
    struct stat lst {};
    if (e == EEXIST && ::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
      if (error) *error = "cannot create " + path + ": " + open_error_text(ELOOP);
    } else if (e == EEXIST) {
      if (error) *error = "cannot create " + path + ": the file already exists (refused: give --force to overwrite it)";
    } else if (error) {
      *error = "cannot create " + path + ": " + open_error_text(e);
    }
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    if (error) *error = "cannot record to " + path + ": not a regular file";
    return nullptr;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd);
    if (error) {
      *error = "cannot record to " + path + ": " +
               (e == EWOULDBLOCK ? std::string("it is being written by another process (locked)") : std::strerror(e));
    }
    return nullptr;
  }
  if (overwrite && ::ftruncate(fd, 0) != 0) {
    const int e = errno;
    ::close(fd);
    if (error) *error = "cannot truncate " + path + ": " + std::strerror(e);
    return nullptr;
  }
  std::unique_ptr<LcmLogWriter> writer(new LcmLogWriter(fd, path));
  if (!writer->reopen_stream()) {
    if (error) *error = "cannot open a stream on " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  return writer;
}

bool LcmLogWriter::reopen_stream() {
  // The stream writes through a duplicate of fd_ (same open file, same offset): closing the
  // stream after a failed write leaves fd_ to cut the torn tail with.
  const int dup_fd = ::fcntl(fd_, F_DUPFD_CLOEXEC, 0);
  if (dup_fd < 0) return false;
  stream_ = ::fdopen(dup_fd, "w");
  if (!stream_) {
    ::close(dup_fd);
    return false;
  }
  log_.f = stream_;
  log_.eventcount = events_;
  return true;
}

std::string LcmLogWriter::cut_torn_tail() {
  std::string problem;
  if (stream_) {
    std::fclose(stream_);  // may write more of the torn event; cut below
    stream_ = nullptr;
    log_.f = nullptr;
  }
  if (::ftruncate(fd_, static_cast<off_t>(good_bytes_)) != 0 ||
      ::lseek(fd_, static_cast<off_t>(good_bytes_), SEEK_SET) < 0) {
    problem = "; cannot cut the torn last event: " + std::string(std::strerror(errno)) +
              " (readers stop at the last complete event)";
  }
  reopen_stream();
  return problem;
}

bool LcmLogWriter::write(const std::string& channel, int64_t timestamp_utime, const void* data, size_t size,
                         std::string* error) {
  if (!stream_ && !reopen_stream()) {
    if (error) *error = "cannot write to " + path_ + ": " + std::strerror(errno);
    return false;
  }
  lcm_eventlog_event_t event{};
  event.eventnum = events_;
  event.timestamp = timestamp_utime;
  event.channellen = static_cast<int32_t>(channel.size());
  event.datalen = static_cast<int32_t>(size);
  event.channel = const_cast<char*>(channel.data());
  event.data = const_cast<void*>(data);
  errno = 0;
  bool ok = lcm_eventlog_write_event(&log_, &event) == 0;
  // One flush per event: what is in the kernel survives the process being killed.
  ok = ok && std::fflush(stream_) == 0;
  if (ok) {
    ++events_;
    good_bytes_ += kEventHeaderBytes + static_cast<int64_t>(channel.size()) + static_cast<int64_t>(size);
    return true;
  }
  const int e = errno;
  const std::string cut_problem = cut_torn_tail();
  if (error) *error = "cannot write to " + path_ + ": " + errno_text(e) + cut_problem;
  return false;
}

bool LcmLogWriter::close(std::string* error) {
  bool ok = true;
  int e = 0;
  auto fail = [&](int error_number) {
    if (ok) e = error_number;
    ok = false;
  };
  if (stream_) {
    if (std::fflush(stream_) != 0) fail(errno);
    if (std::fclose(stream_) != 0) fail(errno);
    stream_ = nullptr;
    log_.f = nullptr;
  }
  if (fd_ >= 0) {
    if (::fdatasync(fd_) != 0 && errno != EINVAL) fail(errno);  // EINVAL: a file that cannot sync
    if (::close(fd_) != 0) fail(errno);
    fd_ = -1;
  }
  if (!ok && error) *error = "cannot complete " + path_ + ": " + errno_text(e);
  return ok;
}

}  // namespace ropetrack::wire
