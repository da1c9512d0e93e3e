// The `freenect` source on Debian's fakenect: this binary is linked against libfreenect as usual
// and its ctest entries put fakenect's libfreenect.so.0.5 first on LD_LIBRARY_PATH. Each test case
// runs in its own process (fakenect replays one dump per process) and writes its own dump from a
// synthetic scene (FakenectDumpWriter: RGB, depth through the inverse of the default model).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <sys/stat.h>

#include <opencv2/imgcodecs.hpp>

#include "ropetrack/driver/fakenect_dump.hpp"
#include "ropetrack/driver/freenect_source.hpp"
#include "ropetrack/driver/kinect_depth_model.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"
#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/driver/tum_source.hpp"
#include "ropetrack/estimator/registration/postprocess.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "ropetrack/offline/evaluation.hpp"
#include "ropetrack/offline/playback.hpp"
#include "ropetrack/tracker_status_t.hpp"
#include "service_test_util.hpp"

using ropetrack::driver::check_fakenect_dump;
using ropetrack::driver::FakenectDumpInfo;
using ropetrack::driver::FakenectDumpWriter;
using ropetrack::driver::FreenectLibrary;
using ropetrack::driver::FreenectSource;
using ropetrack::driver::FreenectStats;
using ropetrack::driver::LcmLogSource;
using ropetrack::driver::loaded_freenect_library;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;
using ropetrack::formats::TrackFrame;

using namespace ropetrack;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

constexpr int kFrames = 60;

synthetic::Scene make_scene(const std::string& name = "slow_motion") {
  synthetic::SceneOptions options;
  options.frames = kFrames;
  return synthetic::Scene::make(name, options);
}

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::path(ROPETRACK_BINARY_DIR) / "test-data" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

fs::path write_dump(const synthetic::Scene& scene, const std::string& name) {
  const fs::path dir = temp_dir(name);
  FakenectDumpWriter writer(dir.string());
  for (int i = 0; i < scene.frame_count(); ++i) writer.write(scene.render(i).frame);
  writer.close();
  return dir;
}

std::vector<std::string> lines_of(const fs::path& path) { return svc_test::lines_of(svc_test::read_text(path)); }

void use_dump(const fs::path& dir) { REQUIRE(setenv("FAKENECT_PATH", dir.c_str(), 1) == 0); }

void require_fakenect() {
  const FreenectLibrary lib = loaded_freenect_library();
  INFO("libfreenect in use: " << lib.path << " (ctest sets LD_LIBRARY_PATH=" << ROPETRACK_FAKENECT_DIR << ")");
  REQUIRE(lib.fakenect);
  REQUIRE(lib.path.rfind(ROPETRACK_FAKENECT_DIR, 0) == 0);
}

std::vector<TrackFrame> truth_of(const synthetic::Scene& scene) {
  std::vector<TrackFrame> truth;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const auto t = scene.render(i).truth;
    if (t.rope_present) truth.push_back({i / 30.0, t.nodes});
  }
  return truth;
}

/// The tracker over a whole source (run_playback), scored against the scene by frame sequence.
offline::Evaluation track_and_score(const std::string& uri, const synthetic::Scene& scene, int* frames) {
  std::vector<TrackFrame> track;
  offline::PlaybackOptions options;
  const auto summary = offline::run_playback(uri, tracker::TrackerConfig{}, options,
                                             [&](const RgbdFrame& frame, const tracker::TrackResult& r) {
                                               if (r.has_state)
                                                 track.push_back({static_cast<double>(frame.sequence) / 30.0, r.nodes});
                                             });
  *frames = summary.frames;
  return offline::evaluate_track(truth_of(scene), track);
}

/// The tum: folder's depth PNGs through the 11-bit disparity of the default model and back: the
/// depth a Kinect v1 (and so the fakenect replay) delivers for the scene.
void quantise_tum_depth(const fs::path& dir) {
  int images = 0;
  for (const auto& entry : fs::directory_iterator(dir / "depth")) {
    cv::Mat depth = cv::imread(entry.path().string(), cv::IMREAD_ANYDEPTH);
    REQUIRE(depth.type() == CV_16UC1);
    for (int y = 0; y < depth.rows; ++y) {
      uint16_t* row = depth.ptr<uint16_t>(y);
      for (int x = 0; x < depth.cols; ++x)
        row[x] = driver::kinect::default_mm_from_raw(driver::kinect::default_raw_from_mm(row[x]));
    }
    REQUIRE(cv::imwrite(entry.path().string(), depth));
    ++images;
  }
  REQUIRE(images == kFrames);
}

