// The OpenNI2 sources through the real OpenNI2 library and the project's virtual Kinect driver
// (loaded from the private driver directory in the build tree: this binary's RPATH points there).
#include <catch2/catch.hpp>

#include <link.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <opencv2/core.hpp>

#include "ropetrack/driver/openni_recorder.hpp"
#include "ropetrack/driver/openni_source.hpp"
#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/synthetic/scene.hpp"

using ropetrack::driver::FrameSource;
using ropetrack::driver::inspect_oni;
using ropetrack::driver::list_openni_devices;
using ropetrack::driver::OniFileInfo;
using ropetrack::driver::OniRecordOptions;
using ropetrack::driver::open_source;
using ropetrack::driver::OpenNiSource;
using ropetrack::driver::OpenNiStats;
using ropetrack::driver::record_oni;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;

using namespace ropetrack;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {

const char* kUri = "vkinect://VK0001";

/// Per-process scratch folder and the virtual Kinect's control file (set before OpenNI loads the
/// driver, which reads its environment at initialisation).
struct TestEnv {
  fs::path dir;
  fs::path control;
  TestEnv() {
    dir = fs::path(ROPETRACK_BINARY_DIR) / "tests" / "driver" / "openni" / ("scratch_" + std::to_string(getpid()));
    fs::create_directories(dir);
    control = dir / "vkinect_control";
    setenv("ROPETRACK_VKINECT_CONTROL", control.c_str(), 1);
    setenv("ROPETRACK_VKINECT_SCENE", "static", 1);
    setenv("ROPETRACK_VKINECT_SERIAL", "VK0001", 1);
    unsetenv("ROPETRACK_VKINECT_REGISTRATION");
    unsetenv("ROPETRACK_VKINECT_DROP");
  }
  ~TestEnv() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};
TestEnv& env() {
  static TestEnv instance;
  return instance;
}

/// Atomic replace: the driver polls the file and must never see it half-written.
void control(const std::string& text) {
  const fs::path tmp = env().control.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text << "\n";
  }
  fs::rename(tmp, env().control);
}

const synthetic::Scene& scene() {
  static const synthetic::Scene instance = synthetic::Scene::make("static");
  return instance;
}

size_t count_entries(const char* dir) {
  size_t n = 0;
  for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::countNonZero(diff.reshape(1)) == 0;
}

/// OpenNI2's 16z depth codec (what openni::Recorder always uses for depth) flushes a pending
/// half-byte before a pending zero-run at the end of a frame, so after a recording the last few
/// pixels of a frame (bottom-right corner) can be off by up to 6 mm. Everything else is exact.
bool same_depth_but_codec_tail(const cv::Mat& got, const cv::Mat& want) {
  if (got.size() != want.size() || got.type() != want.type() || !got.isContinuous() || !want.isContinuous())
    return false;
  const auto* a = got.ptr<uint16_t>();
  const auto* b = want.ptr<uint16_t>();
  const size_t n = got.total(), tail = 32;
  for (size_t i = 0; i < n; ++i) {
    const int diff = std::abs(int(a[i]) - int(b[i]));
    if (diff > (i + tail >= n ? 6 : 0)) return false;
  }
  return true;
}

/// The frame equals the scene's rendering of its frame index (device frame indices start at 1).
bool equals_scene_frame(const RgbdFrame& frame, int scene_index, bool recorded = false) {
  const synthetic::SceneFrame rendered = scene().render(scene_index);
  const bool depth_ok = recorded ? same_depth_but_codec_tail(frame.depth_mm, rendered.frame.depth_mm)
                                 : same(frame.depth_mm, rendered.frame.depth_mm);
  return depth_ok && same(frame.bgr, rendered.frame.bgr);
}

SourceStatus read_until(FrameSource& source, RgbdFrame& frame, SourceStatus wanted, double max_s,
                        std::vector<SourceStatus>* seen = nullptr) {
  const auto end = Clock::now() + std::chrono::duration<double>(max_s);
  SourceStatus status = SourceStatus::kTimeout;
  while (Clock::now() < end) {
    status = source.read(frame);
    if (seen) seen->push_back(status);
    if (status == wanted) return status;
  }
  return status;
}

