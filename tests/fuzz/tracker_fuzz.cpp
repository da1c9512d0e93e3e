// Fuzz target: Tracker::step on fuzzed frames. Each input is a short config (background frames,
// initialisation thresholds, nodes, simulation on/off) and a sequence of up to 8 frames: sizes up
// to 64 × 48 (mismatched with the intrinsics at times), intrinsics valid, NaN, Inf, zero, negative
// or huge, timestamps that go backwards, depth and colour as a plane with a red "rope" stripe
// (often after a plain background frame, so initialisation and tracking are reached) or as raw
// fuzz bytes. Contract: step never throws, crashes or hangs; it reports statuses; a state has
// finite nodes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "fuzz_util.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"

using namespace ropetrack;

namespace {

double odd_value(fuzz::Bytes& b, double good) {
  switch (b.pick(8)) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return 0.0;
    case 3: return -good;
    case 4: return 1e300;
    case 5: return b.f64();
    default: return good;
  }
}

struct Scene {
  int width, height;  // most frames of an input share one size and one table plane
  uint16_t plane_mm;
};

RgbdFrame make_frame(fuzz::Bytes& b, const Scene& scene, int64_t& utime, bool background) {
  RgbdFrame f;
  // Choices are laid out so that a zero byte (also every byte past the input's end) is the
  // ordinary case: an all-zero input is one background frame, then rope frames of 64 x 48.
  const bool resized = !background && b.pick(8) == 1;
  const int width = resized ? 1 + static_cast<int>(b.pick(64)) : scene.width;
  const int height = resized ? 1 + static_cast<int>(b.pick(48)) : scene.height;
  const unsigned intrinsics_kind = b.pick(4);
  auto& k = f.intrinsics;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 525.0 * width / 640.0;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  if (intrinsics_kind == 1) {  // one or more odd values
    k.fx = odd_value(b, k.fx);
    k.fy = odd_value(b, k.fy);
    k.cx = odd_value(b, k.cx);
    k.cy = odd_value(b, k.cy);
    k.distortion[0] = odd_value(b, 0.0);
  } else if (intrinsics_kind == 2) {  // a size the images do not have
    k.width = static_cast<int>(b.u16()) - 100;
    k.height = static_cast<int>(b.u16()) - 100;
  }
  const unsigned time_step = b.pick(4);
  const uint64_t step = time_step == 2 ? 0 - static_cast<uint64_t>(b.u32()) : time_step == 1 ? 0 : 33333;
  utime = static_cast<int64_t>(static_cast<uint64_t>(utime) + step);  // wraps, never signed overflow
  if (b.pick(16) == 1) utime = b.i64();
  f.utime = utime;
  f.sequence = static_cast<int64_t>(b.u16());

  const unsigned content = background ? 1 : b.pick(3);  // 0 rope, 1 plain, 2 raw bytes
  const uint16_t plane_mm = scene.plane_mm;
  f.bgr = cv::Mat(height, width, CV_8UC3, cv::Scalar(128, 128, 128));
  f.depth_mm = cv::Mat(height, width, CV_16UC1, cv::Scalar(plane_mm));
  if (content == 0) {  // a red rope stripe, a few pixels thick, in front of the plane
    const int thickness =
        2 + static_cast<int>(b.pick(4)) % 3 - static_cast<int>(b.pick(2));  // 1..4 px, 2 by default (22 mm at 0.6 m)
    const int row0 = (height / 2 + static_cast<int>(b.pick(static_cast<unsigned>(height)))) % height;
    static constexpr int kSlopes[5] = {0, 1, -1, 2, -2};
    const int slope = kSlopes[b.pick(5)];
    const uint16_t rope_mm = static_cast<uint16_t>(plane_mm - 30 - b.pick(200));
    for (int x = 0; x < width; ++x) {
      for (int t = 0; t < thickness; ++t) {
        const int y = row0 + t + slope * x / 4;
        if (y < 0 || y >= height) continue;
        f.bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 200);
        f.depth_mm.at<uint16_t>(y, x) = rope_mm;
      }
    }
  } else if (content == 2) {  // raw bytes: colour and depth from the input
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        f.bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(b.byte(), b.byte(), b.byte());
        f.depth_mm.at<uint16_t>(y, x) = b.u16();
      }
    }
  }
  switch (b.pick(16)) {  // wrong image types or sizes, now and then
    case 1: f.bgr = cv::Mat(); break;
    case 2: f.depth_mm = cv::Mat(height, width, CV_32FC1, cv::Scalar(1.0f)); break;
    case 3: f.depth_mm = cv::Mat(height + 1, width, CV_16UC1, cv::Scalar(plane_mm)); break;
    case 4: f.bgr = cv::Mat(height, width, CV_8UC1, cv::Scalar(0)); break;
    default: break;
  }
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes b(data, size);
  tracker::TrackerConfig config;
  config.perception.background.frames = 1 + static_cast<int>(b.pick(3));
  config.perception.background.erosion_px = static_cast<int>(b.pick(3));
  config.tracking.num_nodes = 20 - static_cast<int>(b.pick(18));
  config.tracking.init_min_points = 3 + static_cast<int>(b.pick(40));
  // At most init_min_points (TrackingOptions::check_fields).
  config.tracking.min_points = 1 + static_cast<int>(b.pick(std::min(20, config.tracking.init_min_points)));
  config.tracking.init_min_length = 0.01 + 0.05 * b.pick(6);
  config.tracking.simulation_enabled = b.pick(2) == 0;
  std::string error;
  if (!config.is_valid(&error)) fuzz::violation("fuzz config invalid: " + error);
  tracker::Tracker tracker(config);
  const Scene scene{64 - static_cast<int>(b.pick(64)), 48 - static_cast<int>(b.pick(48)),
                    static_cast<uint16_t>(600 + b.pick(8) * 100)};
  int64_t utime = 1'000'000;
  const int frames = 8 - static_cast<int>(b.pick(8));
  const bool background_first = b.pick(2) == 0;
  for (int i = 0; i < frames; ++i) {
    const RgbdFrame frame = make_frame(b, scene, utime, background_first && i < config.perception.background.frames);
    tracker::TrackResult r;
    try {
      r = tracker.step(frame);
    } catch (const std::exception& e) {
      fuzz::violation(std::string("Tracker::step threw: ") + e.what());
    }
    // ROPETRACK_FUZZ_VERBOSE=1: one status line per frame, to see how deep the corpus reaches.
    static const bool verbose = std::getenv("ROPETRACK_FUZZ_VERBOSE") != nullptr;
    if (verbose) {
      std::string events;
      for (tracker::TrackEvent e : r.events) events += std::string(" ") + tracker::event_name(e);
      std::fprintf(stderr, "frame %d %dx%d: %s problem %d%s\n", i, frame.bgr.cols, frame.bgr.rows, to_string(r.status),
                   static_cast<int>(r.diagnosis.problem), events.c_str());
    }
    if (r.has_state) {
      if (!r.nodes.allFinite() || !r.registered_nodes.allFinite()) fuzz::violation("a state with non-finite nodes");
    }
    if (b.pick(32) == 1) tracker.reset();
  }
  return 0;
}