// Opening `freenect` fails with a fatal SourceError that names the source and holds `part`.
void expect_fatal(const std::string& part) {
  try {
    open_source("freenect");
    FAIL("opened");
  } catch (const SourceError& e) {
    INFO(e.what());
    CHECK(e.kind() == SourceError::Kind::kFatal);
    CHECK_THAT(e.what(), Catch::StartsWith("source 'freenect': ") && Catch::Contains(part));
  }
}

}  // namespace

TEST_CASE("fakenect: 60 frames stream, colour and depth paired, depth back within the model's rounding", "[freenect]") {
  require_fakenect();
  const auto scene = make_scene();
  const fs::path dir = write_dump(scene, "fakenect_stream");
  use_dump(dir);
  auto source = FreenectSource::open("", SourceOptions{});
  CHECK_FALSE(source->is_live());  // a replay: every frame, then the end
  CHECK(source->uri() == "freenect");
  const CameraIntrinsics& k = source->intrinsics();  // from the dump's camera_info.yaml
  CHECK(k.fx == scene.intrinsics().fx);
  CHECK(k.cy == scene.intrinsics().cy);

  RgbdFrame frame;
  int n = 0;
  int64_t last_utime = 0;
  double worst_mm = 0, worst_ratio = 0;
  int64_t compared = 0, invalid_mismatch = 0, beyond_bound = 0;
  SourceStatus status;
  while ((status = source->read(frame)) == SourceStatus::kFrame) {
    REQUIRE(frame.is_valid());
    CHECK(frame.sequence == n);  // by camera time: no gap
    if (n > 0) CHECK(std::abs(frame.utime - last_utime - 33333) < 2000);
    last_utime = frame.utime;
    const auto expected = scene.render(static_cast<int>(frame.sequence)).frame;
    // Colour is lossless (PPM): bit-exact with the scene frame of that sequence number.
    cv::Mat diff;
    cv::absdiff(frame.bgr, expected.bgr, diff);
    CHECK(cv::countNonZero(diff.reshape(1)) == 0);
    // Depth: the same frame's, within half a raw step + 0.5 mm, pixel by pixel. Colour paired with
    // the depth of a neighbouring frame would fail here at the moving rope's edges.
    for (int y = 0; y < frame.depth_mm.rows; ++y) {
      const uint16_t* got = frame.depth_mm.ptr<uint16_t>(y);
      const uint16_t* want = expected.depth_mm.ptr<uint16_t>(y);
      for (int x = 0; x < frame.depth_mm.cols; ++x) {
        const bool representable = driver::kinect::default_raw_from_mm(want[x]) != driver::kinect::kRawInvalid;
        if (!representable || got[x] == 0) {
          invalid_mismatch += representable != (got[x] != 0);
          continue;
        }
        const double error = std::abs(static_cast<double>(got[x]) - want[x]);
        const double bound = driver::kinect::default_rounding_bound_mm(want[x]);
        beyond_bound += error > bound + 1e-9;
        worst_mm = std::max(worst_mm, error);
        worst_ratio = std::max(worst_ratio, error / bound);
        ++compared;
      }
    }
    ++n;
  }
  CHECK(status == SourceStatus::kEndOfStream);
  CHECK(n == kFrames);
  CHECK(invalid_mismatch == 0);
  CHECK(beyond_bound == 0);
  CHECK(compared > static_cast<int64_t>(kFrames) * 200000);
  std::printf("fakenect replay: %d frames, %lld depth pixels compared, max |error| %.1f mm, max error/bound %.3f\n", n,
              static_cast<long long>(compared), worst_mm, worst_ratio);
  const FreenectStats stats = source->stats();
  CHECK(stats.fakenect);
  CHECK_FALSE(stats.device_registration);
  CHECK(stats.frames == kFrames);
  CHECK(stats.unpaired_depth == 0);
  CHECK(stats.unpaired_color == 0);
  CHECK(stats.dropped == 0);
  CHECK(stats.sequence_gaps == 0);
  CHECK(source->read(frame) == SourceStatus::kEndOfStream);  // and stays ended
  source.reset();
  // fakenect's replay position is process-wide: a second replay is refused, not silently empty.
  CHECK_THROWS_WITH(open_source("freenect"), Catch::Contains("fakenect already replayed its dump in this process"));
}

