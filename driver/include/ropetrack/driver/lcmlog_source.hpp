#pragma once
// `lcmlog:PATH`: an LCM log holding ropetrack.rgbd_frame_t on ROPETRACK_FRAME (or the configured
// channel), as the daemon records it. Events on other channels are skipped; a malformed frame
// message is skipped and counted, never fatal.
#include <cstdint>
#include <fstream>
#include <iosfwd>
#include <string>
#include <vector>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/pacer.hpp"
#include "ropetrack/driver/source_factory.hpp"

namespace ropetrack {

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

class LcmLogSource : public FrameSource {
 public:
  /// Throws SourceError(kFatal) naming the path if the file cannot be opened, is empty or does not
  /// start with an LCM event header.
  LcmLogSource(const std::string& path, const SourceOptions& options);
  ~LcmLogSource() override;
  SourceStatus read(RgbdFrame& frame) override;
  bool is_live() const override { return false; }
  std::string uri() const override { return "lcmlog:" + path_; }
  /// Frame messages that did not decode plus corrupt regions of the log.
  int64_t malformed_messages() const { return malformed_ + reader_.corrupt_regions(); }
  const std::string& last_error() const { return last_error_.empty() ? reader_.last_error() : last_error_; }

 private:
  std::string path_;
  std::string channel_;
  std::ifstream file_;
  LcmLogReader reader_;
  LcmLogEvent event_;
  Pacer pacer_;
  int64_t malformed_ = 0;
  std::string last_error_;
};

}  // namespace ropetrack
