#pragma once
// fakenect dump folders: what libfreenect's fakenect (Debian: /usr/lib/x86_64-linux-gnu/fakenect/
// libfreenect.so, loaded instead of libfreenect through LD_LIBRARY_PATH) replays from $FAKENECT_PATH.
//
// Layout, as fakenect-record writes it and fakenect reads it:
//   INDEX.txt         one file name per line, '\n'-terminated, in replay order
//   r-TIME-TS.ppm     colour: the line "P6 640 480 255\n", then 640*480*3 bytes RGB
//   d-TIME-TS.pgm     depth: the line "P5 640 480 65535\n", then 640*480 uint16 raw 11-bit disparity
//                     (FREENECT_DEPTH_11BIT) in host byte order (little-endian here, unlike a
//                     standard 16-bit PGM), 2047 = no measurement
//   a-TIME-TS.dump    accelerometer state (freenect_raw_tilt_state); optional
// TIME is the host time of the frame in seconds (printf "%f"): fakenect sleeps between lines to
// reproduce its differences. TS is the camera timestamp (uint32, printf "%u"), passed to the
// callbacks. ropetrack writes TS as the frame time in ticks of the Kinect's 60 MHz clock.
// ropetrack's dumps also hold camera_info.yaml (ROS camera_info YAML of the colour grid; fakenect
// ignores files INDEX.txt does not name) and store depth already registered to the colour grid.
//
// fakenect does not check a dump: a missing or unset FAKENECT_PATH, a missing INDEX.txt or file
// makes it call exit(1), and a truncated image is read past its end. check_fakenect_dump validates a
// folder the way fakenect will read it, so that the `freenect` source can refuse it with a message.
#include <cstdint>
#include <memory>
#include <string>

#include "ropetrack/estimator/frame.hpp"

namespace ropetrack::driver {

inline constexpr int64_t kKinectTicksPerSecond = 60'000'000;  ///< the Kinect v1 frame clock

struct FakenectDumpInfo {
  int depth_frames = 0;
  int color_frames = 0;
  int accel_records = 0;
  bool has_camera_info = false;  ///< camera_info.yaml beside INDEX.txt
  /// The longest pause between two records (s) and the INDEX.txt line after it: fakenect replays
  /// in real time and sleeps that long there (a recording paused, or a source that stalled).
  double longest_gap = 0;
  int longest_gap_line = 0;
};

/// A pause in a dump longer than this (s) is reported when the dump is opened.
inline constexpr double kFakenectGapWarning = 2.0;

/// Reads `dir`/INDEX.txt and checks every line as fakenect will use it: a non-empty line (an empty
/// one ends fakenect's replay), a name "r-TIME-TS…", "d-TIME-TS…" or "a-TIME-TS…", a readable file
/// in `dir`, a one-line P6/P5 640x480 header followed by exactly 921600 / 614400 bytes, and at
/// least one depth and one colour frame. INDEX.txt and every file it names must be regular files
/// (a FIFO would block, /dev/zero never end) and INDEX.txt at most kMaxTumTextBytes, as for
/// `tum:`. Throws std::runtime_error naming the folder, the INDEX.txt line and the fault.
FakenectDumpInfo check_fakenect_dump(const std::string& dir);

/// Writes frames as a fakenect dump: colour as PPM, depth converted from mm to raw disparity with
/// the inverse of the default model (kinect_depth_model.hpp), INDEX.txt, and camera_info.yaml with
/// the first frame's intrinsics. Every file is flushed and checked when written; INDEX.txt lists
/// only complete files, so a stopped recording is a valid dump of its frames so far.
class FakenectDumpWriter {
 public:
  /// Creates `dir` if needed. Throws std::runtime_error naming the path if it cannot, or if it
  /// already holds an INDEX.txt (never overwrites a dump, as fakenect-record).
  explicit FakenectDumpWriter(const std::string& dir);
  ~FakenectDumpWriter();
  FakenectDumpWriter(const FakenectDumpWriter&) = delete;
  FakenectDumpWriter& operator=(const FakenectDumpWriter&) = delete;

  /// Needs a 640x480 frame (CV_8UC3 BGR, CV_16UC1 mm). Throws std::runtime_error naming the file
  /// on a wrong frame or a write error.
  void write(const RgbdFrame& frame);
  int frames() const;
  const std::string& dir() const;
  /// Closes INDEX.txt (also done by the destructor, which cannot report errors).
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ropetrack::driver