TEST_CASE("fakenect: the tracker's node error on the replay is within 1 mm of the same scene through tum:",
          "[freenect]") {
  require_fakenect();
  const auto scene = make_scene();
  const fs::path tum = temp_dir("fakenect_vs_tum_tum");
  synthetic::write_tum(scene, tum.string());
  use_dump(write_dump(scene, "fakenect_vs_tum_dump"));
  int tum_frames = 0, quantised_frames = 0, freenect_frames = 0;
  const offline::Evaluation via_tum = track_and_score("tum:" + tum.string(), scene, &tum_frames);
  const offline::Evaluation via_freenect = track_and_score("freenect", scene, &freenect_frames);
  // The same tum: folder with its depth quantised as the Kinect's 11-bit disparity quantises it.
  quantise_tum_depth(tum);
  const offline::Evaluation via_tum_11bit = track_and_score("tum:" + tum.string(), scene, &quantised_frames);
  CHECK(tum_frames == kFrames);
  CHECK(quantised_frames == kFrames);
  CHECK(freenect_frames == kFrames);
  REQUIRE(via_tum.matched_frames >= 40);
  CHECK(via_freenect.matched_frames == via_tum.matched_frames);
  CHECK(via_tum_11bit.matched_frames == via_tum.matched_frames);
  const double vs_11bit = std::abs(via_freenect.node.mean - via_tum_11bit.node.mean);
  const double vs_plain = std::abs(via_freenect.node.mean - via_tum.node.mean);
  std::printf(
      "tracker node error over %d frames: tum %.3f mm, tum with 11-bit depth %.3f mm, freenect (fakenect) %.3f mm;"
      " freenect - tum(11-bit) %.3f mm, freenect - tum %.3f mm\n",
      via_freenect.matched_frames, via_tum.node.mean * 1e3, via_tum_11bit.node.mean * 1e3, via_freenect.node.mean * 1e3,
      vs_11bit * 1e3, vs_plain * 1e3);
  INFO("tum " << via_tum.node.mean * 1e3 << " mm, tum 11-bit " << via_tum_11bit.node.mean * 1e3 << " mm, freenect "
              << via_freenect.node.mean * 1e3 << " mm");
  // The source path itself (pairing, raw -> mm, intrinsics, clock) adds nothing measurable to the
  // same depth through tum: (0.02 mm measured; the rest is the host-time frame clock).
  CHECK(vs_11bit <= 0.001);
  // Against tum:'s full-precision depth the replay also carries the 11-bit quantisation (|a| z^2
  // per raw step: 3-7 mm over the scene's 1-1.5 m): 1.07 mm measured, just over 1 mm; bounded at 1.5 mm.
  CHECK(vs_plain <= 0.0015);
  CHECK(via_freenect.node.mean < 0.005);  // and the tracker's own target
}

