// The `freenect` source on the virtual Kinect v1 (virtual_freenect.cpp: libfreenect's API, loaded
// in libfreenect's place through LD_LIBRARY_PATH on these ctest entries): what fakenect cannot
// show - the device's registration data, lost colour frames, the camera clock's wrap, an unplug
// and the reconnect.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "ropetrack/driver/freenect_source.hpp"
#include "ropetrack/driver/source_factory.hpp"

using ropetrack::driver::FreenectLibrary;
using ropetrack::driver::FreenectSource;
using ropetrack::driver::FreenectStats;
using ropetrack::driver::loaded_freenect_library;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;

using namespace ropetrack;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {

/// The virtual device's control file, per process.
struct Control {
  fs::path path;
  Control() {
    const fs::path dir = fs::path(ROPETRACK_BINARY_DIR) / "test-data";
    fs::create_directories(dir);
    path = dir / ("vfreenect_control_" + std::to_string(getpid()));
    set("plug");
    REQUIRE(setenv("VFREENECT_CONTROL", path.c_str(), 1) == 0);
  }
  ~Control() { fs::remove(path); }
  void set(const std::string& word) const {
    const fs::path tmp = path.string() + ".tmp";
    std::ofstream(tmp) << word << "\n";
    fs::rename(tmp, path);
  }
};

void require_virtual_device() {
  const FreenectLibrary lib = loaded_freenect_library();
  INFO("libfreenect in use: " << lib.path);
  REQUIRE(lib.path.rfind(ROPETRACK_VFREENECT_DIR, 0) == 0);
  REQUIRE_FALSE(lib.fakenect);  // it has the registration API
}

/// The frame number the virtual device encoded in colour pixel (0, 0) (stored BGR here).
int colour_k(const RgbdFrame& f) {
  const cv::Vec3b p = f.bgr.at<cv::Vec3b>(0, 0);
  return p[2] + 256 * p[1];
}

}  // namespace

TEST_CASE("virtual Kinect v1: device registration data, colour/depth pairing, lost colour frames, clock wrap",
          "[freenect]") {
  require_virtual_device();
  Control control;
  REQUIRE(setenv("VFREENECT_DROP_VIDEO_EVERY", "7", 1) == 0);
  auto source = FreenectSource::open("", SourceOptions{});
  CHECK(source->is_live());
  const FreenectStats at_open = source->stats();
  CHECK(at_open.device_registration);
  CHECK(at_open.depth_model == "device registration table (libfreenect raw_to_mm_shift)");
  // Intrinsics from the zero plane: f = 120 / (2 * 0.1042) px, principal point (320, 240).
  CHECK(source->intrinsics().fx == Approx(120.0 / (2 * 0.1042)).epsilon(1e-6));
  CHECK(source->intrinsics().cx == 320.0);

  RgbdFrame frame;
  int64_t last_sequence = -1, last_utime = 0;
  int frames = 0;
  while (frames < 30) {
    const SourceStatus status = source->read(frame);
    REQUIRE(status == SourceStatus::kFrame);
    // Paired: the depth frame number (rows 0-9: raw 500 + k, the device's table: 2 raw + 300 mm)
    // is the colour frame's. Shifted 3 columns right by the registration tables.
    const int k = colour_k(frame);
    CHECK(frame.depth_mm.at<uint16_t>(5, 100) == 2 * (500 + k) + 300);
    CHECK(frame.depth_mm.at<uint16_t>(5, 2) == 0);  // nothing lands left of the shift
    CHECK(frame.depth_mm.at<uint16_t>(200, 3 + 57) == 2 * (700 + 57) + 300);
    CHECK(frame.depth_mm.at<uint16_t>(200, 2) == 0);
    // sequence = the device frame number (every 7th colour frame lost: those depth frames are
    // unpaired, so the sequence skips them), through the 32-bit clock wrap after frame 5.
    CHECK(frame.sequence == k);
    if (last_sequence >= 0) {
      CHECK(frame.sequence > last_sequence);
      const double dt_ms = static_cast<double>(frame.utime - last_utime) * 1e-3;
      // Across the wrap a wrong unwrapping is off by the clock's 2^32 ticks (71.6 s at 60 MHz).
      // The mapping to the host clock follows frame arrival, which a loaded machine delays by
      // tens of ms, so only order and the absence of a wrap-sized jump are checked here.
      CHECK(dt_ms > 0.0);
      CHECK(dt_ms < 1000.0 * static_cast<double>(frame.sequence - last_sequence));
    }
    last_sequence = frame.sequence;
    last_utime = frame.utime;
    ++frames;
  }
  const FreenectStats stats = source->stats();
  CHECK(stats.frames == 30);
  CHECK(stats.unpaired_color == 0);
  CHECK(stats.unpaired_depth == last_sequence + 1 - 30);  // one per lost colour frame
  CHECK(stats.unpaired_depth >= 4);
  CHECK(stats.sequence_gaps == 0);  // no depth frame lost
  CHECK(stats.lost_events == 0);
}

