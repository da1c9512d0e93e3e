#include "ropetrack/service/recorder.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "ropetrack/service/logging.hpp"

namespace ropetrack::service {
namespace {

using Clock = std::chrono::steady_clock;

int64_t wall_utime() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::string megabytes(int64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MB", static_cast<double>(bytes) / (1 << 20));
  return text;
}

// LCM's event framing (eventlog.c): magic, event number, timestamp, channel length, data length.
constexpr int64_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Recorder

std::string Recorder::file_name(int64_t utime) {
  const time_t seconds = static_cast<time_t>(utime / 1000000);
  tm utc{};
  gmtime_r(&seconds, &utc);
  char stamp[48];
  const size_t n = std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%S", &utc);
  std::snprintf(stamp + n, sizeof stamp - n, ".%06dZ", static_cast<int>(utime % 1000000));
  // Appends only: GCC 12 warns (-Wrestrict, falsely) on chains of string + here.
  std::string name = "ropetrack-";
  name.append(stamp);
  name.append(".lcmlog");
  return name;
}

Recorder::Recorder(Options options) : options_(std::move(options)) {
  const std::string what = "daemon.record_dir = '" + options_.dir + "': ";
  if (options_.dir.empty() || options_.dir.front() != '/') {
    throw RecordDirError(what + "must be an absolute path of an existing directory");
  }
  dir_fd_ = ::open(options_.dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd_ < 0) {
    const int e = errno;
    throw RecordDirError(what + (e == ENOTDIR ? std::string("not a directory") : std::strerror(e)));
  }
  if (::faccessat(dir_fd_, ".", W_OK | X_OK, AT_EACCESS) != 0) {
    const int e = errno;
    ::close(dir_fd_);
    dir_fd_ = -1;
    throw RecordDirError(what + "not writable (" + std::strerror(e) +
                         "; under systemd give the unit ReadWritePaths= or StateDirectory= for it)");
  }
  if (options_.dir.size() > 1 && options_.dir.back() == '/') options_.dir.pop_back();
  thread_ = std::thread([this] { run_or_exit_on_oom("the recording thread", [this] { run(); }); });
}

Recorder::~Recorder() {
  stop(std::chrono::milliseconds(0));
  if (dir_fd_ >= 0) ::close(dir_fd_);
}

void Recorder::enqueue(const std::string& channel, int64_t timestamp_utime, std::vector<uint8_t> data) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    if (queued_bytes_ + data.size() > options_.queue_bytes && !queue_.empty()) {
      ++counters_.events_dropped;
      return;
    }
    queued_bytes_ += data.size();
    queue_.push_back({channel, timestamp_utime, std::move(data)});
  }
  wake_.notify_one();
}

void Recorder::stop(std::chrono::milliseconds drain_timeout) {
  {
    std::lock_guard lock(mutex_);
    if (!stopping_) {
      stopping_ = true;
      drain_deadline_ = Clock::now() + drain_timeout;
    }
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

Recorder::Counters Recorder::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

bool Recorder::open_new_file(std::string* error) {
  // Names are times to the microsecond, so they sort in recording order; a name taken (another
  // daemon writing to the same folder) is retried with the clock read again.
  int64_t previous = 0;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    int64_t now = wall_utime();
    if (now <= previous) now = previous + 1;
    previous = now;
    const std::string name = file_name(now);
    int error_number = 0;
    writer_ = wire::LcmLogWriter::create_in(dir_fd_, name, options_.dir + "/" + name, error, &error_number);
    if (writer_) {
      {
        std::lock_guard lock(mutex_);
        ++counters_.files;
        counters_.current_file = writer_->path();
      }
      log_info("recording to " + writer_->path());
      return true;
    }
    if (error_number != EEXIST) return false;
  }
  return false;
}

void Recorder::fail(const std::string& error, Clock::time_point now) {
  bool first;
  {
    std::lock_guard lock(mutex_);
    ++counters_.write_errors;
    first = !counters_.failing;
    counters_.failing = true;
    counters_.last_error = error;
  }
  retry_delay_ = retry_delay_.count() == 0 ? options_.first_retry : std::min(2 * retry_delay_, options_.max_retry);
  retry_at_ = now + retry_delay_;
  const std::string retry = "retrying in " + std::to_string(retry_delay_.count()) + " ms";
  if (first) {
    log_error("recording: " + error + "; events are dropped (tracking and publishing go on), " + retry);
  } else {
    log_debug("recording: " + error + "; " + retry);
  }
}

bool Recorder::write_event(const Event& event, Clock::time_point now) {
  auto drop = [&] {
    std::lock_guard lock(mutex_);
    ++counters_.events_dropped;
    return false;
  };
  bool failing;
  {
    std::lock_guard lock(mutex_);
    failing = counters_.failing;
  }
  if (failing && now < retry_at_) return drop();
  std::string error;
  if (!writer_ && !open_new_file(&error)) {
    fail(error, now);
    return drop();
  }
  const int64_t size = kEventHeaderBytes + static_cast<int64_t>(event.channel.size() + event.data.size());
  if (writer_->bytes() > 0 && writer_->bytes() + size > options_.max_file_bytes) {
    const std::string finished = writer_->path();
    const int64_t events = writer_->events(), bytes = writer_->bytes();
    if (!writer_->close(&error)) log_warning("recording: " + error);
    writer_.reset();
    if (!open_new_file(&error)) {
      fail(error, now);
      return drop();
    }
    log_info("recording: " + finished + " complete (" + std::to_string(events) + " events, " + megabytes(bytes) +
             "), continued in " + writer_->path());
  }
  if (!writer_->write(event.channel, event.utime, event.data.data(), event.data.size(), &error)) {
    fail(error, now);
    return drop();
  }
  std::lock_guard lock(mutex_);
  if (counters_.failing) {
    counters_.failing = false;
    log_info("recording: writing to " + writer_->path() + " again after " + std::to_string(counters_.write_errors) +
             " write errors so far (" + std::to_string(counters_.events_dropped) + " events dropped)");
  }
  retry_delay_ = std::chrono::milliseconds(0);
  ++counters_.events_written;
  counters_.bytes_written += size;
  return true;
}

void Recorder::run() {
  pthread_setname_np(pthread_self(), "rt-record");
  {
    std::string error;
    if (!open_new_file(&error)) fail(error, Clock::now());
  }
  for (;;) {
    Event event;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) break;  // stopping, everything written
      if (stopping_ && Clock::now() >= drain_deadline_) {
        counters_.events_dropped += static_cast<int64_t>(queue_.size());
        queue_.clear();
        queued_bytes_ = 0;
        break;
      }
      event = std::move(queue_.front());
      queue_.pop_front();
      queued_bytes_ -= event.data.size();
    }
    write_event(event, Clock::now());
  }
  if (writer_) {
    std::string error;
    if (!writer_->close(&error)) log_warning("recording: " + error);
    writer_.reset();
  }
}

}  // namespace ropetrack::service