TEST_CASE("fakenect: an unset, empty or corrupt dump folder is refused before fakenect sees it", "[freenect]") {
  require_fakenect();
  // fakenect itself calls exit(1) on each of these (unset variable, no INDEX.txt, a missing file)
  // and would read a truncated image past its end: this process surviving shows the check ran first.
  REQUIRE(unsetenv("FAKENECT_PATH") == 0);
  expect_fatal("FAKENECT_PATH is not set");
  const fs::path dir = temp_dir("fakenect_corrupt");
  use_dump(dir / "missing");
  expect_fatal("fakenect dump '" + (dir / "missing").string() + "': not a directory");
  use_dump(dir);
  expect_fatal("fakenect dump '" + dir.string() + "': no INDEX.txt");
  std::ofstream(dir / "INDEX.txt").close();
  expect_fatal("INDEX.txt is empty");
  std::ofstream(dir / "INDEX.txt") << "r-1.000000-60000000.ppm\nd-1.000000-60000000.pgm\n";
  expect_fatal("INDEX.txt:1: cannot open 'r-1.000000-60000000.ppm'");
  std::ofstream(dir / "r-1.000000-60000000.ppm", std::ios::binary) << "P6 640 480 255\n" << std::string(921600, '\x40');
  std::ofstream(dir / "d-1.000000-60000000.pgm", std::ios::binary) << "P5 640 480 65535\n" << std::string(1234, '\0');
  expect_fatal("INDEX.txt:2: 'd-1.000000-60000000.pgm' holds 1234 bytes after its header, expected 614400");
  // Mended, the same folder streams its one frame and ends.
  std::ofstream(dir / "d-1.000000-60000000.pgm", std::ios::binary) << "P5 640 480 65535\n"
                                                                   << std::string(614400, '\x03');
  auto source = open_source("freenect");
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
  CHECK(frame.depth_mm.at<uint16_t>(0, 0) == driver::kinect::default_mm_from_raw(0x0303));
  CHECK(frame.bgr.at<cv::Vec3b>(0, 0) == cv::Vec3b(0x40, 0x40, 0x40));
  CHECK(frame.intrinsics.fx == 525.0);  // no camera_info.yaml: the nominal Kinect v1 colour camera
  CHECK(source->read(frame) == SourceStatus::kEndOfStream);
}

TEST_CASE("fakenect: a camera_info YAML in SourceOptions gives the intrinsics, a bad one is refused", "[freenect]") {
  require_fakenect();
  const auto scene = make_scene();
  use_dump(write_dump(scene, "fakenect_camera_info"));
  const fs::path yaml = temp_dir("fakenect_camera_info_yaml") / "kinect.yaml";
  SourceOptions options;
  options.camera_info_path = yaml.string();
  std::ofstream(yaml) << "image_width: 320\nimage_height: 240\ncamera_matrix: {data: [300,0,160,0,300,120,0,0,1]}\n";
  CHECK_THROWS_WITH(open_source("freenect", options),
                    Catch::Contains(yaml.string() + ": image 320x240, but the Kinect's colour grid is 640x480"));
  std::ofstream(yaml) << "image_width: 640\n";
  CHECK_THROWS_WITH(open_source("freenect", options), Catch::Contains(yaml.string() + ": missing image_height"));
  std::ofstream(yaml) << "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [580,0,314,0,581,242,0,0,1]}\n"
                         "distortion_coefficients: {data: [0.1, -0.2, 0, 0, 0]}\n";
  auto source = open_source("freenect", options);
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
  CHECK(frame.intrinsics.fx == 580);
  CHECK(frame.intrinsics.cy == 242);
  CHECK(frame.intrinsics.distortion[1] == -0.2);
}