std::string run_tool(const std::string& args, int* exit_code) {
  const fs::path log = env().dir / "tool.log";
  const std::string command = std::string("LD_LIBRARY_PATH=") + ROPETRACK_OPENNI2_PRIVATE_DIR + " " + ROPETRACK_TOOL +
                              " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(command.c_str());
  *exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// File names of the OpenNI2 driver modules mapped in this process.
std::vector<std::string> mapped_drivers() {
  std::vector<std::string> names;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        const std::string path = info->dlpi_name != nullptr ? info->dlpi_name : "";
        if (path.find("/OpenNI2/Drivers/") != std::string::npos)
          static_cast<std::vector<std::string>*>(data)->push_back(fs::path(path).filename().string());
        return 0;
      },
      &names);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

TEST_CASE("OpenNI2's driver modules stay loaded after the last source closes, and a new source reuses them",
          "[driver]") {
  // OpenNI2 dlclose()s its drivers at shutdown; libOniFile's static initialisers allocate memory it
  // never frees, so every open/close cycle (a daemon retrying an absent camera) leaked it. The
  // source pins the drivers instead (LeakSanitizer checks the rest in the ASan preset).
  env();
  control("plug");
  const std::vector<std::string> drivers{"libOniFile.so.0", "libVirtualKinect.so.0"};
  RgbdFrame frame;
  for (int cycle = 0; cycle < 3; ++cycle) {
    {
      auto source = open_source(std::string("openni:") + kUri, SourceOptions{});
      REQUIRE(read_until(*source, frame, SourceStatus::kFrame, 3.0) == SourceStatus::kFrame);
      CHECK(equals_scene_frame(frame, static_cast<int>((frame.sequence - 1) % scene().frame_count())));
    }
    CHECK(mapped_drivers() == drivers);  // the last OpenNI2 user is gone
  }
}

TEST_CASE("OpenNI2 enumerates the virtual Kinect alone (no hardware drivers loaded)", "[driver]") {
  env();
  control("plug");
  const auto devices = list_openni_devices();
  REQUIRE(devices.size() == 1);
  CHECK(devices[0].uri == kUri);
  CHECK(devices[0].usb_vendor_id == 0x045e);
  CHECK(devices[0].usb_product_id == 0x02ae);
}

