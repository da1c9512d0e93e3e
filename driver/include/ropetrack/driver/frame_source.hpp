#pragma once
// FrameSource: every camera and every recording. The tracker cannot tell them apart.
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>

#include "ropetrack/estimator/frame.hpp"

namespace ropetrack::driver {

/// Outcome of one FrameSource::read. Inside the frame loop sources report statuses, never throw.
enum class SourceStatus {
  kFrame,  ///< `frame` holds a new frame
  kEndOfStream,  ///< a recording ended (never returned by live sources)
  kTimeout,  ///< no frame within the source's timeout; try again (recoverable)
  kDeviceLost,  ///< the device went away; the source keeps trying to reopen it
  kReconnecting,  ///< still lost, a reopen attempt is in progress or backing off
};
const char* to_string(SourceStatus status);

/// What the daemon reports of its camera. Values equal the DEVICE_ constants of
/// ropetrack.tracker_status_t.
enum class DeviceState : int8_t {
  kStreaming = 0,
  kLost = 1,
  kReconnecting = 2,
  kEndOfStream = 3,
  kStarting = 4,
};
const char* to_string(DeviceState state);

/// Errors at the edges (opening a source). `kRecoverable`: worth retrying later (device busy or
/// not plugged in yet); `kFatal`: the URI, file or mode is wrong and retrying cannot help.
class SourceError : public std::runtime_error {
 public:
  enum class Kind { kRecoverable, kFatal };
  SourceError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// Something a source wants its user to know of, not an error: a file of a recording skipped (and
/// why), an image size change, a calibration value it ignores. `subject` names the file or stream
/// ("rgb/5.png"; may be empty), `what` says what happened; several events with the same `what`
/// can be counted together.
struct SourceEvent {
  std::string subject;
  std::string what;
  std::string text() const { return subject.empty() ? what : subject + ": " + what; }
};

/// Memory ran out: std::bad_alloc, OpenCV's cv::Exception with StsNoMem (cv::Mat allocates
/// through fastMalloc, which throws that, not bad_alloc), or a thread that cannot be started
/// (EAGAIN: std::system_error, or the std::runtime_error "pthread_create has failed: Resource
/// temporarily unavailable" of TBB's worker threads, which OpenCV's parallel loops start). The
/// daemon ends on these with its out-of-memory status instead of reporting them as a bad source
/// or config, or going on with a library that cannot recover.
inline bool is_out_of_memory(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e)) return true;
  if (const auto* cv_error = dynamic_cast<const cv::Exception*>(&e)) return cv_error->code == cv::Error::StsNoMem;
  if (const auto* sys = dynamic_cast<const std::system_error*>(&e))
    return sys->code() == std::errc::resource_unavailable_try_again;
  const std::string_view what = e.what();
  return what.find("pthread_create") != std::string_view::npos &&
         what.find("Resource temporarily unavailable") != std::string_view::npos;
}

/// A source that could not be opened for want of memory; thrown where the cause would otherwise
/// be lost (a plugin reports errors as text). A std::bad_alloc with the message kept.
class SourceOutOfMemory : public std::bad_alloc {
 public:
  explicit SourceOutOfMemory(std::string what) : what_(std::move(what)) {}
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  std::string what_;
};
/// How a plugin's error text says "out of memory" across the library boundary.
inline constexpr const char* kOutOfMemoryPrefix = "out of memory: ";

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Blocks until a frame is ready, the stream ends, or the source's timeout passes.
  virtual SourceStatus read(RgbdFrame& frame) = 0;
  /// True for cameras (frames are dropped when the consumer is slow); false for recordings.
  virtual bool is_live() const = 0;
  /// The URI the source was opened with, for logs and status messages.
  virtual std::string uri() const = 0;
  /// Asks a blocking read() to return soon (from another thread). Default: nothing to interrupt.
  virtual void interrupt() {}
  /// Recordings: how many frames the source holds in all (for progress and ETA), or -1 when it
  /// does not know (cameras; an lcmlog counts its frame events without decoding them).
  virtual int64_t length() const { return -1; }
  /// The events since the last call, oldest first (moved out). Default: none.
  virtual std::vector<SourceEvent> take_events() { return {}; }
};

}  // namespace ropetrack::driver