TEST_CASE("fakenect: ropetrack record --source freenect writes an lcmlog that replays the 60 frames", "[freenect]") {
  require_fakenect();
  const auto scene = make_scene();
  const fs::path dump = write_dump(scene, "fakenect_record_dump");
  const fs::path dir = temp_dir("fakenect_record");
  const fs::path log = dir / "kinect.lcmlog";
  svc_test::Child child({svc_test::ropetrack_path(), "record", "--source", "freenect", "--out", log.string()},
                        {"LD_LIBRARY_PATH=" + std::string(ROPETRACK_FAKENECT_DIR), "FAKENECT_PATH=" + dump.string()},
                        dir / "out", dir / "err");
  const auto status = child.wait_exit(60s);
  REQUIRE(status);
  INFO(svc_test::read_text(dir / "err"));
  CHECK(svc_test::exit_code(*status) == 0);
  CHECK(svc_test::read_text(dir / "out").find("recorded 60 frames to " + log.string()) != std::string::npos);
  LcmLogSource replay(log.string(), SourceOptions{});
  RgbdFrame frame;
  int n = 0;
  while (replay.read(frame) == SourceStatus::kFrame) {
    CHECK(frame.sequence == n);
    ++n;
  }
  CHECK(n == kFrames);

  // And back: the recording as a fakenect dump (--format fakenect) is the same dump, byte for byte
  // in every image (depth went raw -> mm -> raw: exact where a raw step is wider than 1 mm, which
  // is all of the scene's depths).
  const fs::path redump = dir / "redump";
  svc_test::Child again({svc_test::ropetrack_path(), "record", "--source", "lcmlog:" + log.string(), "--format",
                         "fakenect", "--out", redump.string()},
                        {}, dir / "out2", dir / "err2");
  const auto status2 = again.wait_exit(60s);
  REQUIRE(status2);
  INFO(svc_test::read_text(dir / "err2"));
  CHECK(svc_test::exit_code(*status2) == 0);
  const FakenectDumpInfo info = check_fakenect_dump(redump.string());
  CHECK(info.depth_frames == kFrames);
  CHECK(info.color_frames == kFrames);
  const auto original = lines_of(dump / "INDEX.txt"), copy = lines_of(redump / "INDEX.txt");
  REQUIRE(original.size() == copy.size());
  int differing = 0;
  for (size_t i = 0; i < original.size(); ++i) {
    CHECK(original[i].front() == copy[i].front());  // r / d in the same order
    differing += svc_test::read_text(dump / original[i]) != svc_test::read_text(redump / copy[i]);
  }
  CHECK(differing == 0);
}

TEST_CASE("fakenect: ropetrackd tracks `freenect` end to end over LCM", "[freenect]") {
  require_fakenect();
  const auto scene = make_scene();
  const fs::path dump = write_dump(scene, "fakenect_daemon_dump");
  const auto dir = svc_test::make_temp_dir("freenect");
  std::ofstream(dir / "c.yaml") << "daemon:\n  source: freenect\n  status_period_s: 0.2\n";
  const fs::path log = dir / "out.lcmlog";
  svc_test::Child child({svc_test::ropetrackd_path(), "--config", (dir / "c.yaml").string(), "--lcm-url",
                         "file://" + log.string() + "?mode=w"},
                        {"LD_LIBRARY_PATH=" + std::string(ROPETRACK_FAKENECT_DIR), "FAKENECT_PATH=" + dump.string()},
                        dir / "out", dir / "err");
  const auto status = child.wait_exit(120s);  // the dump ends: exit 0
  REQUIRE(status);
  INFO(svc_test::read_text(dir / "err"));
  CHECK(svc_test::exit_code(*status) == 0);
  const auto events = svc_test::read_lcm_log(log);
  const auto states = svc_test::decode_channel<rope_state_t>(events, "ROPETRACK_ROPE_STATE");
  REQUIRE(static_cast<int>(states.size()) == kFrames);  // a replay: not one frame dropped
  std::vector<double> errors;
  for (size_t i = 0; i < states.size(); ++i) {
    const auto& m = states[i];
    CHECK(m.sequence == static_cast<int64_t>(i));
    const auto truth = scene.render(static_cast<int>(m.sequence)).truth;
    if (m.num_nodes == 0 || !truth.rope_present) continue;
    Eigen::MatrixX3d n(m.num_nodes, 3);
    for (int j = 0; j < m.num_nodes; ++j) n.row(j) << m.positions[j][0], m.positions[j][1], m.positions[j][2];
    const Eigen::MatrixX3d r = registration::resample_equal_arc_length(n, static_cast<int>(truth.nodes.rows()));
    errors.push_back(std::min((r - truth.nodes).rowwise().norm().mean(),
                              (r.colwise().reverse() - truth.nodes).rowwise().norm().mean()));
  }
  REQUIRE(errors.size() >= 40);
  double mean = 0;
  for (double e : errors) mean += e / static_cast<double>(errors.size());
  std::printf("ropetrackd on freenect (fakenect): %zu states, mean node error %.3f mm over %zu frames\n", states.size(),
              mean * 1e3, errors.size());
  CHECK(mean < 0.005);
  const auto statuses = svc_test::decode_channel<tracker_status_t>(events, "ROPETRACK_STATUS");
  REQUIRE_FALSE(statuses.empty());
  CHECK(statuses.back().source_uri == "freenect");
  CHECK(statuses.back().frames_tracked == kFrames);
  CHECK(statuses.back().frames_dropped == 0);
  fs::remove_all(dir);
}

