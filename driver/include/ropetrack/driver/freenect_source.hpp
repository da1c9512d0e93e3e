#pragma once
// `freenect` / `freenect:INDEX-or-SERIAL`: a Kinect v1 (045e:02ae, Kinect for Windows 045e:02bf)
// read directly through libfreenect (Debian's libfreenect0.5), not through OpenNI2.
//
// Streams: FREENECT_VIDEO_RGB and FREENECT_DEPTH_11BIT, 640x480 at 30 Hz (the only mode offered:
// SourceOptions must ask for 640x480 at 30 Hz, else SourceError kFatal). Only the camera
// sub-device is claimed: tilt motor and LED are left alone. libfreenect's event loop
// (freenect_process_events_timeout) runs on its own thread ("rt-freenect"); its callbacks only copy
// the images, read() converts them.
//
// Pairing: colour and depth frames are paired by camera timestamp, each with the other stream's
// frame nearest to it within half a frame period (both streams run at the same rate, so at most
// one frame of the other stream is that near); a frame left without a partner is counted
// (FreenectStats::unpaired_depth / unpaired_color). The frame period in camera ticks is the median
// of the recent depth timestamp steps (the Kinect's clock is nominally 60 MHz; the 32-bit counter
// is unwrapped). frame.sequence counts depth frames from the first one by camera time (going on
// after a reconnect), so a frame lost on USB leaves a gap; frame.utime is camera time mapped to host time
// (DeviceClockMapper).
//
// Depth: raw disparity -> mm (uint16, 0 = invalid, raw 2047 = invalid) with the device's
// registration data (freenect_copy_registration: its raw -> mm table and depth -> colour tables),
// registered to the colour grid. Where the loaded libfreenect has no registration data (fakenect),
// the default model of kinect_depth_model.hpp: z = 1 / (-0.0030711016 d + 3.3309495161) m, identity
// registration (its error is stated there).
//
// Intrinsics (colour grid): SourceOptions::camera_info_path (ROS camera_info YAML, the tum:
// camera.yaml reader) if set; else, on fakenect, the dump's camera_info.yaml if present; else from
// the device registration: f = reference_distance / (2 reference_pixel_size) px (the scale
// freenect_camera_to_world uses), principal point (320, 240); else the nominal Kinect v1 colour
// camera fx = fy = 525 px, (319.5, 239.5). No distortion unless the YAML gives it.
//
// Errors: no device attached (or USB unusable) = SourceError kRecoverable "no freenect device";
// the device cannot be opened (busy, permissions) = kRecoverable; a wrong mode, an unreadable
// camera_info YAML = kFatal. While streaming, an unplug or any event-loop failure is kDeviceLost
// once, then kReconnecting until the device is back (a libusb hot-plug event from UsbWatcher, or a
// backoff poll 100 ms doubling to 2 s), as OpenNiSource.
//
// fakenect (libfreenect's replay library, loaded instead of libfreenect by LD_LIBRARY_PATH, which
// replays $FAKENECT_PATH): recognised by its missing registration API. The dump is validated
// before fakenect sees it (check_fakenect_dump; fakenect itself exits the process on a missing
// file and reads a truncated one past its end): an unset FAKENECT_PATH or a bad dump = kFatal
// naming the folder and the fault. fakenect is a recording: is_live() is false, every frame is
// delivered (its callbacks wait for read() instead of dropping), and the end of the dump is
// kEndOfStream. fakenect keeps its position in process-wide state, so a process can replay its
// dump once: a second open is kFatal.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/source_factory.hpp"

namespace ropetrack::driver {

struct FreenectStats {
  int64_t frames = 0;  ///< colour+depth pairs delivered
  int64_t unpaired_depth = 0;  ///< depth frames with no colour frame within half a period
  int64_t unpaired_color = 0;  ///< colour frames with no depth frame within half a period
  int64_t dropped = 0;  ///< pairs replaced by a newer one before read() took them
  int64_t sequence_gaps = 0;  ///< depth frames missing by camera time (lost on USB)
  int64_t reconnects = 0;  ///< successful reopens after a loss
  int64_t lost_events = 0;  ///< times the device was reported lost
  bool fakenect = false;  ///< the libfreenect in use is fakenect
  bool device_registration = false;  ///< depth model and registration from the device
  std::string library;  ///< file of the libfreenect in use
  std::string depth_model;  ///< KinectDepthModel::description()
};

class FreenectSource : public FrameSource {
 public:
  /// `device`: "" for the first Kinect, a decimal index, or a camera serial number. Throws
  /// SourceError as described above, the message naming the URI.
  static std::unique_ptr<FreenectSource> open(const std::string& device, const SourceOptions& options);

  ~FreenectSource() override;
  SourceStatus read(RgbdFrame& frame) override;
  bool is_live() const override;
  std::string uri() const override;
  void interrupt() override;
  /// A long pause in a fakenect dump (reported once, at open).
  std::vector<SourceEvent> take_events() override;

  FreenectStats stats() const;
  const CameraIntrinsics& intrinsics() const;

  struct Impl;

 private:
  explicit FreenectSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The libfreenect loaded in this process: its file, and whether it is fakenect.
struct FreenectLibrary {
  std::string path;
  bool fakenect = false;
};
FreenectLibrary loaded_freenect_library();

/// Kinect v1 cameras libfreenect sees now (index, serial). Throws std::runtime_error if libfreenect
/// cannot initialise (no USB here). Empty under fakenect (it enumerates nothing real).
struct FreenectDeviceInfo {
  int index = 0;
  std::string serial;
};
std::vector<FreenectDeviceInfo> list_freenect_devices();

}  // namespace ropetrack::driver
