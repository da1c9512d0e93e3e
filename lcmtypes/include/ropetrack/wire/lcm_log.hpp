#pragma once
// The LCM log format (lcm-logger's), read and written by every part of ropetrack: `lcmlog:`
// sources, `export`, `view`, `play --out-log`, `record` and the daemon's recording.
//
// LcmLogWriter: one LCM log file, written event by event through LCM's own event writer
// (lcm_eventlog_write_event, what lcm::LogFile::writeEvent wraps) on a file this class opened
// itself (never through a symlink in the last path component). Every event is flushed to the
// kernel as soon as it is written, so a SIGTERM or SIGKILL loses at most the event being written;
// LCM's log format is event-framed, and a torn tail event is cut off after a failed write, so the
// file always reads to its last complete event.
//
#include <cstdint>
#include <cstdio>
#include <istream>
#include <memory>
#include <string>
#include <vector>

#include <lcm/eventlog.h>

namespace ropetrack::wire {

/// One event of an LCM log file.
struct LcmLogEvent {
  int64_t eventnum = 0;
  int64_t timestamp = 0;  ///< µs, as lcm-logger wrote it
  std::string channel;
  std::vector<uint8_t> data;
};

/// Bounded reader of the LCM log format (lcm-logger's): per event the magic 0xEDA1DA01, the event
/// number and timestamp (int64), the channel and data lengths (int32, all big-endian), then the
/// channel name and the data. Every length is checked against the bytes left in the stream before
/// anything is allocated (liblcm 1.3's reader callocs whatever lengths a header says, up to 2 GiB
/// per event, and ends the log at the first corrupt header). A corrupt header (length out of
/// range) is counted and skipped: the reader resynchronises at the next magic, so one bad byte
/// does not lose the rest of a recording.
class LcmLogReader {
 public:
  static constexpr int32_t kMaxChannelLength = 999;  ///< as liblcm's own limit (< 1000)
  /// `in` must be seekable (a file or a string stream); `name` prefixes the error messages.
  LcmLogReader(std::istream& in, std::string name);
  /// True when the stream starts with an event's magic (a log, not some other file); reading
  /// then starts again from byte 0.
  bool starts_with_event();
  /// The next event, or false at the end of the stream (including a truncated last event).
  bool next(LcmLogEvent& event);
  /// Regions skipped: corrupt headers, bytes without an event, a truncated last event.
  int64_t corrupt_regions() const { return corrupt_; }
  /// The last fault, naming the stream and the byte offset; empty if none.
  const std::string& last_error() const { return last_error_; }
  int64_t size_bytes() const { return size_; }

 private:
  void fault(int64_t offset, const std::string& what);
  std::istream& in_;
  std::string name_;
  int64_t size_ = 0;
  int64_t corrupt_ = 0;
  bool resyncing_ = false;
  std::string last_error_;
};

/// The mode every file ropetrack creates is opened with (logs, tracks, recordings, frames): 0644
/// less the process's umask, so the user's umask decides, one rule for all. The service's
/// UMask=0077 (systemd/service-common.conf) keeps the daemon's recordings its own.
inline constexpr int kCreatedFileMode = 0644;

class LcmLogWriter {
 public:
  /// Creates `name` inside the open directory `dir_fd` (O_CREAT|O_EXCL|O_NOFOLLOW: a new regular
  /// file, never a symlink's target). `display_path` names it in messages. nullptr with `error`
  /// (errno text) on failure; `*error_number` (if given) gets the errno (EEXIST: pick another name).
  static std::unique_ptr<LcmLogWriter> create_in(int dir_fd, const std::string& name, const std::string& display_path,
                                                 std::string* error, int* error_number = nullptr);
  /// Creates or truncates `path` (O_NOFOLLOW: a symlink as the last component is refused).
  static std::unique_ptr<LcmLogWriter> create_path(const std::string& path, std::string* error);
  /// For a writer that streams into its final file (`ropetrack record`): creates `path` with
  /// O_CREAT|O_EXCL|O_NOFOLLOW (an existing file is refused unless `overwrite`, a symlink always)
  /// and holds an exclusive flock on it while open, so a second writer of the same file fails
  /// ("being written by another process") instead of both interleaving; with `overwrite` the file
  /// is truncated only once the lock is held.
  static std::unique_ptr<LcmLogWriter> create_locked(const std::string& path, bool overwrite, std::string* error);
  ~LcmLogWriter();
  LcmLogWriter(const LcmLogWriter&) = delete;
  LcmLogWriter& operator=(const LcmLogWriter&) = delete;

  /// Writes one event and flushes it to the kernel. On failure returns false with
  /// "cannot write to PATH: <errno text>" in `error`, and the file is cut back to its last
  /// complete event (so it stays readable, and a later write() may be retried).
  bool write(const std::string& channel, int64_t timestamp_utime, const void* data, size_t size, std::string* error);
  /// Flush, fdatasync + close, every step checked (idempotent). False with
  /// "cannot complete PATH: <errno text>" in `error` if data could not be committed.
  bool close(std::string* error);

  const std::string& path() const { return path_; }
  int64_t events() const { return events_; }
  /// Bytes of complete events in the file.
  int64_t bytes() const { return good_bytes_; }

 private:
  LcmLogWriter(int fd, std::string path);
  bool reopen_stream();
  /// Cuts the file back to its last complete event; what went wrong doing so, or empty.
  std::string cut_torn_tail();

  int fd_ = -1;  // owned; the FILE below writes through a dup of it
  std::string path_;
  FILE* stream_ = nullptr;
  lcm_eventlog_t log_{};  // LCM's writer state: the FILE* and the event counter
  int64_t events_ = 0;
  int64_t good_bytes_ = 0;
};

}  // namespace ropetrack::wire