namespace {
// True once the file holds `text` (polled: the child writes it), false after `timeout`.
bool file_shows(const fs::path& path, const std::string& text, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (svc_test::read_text(path).find(text) != std::string::npos) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(20ms);  // the poll period, not a wait for the child
  }
}

// A dump of two pairs at t = 1000 s, then two at t = 1600 s: fakenect sleeps 600 s between.
fs::path write_dump_with_pause(const std::string& name) {
  const fs::path dir = temp_dir(name);
  std::ofstream index(dir / "INDEX.txt");
  for (const double t : {1000.0, 1000.033, 1600.0, 1600.033}) {
    char stamp[64];
    std::snprintf(stamp, sizeof stamp, "%.6f-%u", t, static_cast<unsigned>(std::llround(t * 60e6)) % 0xffffffffu);
    std::ofstream(dir / (std::string("r-") + stamp + ".ppm"), std::ios::binary) << "P6 640 480 255\n"
                                                                                << std::string(921600, '\x40');
    std::ofstream(dir / (std::string("d-") + stamp + ".pgm"), std::ios::binary) << "P5 640 480 65535\n"
                                                                                << std::string(614400, '\x03');
    index << "r-" << stamp << ".ppm\nd-" << stamp << ".pgm\n";
  }
  return dir;
}
}  // namespace

TEST_CASE("fakenect: INDEX.txt and its files must be regular files, and a long pause neither blocks a stop",
          "[freenect]") {
  // Issue 23, item 6: INDEX.txt linked to /dev/zero grew to 2 GB in 4 s, a FIFO blocked, and a
  // dump with a 600 s pause made fakenect sleep it while play and ropetrackd ignored SIGTERM.
  require_fakenect();
  const fs::path dir = temp_dir("fakenect_special");
  use_dump(dir);
  fs::create_symlink("/dev/zero", dir / "INDEX.txt");
  expect_fatal("INDEX.txt: not a regular file");
  fs::remove(dir / "INDEX.txt");
  REQUIRE(::mkfifo((dir / "INDEX.txt").c_str(), 0600) == 0);
  expect_fatal("INDEX.txt: not a regular file");  // read, it would block: this returning shows it was not
  fs::remove(dir / "INDEX.txt");
  std::ofstream(dir / "INDEX.txt") << "r-1.000000-60000000.ppm\nd-1.000000-60000000.pgm\n";
  REQUIRE(::mkfifo((dir / "r-1.000000-60000000.ppm").c_str(), 0600) == 0);
  expect_fatal("INDEX.txt:1: 'r-1.000000-60000000.ppm' is not a regular file");

  const fs::path paused = write_dump_with_pause("fakenect_pause");
  const std::vector<std::string> env{"LD_LIBRARY_PATH=" + std::string(ROPETRACK_FAKENECT_DIR),
                                     "FAKENECT_PATH=" + paused.string()};
  const auto out = svc_test::make_temp_dir("fakenect-pause");
  std::ofstream(out / "c.yaml") << "daemon:\n  source: freenect\n  lcm_url: memq://\n";
  struct Command {
    std::vector<std::string> argv;
    int exit_code;
  };
  for (const Command& c : {Command{{svc_test::ropetrack_path(), "play", "--source", "freenect"}, 128 + SIGTERM},
                           Command{{svc_test::ropetrackd_path(), "--config", (out / "c.yaml").string()}, 0}}) {
    INFO(c.argv[0]);
    svc_test::Child child(c.argv, env, out / "out", out / "err");
    REQUIRE(file_shows(out / "err", "INDEX.txt:5: a pause of 600.0 s before this record", 30s));
    child.signal(SIGTERM);
    const auto status = child.wait_exit(10s);
    INFO(svc_test::read_text(out / "err"));
    REQUIRE(status);
    CHECK(svc_test::exit_code(*status) == c.exit_code);
  }
  fs::remove_all(out);
}
