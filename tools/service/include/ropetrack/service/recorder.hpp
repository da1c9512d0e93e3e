#pragma once
// Recording LCM logs that survive the process being stopped or killed at any moment, and a disk
// that fills up.
//
// Recorder: ropetrackd's recording (config `daemon.record_dir`): a thread that writes the events
// handed to it (never blocking the caller: a bounded queue that drops and counts) to
// `<dir>/ropetrack-<UTC time to the µs>.lcmlog` (names sort in time order), rotating at a maximum size. A write error
// (ENOSPC, EIO, ...) is logged once with the file and the errno text, counted, and retried with a back-off (1 s
// doubling to 30 s) on the same file, whose torn tail was cut; events meanwhile are dropped and counted.
#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ropetrack/wire/lcm_log.hpp"

namespace ropetrack::service {

/// A recording directory that cannot be used: a config error (ropetrackd exits 78).
class RecordDirError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Recorder {
 public:
  struct Options {
    std::string dir;  ///< absolute path of an existing directory
    int64_t max_file_bytes = 1024LL << 20;  ///< rotate before a file would exceed this
    size_t queue_bytes = 64u << 20;  ///< events waiting for the disk; more are dropped
    std::chrono::milliseconds first_retry{1000};
    std::chrono::milliseconds max_retry{30000};
  };
  struct Counters {
    int64_t events_written = 0;
    int64_t bytes_written = 0;
    int64_t events_dropped = 0;  ///< queue full, recording failed, or left at stop
    int64_t write_errors = 0;  ///< failed file creations and writes
    int64_t files = 0;  ///< files created
    bool failing = false;  ///< the last write failed; retrying
    std::string current_file;
    std::string last_error;
  };

  /// Opens `options.dir` (and holds it open, so writes go to the directory validated here even
  /// if its path is later replaced). Throws RecordDirError naming daemon.record_dir and the path
  /// if it is not an absolute path of an existing, writable directory. Starts the writer thread,
  /// which creates the first file.
  explicit Recorder(Options options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Queues one encoded message. Never blocks; a full queue drops it (counted).
  void enqueue(const std::string& channel, int64_t timestamp_utime, std::vector<uint8_t> data);
  /// Writes what is queued (for at most `drain_timeout`; the rest is dropped and counted),
  /// closes the file and stops the thread. Idempotent.
  void stop(std::chrono::milliseconds drain_timeout = std::chrono::milliseconds(500));
  Counters counters() const;

  /// "ropetrack-20261214T200312.123456Z.lcmlog" for the UTC time `utime` (µs): names sort in
  /// time order.
  static std::string file_name(int64_t utime);

 private:
  struct Event {
    std::string channel;
    int64_t utime;
    std::vector<uint8_t> data;
  };
  void run();
  bool write_event(const Event& event, std::chrono::steady_clock::time_point now);
  bool open_new_file(std::string* error);
  void fail(const std::string& error, std::chrono::steady_clock::time_point now);

  Options options_;
  int dir_fd_ = -1;
  std::unique_ptr<wire::LcmLogWriter> writer_;  // writer thread only
  std::chrono::steady_clock::time_point retry_at_{};
  std::chrono::milliseconds retry_delay_{0};

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Event> queue_;
  size_t queued_bytes_ = 0;
  bool stopping_ = false;
  std::chrono::steady_clock::time_point drain_deadline_;
  Counters counters_;
  std::thread thread_;
};

}  // namespace ropetrack::service
