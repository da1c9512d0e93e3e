// `ropetrack record --source openni[:URI-or-serial] --out FILE.oni|FILE.lcmlog`: records a live
// camera to an OpenNI2 recording (openni::Recorder) or to an LCM log of ropetrack.rgbd_frame_t;
// `--format fakenect --out DIR` writes a fakenect dump folder (any 640x480 source, e.g. freenect).
// Stops after --frames N, --duration S, or at SIGINT/SIGTERM/SIGHUP (the file is finalised either
// way; an interrupt says how many frames were written and exits 128 + the signal). An existing
// --out is refused unless --force; the .lcmlog is locked (flock) while it is written.
// .lcmlog: each frame is flushed to the kernel as it is written (wire::LcmLogWriter), so a signal, even
// SIGKILL, loses at most the frame being written and the file reads to its last complete frame; a
// write error (disk full) stops the recording with the file's name and the errno text, the file
// cut back to its last complete frame.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ropetrack/driver/fakenect_dump.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/wire/lcm_log.hpp"
#include "ropetrack/driver/backends.hpp"
#if ROPETRACK_WITH_OPENNI2
#include "ropetrack/driver/openni_recorder.hpp"
#endif
#include "ropetrack/driver/source_factory.hpp"
#include "cli_checks.hpp"
#include "command.hpp"
#include "ropetrack/offline/output_files.hpp"
#include "ropetrack/service/recorder.hpp"