TEST_CASE("virtual Kinect v1: an unplug is kDeviceLost once, then kReconnecting, and streaming resumes", "[freenect]") {
  require_virtual_device();
  Control control;
  SourceOptions options;
  options.read_timeout_ms = 300;
  auto source = open_source("freenect", options);
  RgbdFrame frame;
  for (int i = 0; i < 5; ++i) REQUIRE(source->read(frame) == SourceStatus::kFrame);
  const int64_t before = frame.sequence;

  control.set("unplug");
  SourceStatus status = SourceStatus::kFrame;
  const auto deadline = Clock::now() + std::chrono::seconds(3);
  while (status == SourceStatus::kFrame && Clock::now() < deadline) status = source->read(frame);
  CHECK(status == SourceStatus::kDeviceLost);
  // While it is away: kReconnecting, each read back within the 500 ms status period.
  for (int i = 0; i < 3; ++i) {
    const auto start = Clock::now();
    CHECK(source->read(frame) == SourceStatus::kReconnecting);
    CHECK(Clock::now() - start < std::chrono::milliseconds(700));
  }
  control.set("plug");
  status = SourceStatus::kReconnecting;
  const auto back_deadline = Clock::now() + std::chrono::seconds(10);
  while (status != SourceStatus::kFrame && Clock::now() < back_deadline) {
    status = source->read(frame);
    CHECK(
        (status == SourceStatus::kFrame || status == SourceStatus::kReconnecting || status == SourceStatus::kTimeout));
  }
  REQUIRE(status == SourceStatus::kFrame);
  CHECK(frame.sequence > before);  // goes on after the reconnect
  const auto* freenect = dynamic_cast<FreenectSource*>(source.get());
  REQUIRE(freenect != nullptr);
  CHECK(freenect->stats().lost_events == 1);
  CHECK(freenect->stats().reconnects == 1);
  for (int i = 0; i < 3; ++i) CHECK(source->read(frame) == SourceStatus::kFrame);
}

TEST_CASE("virtual Kinect v1: device by index or serial, an absent one is recoverable naming what is there",
          "[freenect]") {
  require_virtual_device();
  Control control;
  auto expect_recoverable = [](const std::string& uri, const std::string& message) {
    try {
      open_source(uri);
      FAIL(uri << " opened");
    } catch (const SourceError& e) {
      CHECK(e.kind() == SourceError::Kind::kRecoverable);
      CHECK(std::string(e.what()) == message);
    }
  };
  { auto by_serial = open_source("freenect:VF0001"); }
  { auto by_index = open_source("freenect:0"); }
  expect_recoverable("freenect:1", "source 'freenect:1': no freenect device #1 (1 attached)");
  expect_recoverable("freenect:NOPE",
                     "source 'freenect:NOPE': no freenect device with serial 'NOPE' (attached: VF0001)");
  control.set("unplug");
  expect_recoverable("freenect", "source 'freenect': no freenect device (no Kinect v1 attached)");
}
