#pragma once
// OpenNI2 sources (docs/design.md, "Sources"): `openni` / `openni:URI-or-serial` (a live device) and
// `oni:PATH` (a recording, through OpenNI2's own file device: the same code path).
//
// Live: depth and colour video modes from SourceOptions (width x height @ fps), depth-to-colour
// registration and frame sync on where the device supports them (otherwise depth is registered to
// colour in software through the driver's depth-to-colour coordinate conversion, its calibration),
// mirroring off, device timestamps mapped to host time, depth in mm (0 = invalid), colour BGR.
// A lost device is reported once as kDeviceLost, then kReconnecting until the device is back
// (OpenNI's connect event, a USB hot-plug event, or a backoff poll: 100 ms doubling to 2 s).
//
// Files: playback speed -1 (manual: every frame, none dropped) or 1.0 with SourceOptions::realtime;
// repeat off; end of file gives kEndOfStream; utime = file timestamp minus the file's first one.
//
// Intrinsics: OpenNI2 exposes no calibration, so fx = w / (2 tan(hfov / 2)), fy likewise from the
// vertical FOV, principal point at the image centre ((w - 1) / 2, (h - 1) / 2), no distortion;
// SourceOptions::camera_info_path replaces them with a ROS camera_info YAML of the colour stream's
// size (a different size is kFatal, naming the file and both sizes).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ropetrack/driver/device_clock.hpp"
#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/source_factory.hpp"

namespace ropetrack::driver {

/// Counters of a live or file OpenNI source.
struct OpenNiStats {
  int64_t frames = 0;  ///< matched frames delivered
  int64_t dropped = 0;  ///< device frames skipped (gaps in the device frame index, replaced unmatched frames)
  int64_t reconnects = 0;  ///< successful reopens after a loss
  int64_t lost_events = 0;  ///< times the device was reported lost
  bool hardware_registration = false;  ///< the device registers depth to colour itself
  bool frame_sync = false;  ///< the device's depth/colour frame sync is on
};

class OpenNiSource : public FrameSource {
 public:
  /// `device`: "" for the first device, an OpenNI URI, or a serial number. Throws SourceError:
  /// kRecoverable when no (matching) device is attached or it cannot be opened now, kFatal when the
  /// requested video mode is not offered. Messages name the device and the mode.
  static std::unique_ptr<OpenNiSource> open_live(const std::string& device, const SourceOptions& options);
  /// Throws SourceError(kFatal) naming the path for a missing, truncated or non-ONI file.
  static std::unique_ptr<OpenNiSource> open_file(const std::string& path, const SourceOptions& options);

  ~OpenNiSource() override;
  SourceStatus read(RgbdFrame& frame) override;
  bool is_live() const override;
  std::string uri() const override;
  void interrupt() override;
  /// Files: the matched depth and colour frames it holds (the smaller count); live: -1.
  int64_t length() const override;

  OpenNiStats stats() const;
  /// The OpenNI URI of the device in use (for files: the path).
  std::string device_uri() const;

  struct Impl;

 private:
  explicit OpenNiSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// A device OpenNI2 enumerates now.
struct OpenNiDeviceInfo {
  std::string uri;
  std::string vendor;
  std::string name;
  uint16_t usb_vendor_id = 0;
  uint16_t usb_product_id = 0;
};
/// Devices of all loaded OpenNI2 drivers. Throws std::runtime_error if OpenNI2 cannot initialise.
std::vector<OpenNiDeviceInfo> list_openni_devices();
/// The folder of the libOpenNI2 in use (its drivers are in OpenNI2/Drivers below it), e.g.
/// /usr/lib/x86_64-linux-gnu.
std::string openni2_library_dir();

}  // namespace ropetrack::driver