namespace ropetrack::commands {
using ropetrack::driver::FakenectDumpWriter;
using ropetrack::driver::FrameSource;
using ropetrack::driver::missing_backend;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;
using ropetrack::driver::SourceUri;
#if ROPETRACK_WITH_OPENNI2
using ropetrack::driver::OniFileInfo;
using ropetrack::driver::OniRecordOptions;
using ropetrack::driver::record_oni;
#endif
using ropetrack::offline::check_outputs;
using ropetrack::offline::interrupt_signal;
using ropetrack::offline::InterruptHandlers;
using ropetrack::offline::signal_name;
using ropetrack::offline::source_inputs;

namespace {

// SIGINT / SIGTERM / SIGHUP set a flag (output_files.hpp) polled once per frame.
bool stop_requested() { return interrupt_signal() != 0; }

struct RecordArgs {
  std::string source = "openni";
  std::string out;
  int64_t frames = 0;
  double duration_s = 0;
  int width = 640, height = 480, fps = 30;
  std::string channel = "ROPETRACK_FRAME";
  bool lossy_color = false;
  std::string compression = "none";  ///< .lcmlog: none, lossless or jpeg (wire::FrameCompression)
  int jpeg_quality = 90;  ///< .lcmlog with --compression jpeg
  bool realtime = false;
  bool force = false;  ///< overwrite an existing --out
  std::string format;  ///< "": from --out's extension
  std::string camera_info;  ///< openni, freenect: camera_info YAML (SourceOptions::camera_info_path)
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

SourceOptions source_options(const RecordArgs& args) {
  SourceOptions options;
  options.width = args.width;
  options.height = args.height;
  options.fps = args.fps;
  options.lcm_channel = args.channel;
  options.realtime = args.realtime;
  options.camera_info_path = args.camera_info;
  return options;
}

/// Reads `source` until --frames / --duration / a signal / its end, handing each frame to `write`
/// (false + error: stop). Returns the frames written and the last utime.
struct RecordCount {
  int64_t written = 0;
  int64_t last_utime = 0;
  bool write_failed = false;
};
RecordCount record_frames(const RecordArgs& args, FrameSource& source,
                          const std::function<bool(const RgbdFrame&, std::string*)>& write) {
  const auto start = std::chrono::steady_clock::now();
  RecordCount count;
  std::string error;
  while (!stop_requested()) {
    if (args.frames > 0 && count.written >= args.frames) break;
    if (args.duration_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= args.duration_s)
      break;
    RgbdFrame frame;
    const SourceStatus status = source.read(frame);
    if (status == SourceStatus::kEndOfStream) break;
    if (status != SourceStatus::kFrame) {
      std::cerr << "ropetrack record: " << source.uri() << ": " << to_string(status) << "\n";
      continue;
    }
    if (!write(frame, &error)) {
      std::cerr << "ropetrack record: " << error << "; stopped (the output holds the " << count.written
                << " frames before)\n";
      count.write_failed = true;
      break;
    }
    ++count.written;
    count.last_utime = frame.utime;
  }
  return count;
}

/// After an interrupt: says so and how much was kept; 128 + the signal unless the run had failed.
int interrupted_status(int status_code, int64_t written, const std::string& out) {
  const int sig = interrupt_signal();
  if (!sig) return status_code;
  std::cerr << "ropetrack record: interrupted (" << signal_name(sig) << "): " << written << " frames written to " << out
            << (status_code == 0 ? " (complete up to the last frame)" : "") << "\n";
  return status_code == 0 ? 128 + sig : status_code;
}

int record_lcmlog(const RecordArgs& args) {
  auto source = open_source(args.source, source_options(args));
  std::string error;
  // Streams into its final file: created O_EXCL (an existing file only with --force) and locked,
  // so two recordings of the same file cannot both run.
  auto log = wire::LcmLogWriter::create_locked(args.out, args.force, &error);
  if (!log) throw std::runtime_error(error);
  std::cerr << "ropetrack record: recording " << source->uri() << " to " << args.out << "\n";
  std::vector<uint8_t> buffer;
  wire::FrameEncoding encoding;
  wire::parse_frame_compression(args.compression, encoding.compression);  // checked by CLI11
  encoding.jpeg_quality = args.jpeg_quality;
  int64_t bytes = 0;
  const RecordCount count = record_frames(args, *source, [&](const RgbdFrame& frame, std::string* err) {
    const rgbd_frame_t msg = wire::to_lcm(frame, encoding);
    buffer.resize(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
    bytes += static_cast<int64_t>(buffer.size());
    if (!log->write(args.channel, frame.utime, buffer.data(), buffer.size(), err)) return false;
    // The robot's grippers at the frame's time (a tum: folder's grippers.txt), beside it.
    if (frame.grippers.empty()) return true;
    const gripper_state_t grippers = wire::to_lcm(frame.utime, "camera_optical", frame.grippers);
    buffer.resize(static_cast<size_t>(grippers.getEncodedSize()));
    grippers.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
    return log->write(wire::grippers_channel_for(args.channel), frame.utime, buffer.data(), buffer.size(), err);
  });
  int status_code = count.write_failed ? 1 : 0;
  if (!log->close(&error)) {
    std::cerr << "ropetrack record: " << error << "\n";
    status_code = 1;
  }
  char size[96];
  std::snprintf(size, sizeof size, "%.0f KB a frame, %s",
                count.written > 0 ? static_cast<double>(bytes) / 1024.0 / static_cast<double>(count.written) : 0.0,
                args.compression.c_str());
  std::cout << "recorded " << count.written << " frames to " << args.out << " (channel " << args.channel
            << ", last utime " << count.last_utime << ", " << size << ")" << std::endl;
  return interrupted_status(status_code, count.written, args.out);
}

/// --format fakenect: a dump folder libfreenect's fakenect replays (fakenect_dump.hpp): colour
/// PPMs, depth as raw 11-bit disparity through the inverse of the default Kinect depth model.
int record_fakenect_dump(const RecordArgs& args) {
  auto source = open_source(args.source, source_options(args));
  FakenectDumpWriter dump(args.out);
  std::cerr << "ropetrack record: recording " << source->uri() << " to the fakenect dump " << args.out << "\n";
  const RecordCount count = record_frames(args, *source, [&](const RgbdFrame& frame, std::string* err) {
    try {
      dump.write(frame);
      return true;
    } catch (const std::exception& e) {
      *err = e.what();
      return false;
    }
  });
  dump.close();
  std::cout << "recorded " << count.written << " frames to the fakenect dump " << args.out
            << " (replay: LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect FAKENECT_PATH=" << args.out
            << " ... --source freenect)" << std::endl;
  return interrupted_status(count.write_failed ? 1 : 0, count.written, args.out);
}

int record_oni_file(const RecordArgs& args) {
#if !ROPETRACK_WITH_OPENNI2
  throw std::runtime_error("--out " + args.out + ": a .oni recording needs OpenNI2, and " + missing_backend("oni"));
#else
  const SourceUri uri = SourceUri::parse(args.source);
  if (!uri.is_live_camera())
    throw std::runtime_error("--out *.oni records a live OpenNI2 device: --source openni[:URI-or-serial], not '" +
                             args.source + "'");
  if (!args.camera_info.empty()) {
    throw std::runtime_error("--camera-info " + args.camera_info +
                             ": a .oni recording holds no calibration (give it to "
                             "`ropetrack play --source oni:" +
                             args.out +
                             " --camera-info` or daemon.camera_info when replaying, "
                             "or record to .lcmlog, whose frames carry it)");
  }
  const std::string& device = uri.rest;
  OniRecordOptions options;
  options.width = args.width;
  options.height = args.height;
  options.fps = args.fps;
  options.max_frames = args.frames;
  options.max_duration = args.duration_s;
  options.lossy_color = args.lossy_color;
  if (!args.force && std::filesystem::exists(std::filesystem::symlink_status(args.out))) {
    throw std::runtime_error("cannot create " + args.out +
                             ": the file already exists (refused: give --force to overwrite it)");
  }
  const OniFileInfo info = record_oni(device, args.out, options, stop_requested);
  std::cout << "recorded " << info.depth_frames << " depth and " << info.color_frames << " colour frames ("
            << info.width << "x" << info.height << ") to " << args.out << "\n";
  return interrupted_status(0, info.depth_frames, args.out);
#endif
}

int run_record(const RecordArgs& args) {
  check_outputs(source_inputs(args.source), {{args.out, "--out"}});
  const InterruptHandlers handlers;
  if (args.format == "fakenect") return record_fakenect_dump(args);
  if (args.format == "lcmlog") return record_lcmlog(args);
  if (args.format == "oni") return record_oni_file(args);
  if (!args.format.empty())
    throw std::runtime_error("--format '" + args.format + "': expected lcmlog, oni or fakenect");
  if (ends_with(args.out, ".oni")) return record_oni_file(args);
  if (ends_with(args.out, ".lcmlog") || ends_with(args.out, ".lcm")) return record_lcmlog(args);
  throw std::runtime_error("--out '" + args.out +
                           "': expected a FILE.oni or FILE.lcmlog (or --format fakenect with a folder)");
}

const CommandRegistration registration{
    "record", "record a live camera to .oni (OpenNI2), .lcmlog (rgbd_frame_t) or a fakenect dump folder",
    [](CLI::App& sub) {
      auto args = std::make_shared<RecordArgs>();
      sub.add_option(
          "--source", args->source,
          "camera: openni[:URI-or-serial] or freenect[:INDEX-or-SERIAL] (lcmlog and fakenect output: any source)");
      sub.add_option("--out", args->out, "output FILE.oni, FILE.lcmlog, or a folder for --format fakenect")->required();
      sub.add_option("--format", args->format,
                     "lcmlog, oni or fakenect (a fakenect dump folder); default: from --out's extension")
          ->check(CLI::IsMember({"lcmlog", "oni", "fakenect"}));
      sub.add_option("--camera-info", args->camera_info,
                     "openni, oni:, freenect: ROS camera_info YAML of the colour stream, carried by the frames of a "
                     ".lcmlog (a .oni holds none: give it to play)");
      sub.add_option("--frames", args->frames, "stop after N frames (0: no limit)")->check(non_negative());
      sub.add_option("--duration", args->duration_s, "stop after S seconds (0: no limit)")->check(non_negative());
      sub.add_option("--width", args->width, "video mode width")->check(positive());
      sub.add_option("--height", args->height, "video mode height")->check(positive());
      sub.add_option("--fps", args->fps, "video mode frame rate")->check(positive());
      sub.add_option("--channel", args->channel, "LCM channel for .lcmlog output");
      sub.add_flag("--lossy-color", args->lossy_color, ".oni: JPEG colour (smaller, not bit-exact)");
      sub.add_option("--compression", args->compression,
                     ".lcmlog: none (raw, about 1.5 MB a 640x480 frame), lossless (zstd, replayed bit for bit) or jpeg "
                     "(colour JPEG at --jpeg-quality, depth lossless)")
          ->check(CLI::IsMember({"none", "lossless", "jpeg"}));
      sub.add_option("--jpeg-quality", args->jpeg_quality, ".lcmlog with --compression jpeg: JPEG quality")
          ->check(CLI::Range(1, 100));
      sub.add_flag("--force", args->force, "overwrite an existing --out (otherwise refused)");
      sub.add_flag("--realtime", args->realtime, "offline sources: pace frames by their timestamps");
      return [args] { return run_record(*args); };
    }};

}  // namespace
}  // namespace ropetrack::commands
