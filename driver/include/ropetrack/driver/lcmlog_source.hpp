#pragma once
// `lcmlog:PATH`: an LCM log holding ropetrack.rgbd_frame_t on ROPETRACK_FRAME (or the configured
// channel), as the daemon records it. Events on other channels are skipped; a malformed frame
// message is skipped and counted, never fatal.
#include <memory>
#include <string>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/pacer.hpp"
#include "ropetrack/driver/source_factory.hpp"

namespace lcm {
class LogFile;
}

namespace ropetrack {

class LcmLogSource : public FrameSource {
 public:
  /// Throws SourceError(kFatal) naming the path if the file cannot be opened as an LCM log.
  LcmLogSource(const std::string& path, const SourceOptions& options);
  ~LcmLogSource() override;
  SourceStatus read(RgbdFrame& frame) override;
  bool is_live() const override { return false; }
  std::string uri() const override { return "lcmlog:" + path_; }
  int64_t malformed_messages() const { return malformed_; }
  const std::string& last_error() const { return last_error_; }

 private:
  std::string path_;
  std::string channel_;
  std::unique_ptr<lcm::LogFile> log_;
  Pacer pacer_;
  int64_t malformed_ = 0;
  std::string last_error_;
};

}  // namespace ropetrack
