#include "ropetrack/driver/openni_recorder.hpp"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "openni_device.hpp"
#include "ropetrack/formats/input_file.hpp"

namespace ropetrack::driver {
using ropetrack::formats::input_file_problem;

using openni_detail::detail;
using openni_detail::extended_error;

namespace {

void check_oni_file(const std::string& path, const std::string& what) {
  if (const std::string problem = input_file_problem(path); !problem.empty())
    throw SourceError(SourceError::Kind::kFatal, what + ": '" + path + "': " + problem);
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, 4);
  if (!in || std::memcmp(magic, "NI10", 4) != 0)
    throw SourceError(SourceError::Kind::kFatal, what + ": '" + path + "' is not an OpenNI recording (.oni)");
}

OniFileInfo inspect_open(const std::string& path) {
  const std::string what = "oni:" + path;
  check_oni_file(path, what);
  openni::Device device;
  if (device.open(path.c_str()) != openni::STATUS_OK)
    throw SourceError(SourceError::Kind::kFatal, what + ": cannot open '" + path +
                                                     "' as an OpenNI recording (truncated or damaged?)" +
                                                     detail(extended_error()));
  openni::PlaybackControl* playback = device.getPlaybackControl();
  OniFileInfo info;
  openni::VideoStream depth, color;
  if (device.hasSensor(openni::SENSOR_DEPTH) && depth.create(device, openni::SENSOR_DEPTH) == openni::STATUS_OK) {
    info.depth_frames = playback != nullptr ? playback->getNumberOfFrames(depth) : 0;
    info.width = depth.getVideoMode().getResolutionX();
    info.height = depth.getVideoMode().getResolutionY();
    depth.destroy();
  }
  if (device.hasSensor(openni::SENSOR_COLOR) && color.create(device, openni::SENSOR_COLOR) == openni::STATUS_OK) {
    info.color_frames = playback != nullptr ? playback->getNumberOfFrames(color) : 0;
    color.destroy();
  }
  device.close();
  return info;
}

}  // namespace

OniFileInfo inspect_oni(const std::string& path) {
  openni_detail::Runtime runtime;
  return inspect_open(path);
}

OniFileInfo record_oni(const std::string& spec, const std::string& path, const OniRecordOptions& options,
                       const std::function<bool()>& stop_requested) {
  const std::string what = spec.empty() ? "openni" : "openni:" + spec;
  openni_detail::Runtime runtime;
  openni::Device device;
  openni_detail::open_device(device, spec, what);
  openni::VideoStream depth, color;
  openni_detail::create_stream(device, depth, openni::SENSOR_DEPTH, options.width, options.height, options.fps, what);
  openni_detail::create_stream(device, color, openni::SENSOR_COLOR, options.width, options.height, options.fps, what);
  openni_detail::mirroring_off(depth);
  openni_detail::mirroring_off(color);
  openni_detail::try_hardware_registration(device);

  openni::Recorder recorder;
  if (recorder.create(path.c_str()) != openni::STATUS_OK)
    throw std::runtime_error("cannot create the recording '" + path + "': " + extended_error());
  if (recorder.attach(depth, false) != openni::STATUS_OK ||
      recorder.attach(color, options.lossy_color) != openni::STATUS_OK)
    throw std::runtime_error("cannot attach the streams to the recording '" + path + "': " + extended_error());
  // The recorder starts on its own thread; streams start afterwards so that the first depth and
  // colour frames in the file belong to the same device tick (the recorder rebases each stream's
  // timestamps to its own first frame).
  recorder.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (depth.start() != openni::STATUS_OK || color.start() != openni::STATUS_OK)
    throw SourceError(SourceError::Kind::kRecoverable, what + ": cannot start the streams: " + extended_error());
  device.setDepthColorSyncEnabled(true);

  const auto start = std::chrono::steady_clock::now();
  int64_t depth_seen = 0;
  // Both streams are read: with frame sync on, OpenNI hands out the next depth frame only once
  // the colour frame of the same set has been taken too.
  openni::VideoStream* streams[2] = {&depth, &color};
  while (true) {
    if (options.max_frames > 0 && depth_seen >= options.max_frames) break;
    if (options.max_duration > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= options.max_duration)
      break;
    if (stop_requested && stop_requested()) break;
    int index = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 2, &index, 100) != openni::STATUS_OK || index < 0) continue;
    openni::VideoFrameRef frame;
    if (streams[index]->readFrame(&frame) == openni::STATUS_OK && index == 0) ++depth_seen;
  }
  recorder.stop();
  depth.stop();
  color.stop();
  recorder.destroy();  // finalises the file (seek tables, frame counts)
  device.setDepthColorSyncEnabled(false);
  depth.destroy();
  color.destroy();
  device.close();
  return inspect_open(path);
}

}  // namespace ropetrack::driver