TEST_CASE("openni:URI streams 60 matched frames showing the scene's rope", "[driver]") {
  env();
  control("plug");
  SourceOptions options;
  auto source = open_source(std::string("openni:") + kUri, options);
  REQUIRE(source->is_live());
  auto* openni_source = dynamic_cast<OpenNiSource*>(source.get());
  REQUIRE(openni_source != nullptr);
  CHECK(openni_source->device_uri() == kUri);

  const auto start = Clock::now();
  int64_t last_sequence = 0;
  int64_t last_utime = 0;
  int rope_checks = 0;
  for (int i = 0; i < 60; ++i) {
    RgbdFrame frame;
    REQUIRE(source->read(frame) == SourceStatus::kFrame);
    std::string error;
    REQUIRE(frame.is_valid(&error));
    CHECK(frame.sequence > last_sequence);
    CHECK(frame.utime > last_utime);
    last_sequence = frame.sequence;
    last_utime = frame.utime;
    // Colour and depth come from the same device tick, unmirrored, BGR, depth in mm.
    const int scene_index = static_cast<int>((frame.sequence - 1) % scene().frame_count());
    REQUIRE(equals_scene_frame(frame, scene_index));
    // The rope is where the scene's ground truth says: its middle node projects onto rope pixels
    // whose depth is that of the rope's surface (centre depth minus up to the radius).
    const synthetic::SceneFrame truth = scene().render(scene_index);
    if (truth.truth.rope_present && !truth.truth.node_occluded[25]) {
      const Eigen::Vector3d node = truth.truth.nodes.row(25).transpose();
      const Eigen::Vector2d px = frame.intrinsics.project(node);
      const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
      const double depth_mm = frame.depth_mm.at<uint16_t>(v, u);
      CHECK(depth_mm > node.z() * 1000.0 - 12.0);
      CHECK(depth_mm < node.z() * 1000.0 + 3.0);
      const cv::Vec3b bgr = frame.bgr.at<cv::Vec3b>(v, u);
      CHECK(bgr[2] > bgr[1] + 40);  // red rope
      ++rope_checks;
    }
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  CHECK(rope_checks > 30);
  CHECK(seconds < 10.0);  // 60 frames at 30 Hz: about 2 s (more on a loaded machine, never a stall)
  // Intrinsics from the device FOV reproduce the scene's (Kinect v1 525 px at 640 x 480).
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
  CHECK(frame.intrinsics.fx == Approx(scene().intrinsics().fx).epsilon(1e-5));
  CHECK(frame.intrinsics.fy == Approx(scene().intrinsics().fy).epsilon(1e-5));
  CHECK(frame.intrinsics.cx == Approx(scene().intrinsics().cx));
  // Host-time mapping: the frame is stamped close to now.
  const int64_t now_us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  CHECK(std::llabs(now_us - frame.utime) < 500000);
  const OpenNiStats stats = openni_source->stats();
  CHECK(stats.hardware_registration);
  CHECK(stats.frame_sync);
}

TEST_CASE("openni:SERIAL opens the device by its serial number", "[driver]") {
  env();
  control("plug");
  auto source = OpenNiSource::open_live("VK0001", SourceOptions{});
  CHECK(source->device_uri() == kUri);
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
}

TEST_CASE("without hardware registration, depth is registered through the driver's calibration", "[driver]") {
  env();
  control("plug");
  setenv("ROPETRACK_VKINECT_REGISTRATION", "0", 1);
  auto source = OpenNiSource::open_live(kUri, SourceOptions{});
  unsetenv("ROPETRACK_VKINECT_REGISTRATION");
  CHECK_FALSE(source->stats().hardware_registration);
  for (int i = 0; i < 5; ++i) {
    RgbdFrame frame;
    REQUIRE(source->read(frame) == SourceStatus::kFrame);
    CHECK(equals_scene_frame(frame, static_cast<int>((frame.sequence - 1) % scene().frame_count())));
  }
}

TEST_CASE("a missing device or an unsupported video mode is a clear error", "[driver]") {
  env();
  control("plug");
  try {
    open_source("openni:NO_SUCH_CAMERA");
    FAIL("opened a device that does not exist");
  } catch (const SourceError& e) {
    CHECK(e.kind() == SourceError::Kind::kRecoverable);
    CHECK_THAT(e.what(), Catch::Contains("NO_SUCH_CAMERA") && Catch::Contains(kUri));
  }
  SourceOptions big;
  big.width = 1280;
  big.height = 960;
  try {
    open_source("openni", big);
    FAIL("opened an unsupported mode");
  } catch (const SourceError& e) {
    CHECK(e.kind() == SourceError::Kind::kFatal);
    CHECK_THAT(e.what(), Catch::Contains("1280x960@30") && Catch::Contains("640x480@30"));
  }
  control("unplug");
  try {
    open_source("openni");
    FAIL("opened an unplugged device");
  } catch (const SourceError& e) {
    CHECK(e.kind() == SourceError::Kind::kRecoverable);
    CHECK_THAT(e.what(), Catch::Contains("no OpenNI2 device attached"));
  }
  control("plug");
}

TEST_CASE("unplug/replug: DEVICE_LOST within 1 s, streaming resumes, no thread or fd growth", "[driver]") {
  env();
  control("plug");
  SourceOptions options;
  options.read_timeout_ms = 150;
  auto source = open_source(std::string("openni:") + kUri, options);
  RgbdFrame frame;
  REQUIRE(read_until(*source, frame, SourceStatus::kFrame, 3.0) == SourceStatus::kFrame);
  size_t threads_after_first = 0, fds_after_first = 0;
  double worst_lost_s = 0;
  for (int cycle = 0; cycle < 20; ++cycle) {
    control("unplug");
    const auto unplugged_at = Clock::now();
    REQUIRE(read_until(*source, frame, SourceStatus::kDeviceLost, 2.0) == SourceStatus::kDeviceLost);
    worst_lost_s = std::max(worst_lost_s, std::chrono::duration<double>(Clock::now() - unplugged_at).count());
    // Still lost: the source reports RECONNECTING (the daemon keeps publishing status).
    CHECK(source->read(frame) == SourceStatus::kReconnecting);
    control("plug");
    std::vector<SourceStatus> seen;
    REQUIRE(read_until(*source, frame, SourceStatus::kFrame, 3.0, &seen) == SourceStatus::kFrame);
    for (auto s : seen) CHECK((s == SourceStatus::kFrame || s == SourceStatus::kReconnecting));
    CHECK(equals_scene_frame(frame, static_cast<int>((frame.sequence - 1) % scene().frame_count())));
    if (cycle == 0) {
      threads_after_first = count_entries("/proc/self/task");
      fds_after_first = count_entries("/proc/self/fd");
    }
  }
  CHECK(worst_lost_s < 1.0);
  CHECK(count_entries("/proc/self/task") == threads_after_first);
  CHECK(count_entries("/proc/self/fd") == fds_after_first);
  const OpenNiStats stats = dynamic_cast<OpenNiSource&>(*source).stats();
  CHECK(stats.reconnects == 20);
  CHECK(stats.lost_events == 20);
}

TEST_CASE("a frozen device times out without being lost, and resumes when thawed", "[driver]") {
  env();
  control("plug");
  SourceOptions options;
  options.read_timeout_ms = 300;
  auto source = open_source(std::string("openni:") + kUri, options);
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
  control("freeze");
  std::vector<SourceStatus> seen;
  REQUIRE(read_until(*source, frame, SourceStatus::kTimeout, 2.0, &seen) == SourceStatus::kTimeout);
  for (auto s : seen) CHECK(s != SourceStatus::kDeviceLost);
  control("thaw");
  REQUIRE(read_until(*source, frame, SourceStatus::kFrame, 2.0) == SourceStatus::kFrame);
}

TEST_CASE("ropetrack record to .oni, then oni: plays back every frame identically", "[driver]") {
  env();
  control("plug");
  const fs::path oni = env().dir / "recording.oni";
  int rc = -1;
  const std::string output =
      run_tool(std::string("record --source openni:") + kUri + " --out " + oni.string() + " --frames 30", &rc);
  INFO(output);
  REQUIRE(rc == 0);
  CHECK_THAT(output, Catch::Contains("recorded"));
  const OniFileInfo info = inspect_oni(oni.string());
  CHECK(info.width == 640);
  CHECK(info.height == 480);
  REQUIRE(info.depth_frames >= 30);
  REQUIRE(std::llabs(info.depth_frames - info.color_frames) <= 1);

  auto play = [&](std::vector<RgbdFrame>& frames) {
    auto source = open_source("oni:" + oni.string());
    CHECK_FALSE(source->is_live());
    while (true) {
      RgbdFrame frame;
      const SourceStatus status = source->read(frame);
      if (status == SourceStatus::kEndOfStream) break;
      REQUIRE(status == SourceStatus::kFrame);
      frames.push_back(frame);
    }
  };
  std::vector<RgbdFrame> frames;
  play(frames);
  REQUIRE(static_cast<int64_t>(frames.size()) == std::min(info.depth_frames, info.color_frames));
  // The recording started with the streams: the file holds consecutive scene frames from the first.
  int first = -1;
  for (int k = 0; k < 10 && first < 0; ++k)
    if (equals_scene_frame(frames[0], k, true)) first = k;
  REQUIRE(first >= 0);
  for (size_t i = 0; i < frames.size(); ++i) {
    INFO("frame " << i);
    CHECK(equals_scene_frame(frames[i], static_cast<int>((first + i) % scene().frame_count()), true));
    // File time starts at 0 and advances in whole device frame periods (a loaded machine may
    // have skipped device ticks while recording; the file holds every frame that was delivered).
    if (i == 0) {
      CHECK(frames[i].utime == 0);
    } else {
      const double delta = static_cast<double>(frames[i].utime - frames[i - 1].utime);
      CHECK(delta > 30000.0);
      CHECK(std::abs(delta - 33333.0 * std::round(delta / 33333.0)) < 2000.0);
    }
  }
  // Offline playback is deterministic: a second pass gives the same stamps and images.
  std::vector<RgbdFrame> again;
  play(again);
  REQUIRE(again.size() == frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    CHECK(again[i].utime == frames[i].utime);
    CHECK(same(again[i].depth_mm, frames[i].depth_mm));
  }
}

TEST_CASE("bad input: missing, foreign and truncated recordings, a missing camera for record", "[driver]") {
  env();
  control("plug");
  const fs::path missing = env().dir / "missing.oni";
  try {
    open_source("oni:" + missing.string());
    FAIL("opened a missing file");
  } catch (const SourceError& e) {
    CHECK(e.kind() == SourceError::Kind::kFatal);
    CHECK_THAT(e.what(), Catch::Contains(missing.string()));
  }
  const fs::path text = env().dir / "not_a_recording.oni";
  std::ofstream(text) << "this is not an OpenNI recording\n";
  try {
    open_source("oni:" + text.string());
    FAIL("opened a text file");
  } catch (const SourceError& e) {
    CHECK_THAT(e.what(), Catch::Contains(text.string()) && Catch::Contains("not an OpenNI recording"));
  }
  // A recording cut short (a crash while recording): a clear error, or fewer frames, never a hang.
  const fs::path whole = env().dir / "whole.oni";
  OniRecordOptions record_options;
  record_options.max_frames = 10;
  const OniFileInfo info = record_oni(kUri, whole.string(), record_options);
  REQUIRE(info.depth_frames >= 10);
  const fs::path cut = env().dir / "truncated.oni";
  fs::copy_file(whole, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(whole) / 4);
  const auto start = Clock::now();
  try {
    auto source = open_source("oni:" + cut.string());
    RgbdFrame frame;
    int frames = 0;
    while (source->read(frame) == SourceStatus::kFrame) ++frames;
    CHECK(frames < info.depth_frames);
  } catch (const SourceError& e) {
    CHECK(e.kind() == SourceError::Kind::kFatal);
    CHECK_THAT(e.what(), Catch::Contains(cut.string()));
  }
  CHECK(std::chrono::duration<double>(Clock::now() - start).count() < 5.0);

  int rc = 0;
  const std::string output =
      run_tool("record --source openni:NO_SUCH_CAMERA --out " + (env().dir / "x.oni").string() + " --frames 5", &rc);
  CHECK(rc != 0);
  CHECK_THAT(output, Catch::Contains("NO_SUCH_CAMERA"));
}

TEST_CASE("ropetrack devices says cleanly that no camera is attached", "[driver]") {
  env();
  control("plug");
  int rc = -1;
  const std::string output = run_tool("devices --openni", &rc);
  INFO(output);
  CHECK(rc == 0);
  CHECK_THAT(output, Catch::Contains("No supported camera is attached"));
  CHECK_THAT(output, Catch::Contains(std::string("OpenNI2: ") + kUri));
}

TEST_CASE("ropetrack record to .lcmlog writes rgbd_frame_t frames that lcmlog: replays", "[driver]") {
  env();
  control("plug");
  const fs::path log = env().dir / "recording.lcmlog";
  int rc = -1;
  const std::string output =
      run_tool(std::string("record --source openni:") + kUri + " --out " + log.string() + " --frames 12", &rc);
  INFO(output);
  REQUIRE(rc == 0);
  CHECK_THAT(output, Catch::Contains("recorded 12 frames"));
  auto source = open_source("lcmlog:" + log.string());
  int frames = 0;
  int64_t last_utime = 0;
  while (true) {
    RgbdFrame frame;
    const SourceStatus status = source->read(frame);
    if (status == SourceStatus::kEndOfStream) break;
    REQUIRE(status == SourceStatus::kFrame);
    CHECK(frame.utime > last_utime);
    last_utime = frame.utime;
    CHECK(equals_scene_frame(frame, static_cast<int>((frame.sequence - 1) % scene().frame_count())));
    CHECK(frame.intrinsics.fx == Approx(scene().intrinsics().fx).epsilon(1e-5));
    ++frames;
  }
  CHECK(frames == 12);
}

TEST_CASE("ROPETRACK_VKINECT_DROP unplugs and replugs the device on a schedule", "[driver]") {
  env();
  control("plug");
  setenv("ROPETRACK_VKINECT_DROP", "300:400", 1);
  SourceOptions options;
  options.read_timeout_ms = 200;
  auto source = open_source(std::string("openni:") + kUri, options);
  unsetenv("ROPETRACK_VKINECT_DROP");
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
  REQUIRE(read_until(*source, frame, SourceStatus::kDeviceLost, 2.0) == SourceStatus::kDeviceLost);
  const auto lost_at = Clock::now();
  REQUIRE(read_until(*source, frame, SourceStatus::kFrame, 3.0) == SourceStatus::kFrame);
  const double gone_s = std::chrono::duration<double>(Clock::now() - lost_at).count();
  CHECK(gone_s > 0.2);
  CHECK(gone_s < 1.5);
}

TEST_CASE("oni: with realtime paces playback at the recorded rate", "[driver]") {
  env();
  control("plug");
  const fs::path oni = env().dir / "paced.oni";
  OniRecordOptions record_options;
  record_options.max_frames = 15;
  const OniFileInfo info = record_oni(kUri, oni.string(), record_options);
  REQUIRE(info.depth_frames >= 15);
  SourceOptions options;
  options.realtime = true;
  auto source = open_source("oni:" + oni.string(), options);
  const auto start = Clock::now();
  int frames = 0;
  RgbdFrame frame;
  while (source->read(frame) == SourceStatus::kFrame) ++frames;
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  CHECK(frames >= 14);
  CHECK(seconds > (frames - 2) / 30.0 * 0.8);  // about one frame period per frame, not as fast as possible
}

namespace {

/// A ROS camera_info YAML of a `width` x `height` stream with distinct, non-nominal numbers.
fs::path write_camera_info(const std::string& name, int width, int height) {
  const fs::path path = env().dir / name;
  std::ofstream(path) << "image_width: " << width << "\nimage_height: " << height
                      << "\ncamera_name: calibrated\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                      << "  data: [600.5, 0, " << width / 2 - 1.75 << ", 0, 601.75, " << height / 2 + 1.5
                      << ", 0, 0, 1]\n"
                         "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
                         "  data: [0.05, -0.1, 0.001, 0.002, 0]\n";
  return path;
}

void check_calibrated(const CameraIntrinsics& k) {
  CHECK(k.width == 640);
  CHECK(k.height == 480);
  CHECK(k.fx == 600.5);
  CHECK(k.fy == 601.75);
  CHECK(k.cx == 318.25);
  CHECK(k.cy == 241.5);
  CHECK(k.distortion[0] == 0.05);
  CHECK(k.distortion[3] == 0.002);
}

}  // namespace

TEST_CASE("openni and oni: take their intrinsics from a camera_info YAML of the stream's size",
          "[driver][camera_info]") {
  env();
  control("plug");
  SourceOptions options;
  options.camera_info_path = write_camera_info("calibrated.yaml", 640, 480).string();
  {
    auto source = open_source(std::string("openni:") + kUri, options);
    RgbdFrame frame;
    REQUIRE(source->read(frame) == SourceStatus::kFrame);
    check_calibrated(frame.intrinsics);
    // The images are the device's, unchanged: only the model is replaced.
    CHECK(equals_scene_frame(frame, static_cast<int>((frame.sequence - 1) % scene().frame_count())));
  }
  const fs::path oni = env().dir / "calibrated.oni";
  OniRecordOptions record_options;
  record_options.max_frames = 5;
  REQUIRE(record_oni(kUri, oni.string(), record_options).depth_frames >= 5);
  auto source = open_source("oni:" + oni.string(), options);
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
  check_calibrated(frame.intrinsics);
  // Without the file: the nominal model from the field of view.
  auto nominal = open_source("oni:" + oni.string());
  REQUIRE(nominal->read(frame) == SourceStatus::kFrame);
  CHECK(frame.intrinsics.fx == Approx(scene().intrinsics().fx).epsilon(1e-5));
}

TEST_CASE("a camera_info YAML of another size or a broken one is refused naming the file and both sizes",
          "[driver][camera_info]") {
  env();
  control("plug");
  SourceOptions options;
  const fs::path small = write_camera_info("small.yaml", 320, 240);
  options.camera_info_path = small.string();
  const std::string uri = std::string("openni:") + kUri;
  try {
    open_source(uri, options);
    FAIL("a 320x240 calibration was taken for a 640x480 stream");
  } catch (const SourceError& e) {
    CHECK(e.kind() == SourceError::Kind::kFatal);
    CHECK_THAT(e.what(),
               Catch::Contains(small.string() + ": image 320x240, but the colour stream of " + uri + " is 640x480"));
  }
  const fs::path oni = env().dir / "sized.oni";
  OniRecordOptions record_options;
  record_options.max_frames = 3;
  REQUIRE(record_oni(kUri, oni.string(), record_options).depth_frames >= 3);
  CHECK_THROWS_WITH(open_source("oni:" + oni.string(), options),
                    Catch::Contains(small.string() + ": image 320x240, but the colour stream of oni:" + oni.string() +
                                    " is 640x480"));
  const fs::path broken = env().dir / "broken.yaml";
  std::ofstream(broken) << "image_width: 640\nimage_height: 480\n";
  options.camera_info_path = broken.string();
  CHECK_THROWS_WITH(open_source(uri, options), Catch::Contains(broken.string()) && Catch::Contains("camera_matrix"));
  options.camera_info_path = (env().dir / "no_such.yaml").string();
  CHECK_THROWS_WITH(open_source("oni:" + oni.string(), options), Catch::Contains("no_such.yaml: cannot open"));
  // Sources with intrinsics of their own refuse a calibration rather than ignore it.
  options.camera_info_path = small.string();
  CHECK_THROWS_WITH(open_source("lcmlog:" + oni.string(), options),
                    Catch::Contains("applies to openni, oni: and freenect sources only"));
}

TEST_CASE("play and record take --camera-info: the frames of a recorded lcmlog carry it", "[driver][camera_info]") {
  env();
  control("plug");
  const fs::path yaml = write_camera_info("cli.yaml", 640, 480);
  const fs::path small = write_camera_info("cli_small.yaml", 320, 240);
  const fs::path log = env().dir / "calibrated.lcmlog";
  int rc = -1;
  std::string output = run_tool(std::string("record --source openni:") + kUri + " --out " + log.string() +
                                    " --frames 4 --camera-info " + yaml.string(),
                                &rc);
  INFO(output);
  REQUIRE(rc == 0);
  auto replay = open_source("lcmlog:" + log.string());
  RgbdFrame frame;
  REQUIRE(replay->read(frame) == SourceStatus::kFrame);
  check_calibrated(frame.intrinsics);

  output = run_tool(std::string("record --source openni:") + kUri + " --out " + (env().dir / "c.oni").string() +
                        " --frames 4 --camera-info " + yaml.string(),
                    &rc);
  CHECK(rc == 1);
  CHECK_THAT(output, Catch::Contains("a .oni recording holds no calibration"));
  CHECK_FALSE(fs::exists(env().dir / "c.oni"));

  const fs::path oni = env().dir / "cli.oni";
  OniRecordOptions record_options;
  // Enough frames that, on a loaded machine, the recording still holds colour and depth pairs.
  record_options.max_frames = 12;
  REQUIRE(record_oni(kUri, oni.string(), record_options).depth_frames >= 12);
  output = run_tool("play --quiet --source oni:" + oni.string() + " --camera-info " + small.string(), &rc);
  CHECK(rc == 1);
  CHECK_THAT(output, Catch::Contains(small.string() + ": image 320x240, but the colour stream of oni:" + oni.string() +
                                     " is 640x480"));
  output = run_tool("play --quiet --source oni:" + oni.string() + " --camera-info " + yaml.string(), &rc);
  INFO(output);
  CHECK(rc == 0);
  CHECK_THAT(output, Catch::Contains("frames: "));
}
