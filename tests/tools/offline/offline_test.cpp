// play → log/track, export, eval: deterministic files, consistent formats.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <opencv2/videoio.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/rgbd_frame_t.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "ropetrack/offline/evaluation.hpp"
#include "ropetrack/offline/overlay.hpp"
#include "ropetrack/offline/playback.hpp"
#include "ropetrack/offline/progress_line.hpp"
#include "ropetrack/driver/source_factory.hpp"

using ropetrack::driver::open_source;
using ropetrack::formats::read_track_file;
using ropetrack::formats::TrackFrame;
using ropetrack::formats::utime_to_seconds;

using namespace ropetrack;
using namespace ropetrack::offline;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::path(ROPETRACK_BINARY_DIR) / "test-data" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
}  // namespace

TEST_CASE("play is deterministic and export reproduces its track", "[tools][play]") {
  const fs::path dir = temp_dir("play");
  PlaybackOptions o;
  o.max_frames = 60;
  for (const char* run : {"a", "b"}) {
    o.out_log = (dir / (std::string(run) + ".lcmlog")).string();
    o.out_track = (dir / (std::string(run) + ".txt")).string();
    const auto summary = run_playback("synthetic:static", tracker::TrackerConfig{}, o);
    CHECK(summary.frames == 60);
    CHECK(summary.status_counts[static_cast<size_t>(tracker::TrackingStatus::kCapturingBackground)] == 10);
  }
  // Each output on its own.
  PlaybackOptions log_only;
  log_only.max_frames = 20;
  log_only.out_log = (dir / "only.lcmlog").string();
  CHECK(run_playback("synthetic:static", tracker::TrackerConfig{}, log_only).frames == 20);
  PlaybackOptions track_only;
  track_only.max_frames = 20;
  track_only.out_track = (dir / "only.txt").string();
  CHECK(run_playback("synthetic:static", tracker::TrackerConfig{}, track_only).frames == 20);

  const std::string log_a = slurp(dir / "a.lcmlog");
  CHECK(log_a.size() > 1000);
  CHECK(log_a == slurp(dir / "b.lcmlog"));
  CHECK(slurp(dir / "a.txt") == slurp(dir / "b.txt"));

  const std::string cmd = std::string(ROPETRACK_TOOL) + " export " + (dir / "a.lcmlog").string() + " --track " +
                          (dir / "exported.txt").string() + " 2>/dev/null";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto played = read_track_file((dir / "a.txt").string());
  const auto exported = read_track_file((dir / "exported.txt").string());
  REQUIRE(played.size() == exported.size());
  for (size_t i = 0; i < played.size(); ++i) {
    CHECK(played[i].timestamp == exported[i].timestamp);
    CHECK(played[i].nodes == exported[i].nodes);
  }
  const std::string csv = std::string(ROPETRACK_TOOL) + " export " + (dir / "a.lcmlog").string() + " --csv " +
                          (dir / "a.csv").string() + " 2>/dev/null";
  REQUIRE(std::system(csv.c_str()) == 0);
  std::ifstream in(dir / "a.csv");
  std::string header;
  std::getline(in, header);
  CHECK(header == "timestamp,sequence,status,node,x,y,z,vx,vy,vz,visible");
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  CHECK(rows == static_cast<int>(played.size()) * static_cast<int>(played[0].nodes.rows()));
}

TEST_CASE("eval: the truth scores zero, a shifted and reversed track scores the shift", "[tools][eval]") {
  const auto scene = synthetic::Scene::make("static");
  std::vector<TrackFrame> truth, shifted;
  for (int i = scene.background_frames(); i < scene.background_frames() + 20; ++i) {
    const auto sf = scene.render(i);
    const double t = utime_to_seconds(sf.frame.utime);
    truth.push_back({t, sf.truth.nodes});
    Eigen::MatrixX3d s = resample_polyline(sf.truth.nodes, 37).colwise().reverse();
    s.col(2).array() += 0.004;
    shifted.push_back({t, s});
  }
  const auto self = evaluate_track(truth, truth);
  CHECK(self.matched_frames == 20);
  // Truth nodes are equally spaced along the smooth curve, not along their own polyline, so
  // re-sampling by polyline arc length moves them by a few µm.
  CHECK(self.node.max < 5e-5);
  CHECK(self.curve.max < 1e-12);
  CHECK(self.node.under_1cm == 1.0);
  const auto ev = evaluate_track(truth, shifted);
  CHECK(ev.reversed);
  CHECK(ev.node.mean == Approx(0.004).margin(3e-4));
  CHECK(ev.curve.mean == Approx(0.004).margin(3e-4));
  // A gap in the track (LOST) starts a segment, scored in its own ordering.
  std::vector<TrackFrame> gapped;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (i >= 8 && i < 12) continue;  // 4 frames (0.13 s) without state
    gapped.push_back(
        {truth[i].timestamp, i < 8 ? truth[i].nodes : Eigen::MatrixX3d(truth[i].nodes.colwise().reverse())});
  }
  const auto seg = evaluate_track(truth, gapped);
  CHECK(seg.segments == 2);
  CHECK(seg.node.max < 5e-5);
  // Occluded subset.
  const auto occ = evaluate_track(truth, shifted, std::vector<double>(20, 0.5));
  CHECK(occ.node_occluded.frames == 20);
}

namespace {
// 20 frames of a 1 m rope lying on a circle of radius 0.4 m in the plane z = 1 m (camera frame),
// node k at arc length k/49 + shift, radius 0.4 m + offset.
std::vector<TrackFrame> arc_track(double shift, double offset = 0.0, double z_offset = 0.0) {
  std::vector<TrackFrame> frames;
  const double radius = 0.4;
  for (int i = 0; i < 20; ++i) {
    Eigen::MatrixX3d nodes(50, 3);
    for (int k = 0; k < 50; ++k) {
      const double angle = (k / 49.0 + shift) / radius + 0.01 * i;  // the rope turns slowly
      nodes.row(k) << (radius + offset) * std::cos(angle), (radius + offset) * std::sin(angle), 1.0 + z_offset;
    }
    frames.push_back({1000.0 + i / 30.0, nodes});
  }
  return frames;
}
}  // namespace

TEST_CASE("eval: order flips count frames whose node order turned around", "[tools][eval]") {
  const auto truth = arc_track(0.0);
  // Right for 10 frames, then reversed without a gap: 10 flips, each scored as it is.
  std::vector<TrackFrame> turning = truth;
  for (size_t i = 10; i < turning.size(); ++i) turning[i].nodes = turning[i].nodes.colwise().reverse().eval();
  const auto ev = evaluate_track(truth, turning);
  CHECK(ev.matched_frames == 20);
  CHECK(ev.segments == 1);
  CHECK_FALSE(ev.reversed);
  CHECK(ev.order_flips == 10);
  REQUIRE(ev.flipped.size() == 20);
  for (size_t i = 0; i < 20; ++i) CHECK(ev.flipped[i] == (i >= 10));
  CHECK(ev.node_error[5] < 1e-9);
  CHECK(ev.node_error[15] > 0.2);
  // Reversed from the first frame on: the evaluation reverses it, no flip.
  std::vector<TrackFrame> reversed = truth;
  for (auto& f : reversed) f.nodes = f.nodes.colwise().reverse().eval();
  const auto all = evaluate_track(truth, reversed);
  CHECK(all.reversed);
  CHECK(all.order_flips == 0);
  CHECK(all.node.max < 1e-9);
  // A re-initialisation (after a gap) that turns the order around flips every frame after it,
  // though each is scored in its segment's ordering.
  std::vector<TrackFrame> gapped;
  for (size_t i = 0; i < 20; ++i)
    if (i < 8 || i >= 12) gapped.push_back(i < 8 ? truth[i] : reversed[i]);
  const auto seg = evaluate_track(truth, gapped);
  CHECK(seg.segments == 2);
  CHECK(seg.order_flips == 8);
  CHECK(seg.node.max < 1e-9);
  // Reversed from the start and reversed again at the re-initialisation: the second segment flips.
  std::vector<TrackFrame> back;
  for (size_t i = 0; i < 20; ++i)
    if (i < 8 || i >= 12) back.push_back(i < 8 ? reversed[i] : truth[i]);
  CHECK(evaluate_track(truth, back).order_flips == 8);
  // A re-initialisation that keeps the order: no flip.
  std::vector<TrackFrame> kept;
  for (size_t i = 0; i < 20; ++i)
    if (i < 8 || i >= 12) kept.push_back(truth[i]);
  CHECK(evaluate_track(truth, kept).order_flips == 0);
  // The truth itself never flips.
  CHECK(evaluate_track(truth, truth).order_flips == 0);
}

TEST_CASE("eval: slip along the rope is the tangential part of the node error", "[tools][eval]") {
  const auto truth = arc_track(0.0);
  SECTION("a track shifted along the rope slips by the shift") {
    for (double shift : {0.01, -0.01, 0.03}) {
      const auto ev = evaluate_track(truth, arc_track(shift));
      INFO("shift " << shift);
      REQUIRE(ev.slip_along.size() == 20);
      for (double v : ev.slip_along) CHECK(v == Approx(shift).epsilon(0.01));
      CHECK(ev.slip.mean == Approx(std::abs(shift)).epsilon(0.01));
      CHECK(ev.slip.frames == 20);
      CHECK(ev.node.mean == Approx(std::abs(shift)).epsilon(0.01));  // all of the node error is slip
      CHECK(ev.order_flips == 0);
    }
  }
  SECTION("a track offset across the rope does not slip") {
    const auto ev = evaluate_track(truth, arc_track(0.0, 0.005));
    CHECK(ev.node.mean == Approx(0.005).epsilon(1e-6));
    CHECK(ev.slip.max < 1e-4);
    const auto up = evaluate_track(truth, arc_track(0.0, 0.0, 0.004));
    CHECK(up.node.mean == Approx(0.004).epsilon(1e-6));
    CHECK(up.slip.max < 1e-12);
  }
  SECTION("shifted and offset: the slip is the shift") {
    const auto ev = evaluate_track(truth, arc_track(0.02, 0.006, 0.003));
    CHECK(ev.slip.mean == Approx(0.02).epsilon(0.03));
    CHECK(ev.node.mean > 0.02);
  }
}

TEST_CASE("export skips a hostile message in a log instead of allocating what it asks for", "[tools][export]") {
  // A rope_state_t whose num_nodes says 2^31 - 1: LCM's generated decode would size four arrays
  // by it (tens of GB) before noticing the message is 1 kB; the export decodes through the
  // bounded path, counts it and carries on.
  const fs::path dir = temp_dir("export_hostile");
  ropetrack::rope_state_t s{};
  s.frame_name = "camera_optical";
  s.num_nodes = 2;
  s.positions.assign(2, {0.1, 0.2, 0.3});
  s.velocities.assign(2, {0, 0, 0});
  s.registered_positions.assign(2, {0, 0, 0});
  s.visible.assign(2, 1);
  std::vector<uint8_t> good(static_cast<size_t>(s.getEncodedSize()));
  REQUIRE(s.encode(good.data(), 0, static_cast<int>(good.size())) == static_cast<int>(good.size()));
  std::vector<uint8_t> hostile = good;
  s.utime = 1000000;  // the last state a second later: a text track is in time order (no repeated time)
  std::vector<uint8_t> later(static_cast<size_t>(s.getEncodedSize()));
  REQUIRE(s.encode(later.data(), 0, static_cast<int>(later.size())) == static_cast<int>(later.size()));
  // fingerprint 8, utime/publish_utime/sequence 24, frame_name 4 + 15, status 1, rope_length 8.
  const size_t num_nodes_at = 8 + 24 + 4 + s.frame_name.size() + 1 + 1 + 8;
  REQUIRE(hostile[num_nodes_at + 3] == 2);  // big-endian int32 2
  hostile[num_nodes_at] = 0x7f;
  hostile[num_nodes_at + 1] = hostile[num_nodes_at + 2] = hostile[num_nodes_at + 3] = 0xff;
  {
    lcm::LogFile log((dir / "in.lcmlog").string(), "w");
    REQUIRE(log.good());
    int64_t n = 0;
    for (auto* data : {&good, &hostile, &later}) {
      lcm::LogEvent e{};
      e.eventnum = n;
      e.timestamp = 1000 + n++;
      e.channel = "ROPETRACK_ROPE_STATE";
      e.datalen = static_cast<int32_t>(data->size());
      e.data = data->data();
      REQUIRE(log.writeEvent(&e) == 0);
    }
  }
  const std::string cmd = std::string(ROPETRACK_TOOL) + " export " + (dir / "in.lcmlog").string() + " --track " +
                          (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  CHECK(read_track_file((dir / "out.txt").string()).size() == 2);
  CHECK(slurp(dir / "err.txt").find("1 malformed messages skipped") != std::string::npos);
}

namespace {
/// An lcmlog of the synthetic scene's frames with these sequence numbers (frame i = the scene's i),
/// stamped as the scene stamps them or, with `period_us`, every `period_us` from 5 s.
fs::path frame_log(const fs::path& dir, const std::vector<int>& sequences, int64_t period_us = 0) {
  const auto scene = synthetic::Scene::make("static");
  const fs::path path = dir / "frames.lcmlog";
  lcm::LogFile log(path.string(), "w");
  REQUIRE(log.good());
  int64_t n = 0;
  for (const int i : sequences) {
    RgbdFrame frame = scene.render(i).frame;
    frame.sequence = i;
    if (period_us > 0) frame.utime = 5000000 + i * period_us;
    const rgbd_frame_t msg = wire::to_lcm(frame);
    std::vector<uint8_t> data(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(data.data(), 0, static_cast<int>(data.size()));
    lcm::LogEvent e{};
    e.eventnum = n++;
    e.timestamp = frame.utime;
    e.channel = "ROPETRACK_FRAME";
    e.datalen = static_cast<int32_t>(data.size());
    e.data = data.data();
    REQUIRE(log.writeEvent(&e) == 0);
  }
  return path;
}
}  // namespace

TEST_CASE("play of an lcmlog says which frame message it skipped, and does not call it a lost frame", "[tools][play]") {
  // Issue 23: a frame message that does not decode was skipped silently, and the gap it left was
  // blamed on the camera, the daemon's queue or lcm-logger.
  const fs::path dir = temp_dir("play_broken_frame");
  const fs::path log = frame_log(dir, {0, 1, 2, 3, 4, 5});
  {
    // Event 3's fingerprint, the first byte of its data, flipped: the message no longer decodes.
    std::fstream f(log, std::ios::in | std::ios::out | std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    size_t pos = 0;
    for (int event = 0; event < 3; ++event) {
      const auto be32 = [&](size_t at) {
        return (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at])) << 24) |
               (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 1])) << 16) |
               (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 2])) << 8) | static_cast<uint8_t>(bytes[at + 3]);
      };
      pos += 28 + be32(pos + 20) + be32(pos + 24);
    }
    const size_t fingerprint = pos + 28 + std::string("ROPETRACK_FRAME").size();
    f.seekp(static_cast<std::streamoff>(fingerprint));
    f.put(static_cast<char>(bytes[fingerprint] ^ 0xFF));
  }
  const std::string cmd = std::string(ROPETRACK_TOOL) + " play --quiet --source lcmlog:" + log.string() + " > " +
                          (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::string err = slurp(dir / "err.txt");
  INFO(err);
  CHECK(err.find("frame message skipped: " + log.string() +
                 ": event 3 on ROPETRACK_FRAME: rgbd_frame_t does not decode: "
                 "wrong fingerprint") != std::string::npos);
  CHECK(err.find("frames the source skipped as unreadable (its 1 source events) leave gaps") != std::string::npos);
  CHECK(err.find("the log lacks frames the source made") == std::string::npos);
}

TEST_CASE("play of an lcmlog counts the gaps in the frame sequence numbers and warns in one line", "[tools][play]") {
  const fs::path dir = temp_dir("play_gaps");
  const fs::path log = frame_log(dir, {0, 1, 2, 3, 6, 7, 8, 10, 11});
  const auto summary = run_playback("lcmlog:" + log.string(), tracker::TrackerConfig{}, PlaybackOptions{});
  CHECK(summary.frames == 9);
  CHECK(summary.sequence_gaps == 2);
  CHECK(summary.sequence_missing == 3);
  CHECK(summary.first_gap_after == 3);
  CHECK(summary.first_gap_next == 6);
  const std::string cmd = std::string(ROPETRACK_TOOL) + " play --quiet --source lcmlog:" + log.string() + " > " +
                          (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::string err = slurp(dir / "err.txt");
  INFO(err);
  CHECK(err.find("warning: lcmlog:" + log.string() +
                 ": 2 gaps in the frame sequence numbers (3 frames missing), the first after frame 3 (next 6)") == 0);
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);  // one line

  // A complete log: no warning.
  const fs::path whole = frame_log(temp_dir("play_no_gaps"), {0, 1, 2, 3, 4});
  CHECK(run_playback("lcmlog:" + whole.string(), tracker::TrackerConfig{}, PlaybackOptions{}).sequence_gaps == 0);
  const std::string cmd2 = std::string(ROPETRACK_TOOL) + " play --quiet --source lcmlog:" + whole.string() + " > " +
                           (dir / "out2.txt").string() + " 2> " + (dir / "err2.txt").string();
  REQUIRE(std::system(cmd2.c_str()) == 0);
  CHECK(slurp(dir / "err2.txt").find("gap") == std::string::npos);
}

namespace {
/// Runs the tool with `args`; returns its exit status and puts stdout + stderr in `output`.
int tool(const std::string& args, const fs::path& dir, std::string* output) {
  const std::string cmd = std::string(ROPETRACK_TOOL) + " " + args + " > " + (dir / "tool.out").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  *output = slurp(dir / "tool.out");
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST_CASE("file sources know their length and the progress line shows done/total with fps and ETA", "[tools][play]") {
  const fs::path dir = temp_dir("progress");
  const fs::path log = frame_log(dir, {0, 1, 2, 3, 4, 5, 6});
  CHECK(open_source("lcmlog:" + log.string())->length() == 7);
  CHECK(open_source("synthetic:static")->length() == synthetic::Scene::make("static").frame_count());
  CHECK(format_progress("lcmlog:a.lcmlog", 50, 200, 2.0, "TRACKING") ==
        "lcmlog:a.lcmlog: 50/200 frames (25 %), 25.0 fps, ETA 0:06, TRACKING");
  CHECK(format_progress("tum:d", 30, 9030, 1.0, "OCCLUDED") ==
        "tum:d: 30/9030 frames (0 %), 30.0 fps, ETA 5:00, OCCLUDED");
  CHECK(format_progress("openni", 10, -1, 0.5, "LOST") == "openni: 10 frames, 20.0 fps, LOST");
}

TEST_CASE("view: the video is H.264 (or says it is not) at the frames' own rate", "[tools][view]") {
  const fs::path dir = temp_dir("view_rate");
  const fs::path frames =
      frame_log(dir, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19}, 80000);  // 12.5 Hz
  std::string out;
  REQUIRE(tool("play --quiet --source lcmlog:" + frames.string() + " --out-log " + (dir / "states.lcmlog").string(),
               dir, &out) == 0);
  const fs::path video = dir / "view.mp4";
  REQUIRE(tool("view --source lcmlog:" + frames.string() + " --log " + (dir / "states.lcmlog").string() + " --out " +
                   video.string(),
               dir, &out) == 0);
  INFO(out);
  cv::VideoCapture capture(video.string());
  REQUIRE(capture.isOpened());
  CHECK(capture.get(cv::CAP_PROP_FPS) == Approx(12.5).epsilon(0.01));
  int decoded = 0;
  for (cv::Mat image; capture.read(image);) ++decoded;
  CHECK(decoded == 20);
  const int fourcc = static_cast<int>(capture.get(cv::CAP_PROP_FOURCC));
  const std::string codec{static_cast<char>(fourcc & 0xff), static_cast<char>((fourcc >> 8) & 0xff),
                          static_cast<char>((fourcc >> 16) & 0xff), static_cast<char>((fourcc >> 24) & 0xff)};
  if (out.find("cannot write H.264") == std::string::npos) {
    CHECK((codec == "avc1" || codec == "h264" || codec == "H264"));
    CHECK_THAT(out, Catch::Contains("(H.264, 12.5 fps from the frames' timestamps)"));
  } else {
    CHECK(codec == "mp4v");  // the one-line fallback was said
  }
}

TEST_CASE("view: no matching frame or a text track as --log or a wrong prefix exits 1 with the reason",
          "[tools][view]") {
  const fs::path dir = temp_dir("view_errors");
  std::string out;
  REQUIRE(tool("play --quiet --source synthetic:static --max-frames 20 --out-log " + (dir / "states.lcmlog").string() +
                   " --out-track " + (dir / "track.txt").string(),
               dir, &out) == 0);
  // Frames of another source: same images, other times.
  const fs::path other = frame_log(dir, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19}, 40000);
  CHECK(tool("view --source lcmlog:" + other.string() + " --log " + (dir / "states.lcmlog").string() + " --out " +
                 (dir / "png").string(),
             dir, &out) == 1);
  CHECK_THAT(out, Catch::Contains("no frame of lcmlog:" + other.string() + " has a state in " +
                                  (dir / "states.lcmlog").string()));
  CHECK(tool("view --source lcmlog:" + other.string() + " --log " + (dir / "states.lcmlog").string() + " --out " +
                 (dir / "none.mp4").string(),
             dir, &out) == 1);
  CHECK_FALSE(fs::exists(dir / "none.mp4"));
  CHECK(
      tool("view --source synthetic:static --log " + (dir / "track.txt").string() + " --out " + (dir / "png2").string(),
           dir, &out) == 1);
  CHECK_THAT(out,
             Catch::Contains((dir / "track.txt").string() + ": is a text track") && Catch::Contains("not an LCM log"));
  CHECK(tool("view --source synthetic:static --log " + (dir / "states.lcmlog").string() +
                 " --channel-prefix OTHER --out " + (dir / "png3").string(),
             dir, &out) == 1);
  CHECK_THAT(out, Catch::Contains("no OTHER_ROPE_STATE or OTHER_CLOUD message"));
  // The matching source: exit 0, one PNG a frame.
  CHECK(tool("view --source synthetic:static --log " + (dir / "states.lcmlog").string() + " --out " +
                 (dir / "png4").string(),
             dir, &out) == 0);
  CHECK_THAT(out, Catch::Contains("with a logged state"));
}

TEST_CASE("overlay: node 0 and the last node are marked and nodes contrast with the points with a legend and the time",
          "[tools][view]") {
  const auto scene = synthetic::Scene::make("static");
  const auto sf = scene.render(20);
  OverlayInput in;
  in.nodes = sf.truth.nodes;
  in.node_visible.assign(static_cast<size_t>(in.nodes.rows()), 1);
  in.node_visible[25] = 0;
  in.status = "TRACKING";
  const cv::Mat plain = draw_overlay(sf.frame, in);
  in.frame = 20;
  in.time = 0.667;
  const cv::Mat img = draw_overlay(sf.frame, in);
  auto at = [&](const cv::Mat& m, int node) {
    const Eigen::Vector2d px = sf.frame.intrinsics.project(sf.truth.nodes.row(node).transpose());
    return m.at<cv::Vec3b>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())));
  };
  auto is = [](const cv::Vec3b& got, const cv::Scalar& want) {
    return std::abs(got[0] - want[0]) < 40 && std::abs(got[1] - want[1]) < 40 && std::abs(got[2] - want[2]) < 40;
  };
  CHECK(is(at(img, 0), overlay_colors::kFirst));
  CHECK(is(at(img, static_cast<int>(in.nodes.rows()) - 1), overlay_colors::kLast));
  // The node colour is far from the cloud's cyan (in every channel sum).
  const cv::Scalar node = overlay_colors::kNode, cyan = overlay_colors::kObserved;
  CHECK(std::abs(node[0] - cyan[0]) + std::abs(node[1] - cyan[1]) + std::abs(node[2] - cyan[2]) > 300);
  // The legend darkens the bottom-left corner; frame and time add text under the status.
  const cv::Rect corner(8, img.rows - 90, 100, 80);
  CHECK(cv::mean(img(corner))[1] < cv::mean(sf.frame.bgr(corner))[1]);
  const cv::Rect when(10, 32, 200, 18);
  CHECK(cv::countNonZero(cv::Mat(cv::abs(img(when) - plain(when))).reshape(1)) > 50);

  // A closed gripper on node 10: a filled green disc at it; an open one 20 cm off: a ring only.
  RgbdFrame with = sf.frame;
  GripperState closed, open;
  closed.id = 0;
  closed.closed = true;
  closed.position = sf.truth.nodes.row(10).transpose();
  open.id = 1;
  open.position = closed.position + Eigen::Vector3d(0.2, 0, 0);
  with.grippers = {closed, open};
  const cv::Mat grippers = draw_overlay(with, in);
  auto pixel = [&](const cv::Mat& m, const Eigen::Vector3d& p) {
    const Eigen::Vector2d px = sf.frame.intrinsics.project(p);
    return m.at<cv::Vec3b>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())));
  };
  CHECK(is(pixel(grippers, closed.position), overlay_colors::kGripper));
  CHECK_FALSE(is(pixel(grippers, open.position), overlay_colors::kGripper));  // the ring's inside is the image
  const Eigen::Vector2d ring = sf.frame.intrinsics.project(open.position) + Eigen::Vector2d(8, 0);  // the ring's radius
  CHECK(is(grippers.at<cv::Vec3b>(static_cast<int>(std::lround(ring.y())), static_cast<int>(std::lround(ring.x()))),
           overlay_colors::kGripper));
}

TEST_CASE("write errors carry the errno text", "[tools]") {
  const fs::path dir = temp_dir("write_errno");
  {
    std::ofstream cloud(dir / "cloud.xyz");
    for (int i = 0; i < 400; ++i) cloud << i * 0.0025 << " " << 0.01 * std::sin(i * 0.02) << " 1\n";
  }
  std::string out;
  CHECK(tool("register --cloud " + (dir / "cloud.xyz").string() + " --num-nodes 5 -o " +
                 (dir / "no_dir" / "n.xyz").string(),
             dir, &out) != 0);
  CHECK_THAT(out, Catch::Contains("n.xyz: cannot open for writing: No such file or directory"));
  fs::create_directories(dir / "demo" / "summary.json");  // a folder where the demo writes a file
  CHECK(tool("demo --scene static --overlay-every 0 --out " + (dir / "demo").string(), dir, &out) == 1);
  CHECK_THAT(out, Catch::Contains("summary.json: cannot open for writing: Is a directory"));
  CHECK(fs::exists(dir / "demo" / "groundtruth_occlusion.txt"));
}

TEST_CASE("demo writes the occlusion truth and summary.json and eval on its folder counts occluded frames",
          "[tools][demo]") {
  const fs::path dir = temp_dir("demo_outputs");
  std::string out;
  REQUIRE(tool("demo --scene arm_over --overlay-every 100 --out " + dir.string(), dir, &out) == 0);
  INFO(out);
  for (const char* name :
       {"track.txt", "groundtruth.txt", "groundtruth_occlusion.txt", "summary.json", "overlay_000.png"}) {
    CHECK(fs::exists(dir / name));
  }
  const std::string json = slurp(dir / "summary.json");
  CHECK_THAT(json, Catch::Contains("\"scene\": \"arm_over\"") && Catch::Contains("\"frames\": 240") &&
                       Catch::Contains("\"CAPTURING_BACKGROUND\": 10") &&
                       Catch::Contains("\"node_occluded\": {\"frames\": "));
  CHECK(std::count(json.begin(), json.end(), '{') == std::count(json.begin(), json.end(), '}'));
  // The occlusion file lines up with the truth: one line per truth frame, 51 node flags each.
  const auto truth = read_track_file((dir / "groundtruth.txt").string());
  const auto occlusion = read_occlusion_file((dir / "groundtruth_occlusion.txt").string());
  REQUIRE(occlusion.size() == truth.size());
  CHECK(occlusion.front().first == Approx(truth.front().timestamp));
  CHECK(std::count_if(occlusion.begin(), occlusion.end(), [](const auto& o) { return o.second > 0.3; }) > 30);
  REQUIRE(tool("eval --truth " + (dir / "groundtruth.txt").string() + " --track " + (dir / "track.txt").string() +
                   " --json",
               dir, &out) == 0);
  CHECK(out.find("no occlusion data") == std::string::npos);
  CHECK(out.find("\"node_occluded\": {\"frames\": 0,") == std::string::npos);
  // Without the occlusion file eval says why its occluded rows are empty.
  fs::remove(dir / "groundtruth_occlusion.txt");
  REQUIRE(tool("eval --truth " + (dir / "groundtruth.txt").string() + " --track " + (dir / "track.txt").string(), dir,
               &out) == 0);
  CHECK_THAT(out, Catch::Contains("warning: no occlusion data"));
}

TEST_CASE("progress line: each redraw erases the rest of the line and fits the terminal", "[offline]") {
  using ropetrack::offline::ProgressLine;
  CHECK(ProgressLine::render("TRACKING", 80) == "\rTRACKING\x1b[K");
  // Cut one column short of the width (a wrapped line could not be redrawn in place) ...
  CHECK(ProgressLine::render("0123456789", 6) == "\r01234\x1b[K");
  // ... and never inside a UTF-8 sequence ("é" is two bytes).
  CHECK(ProgressLine::render("abc\xc3\xa9xyz", 5) == "\rabc\x1b[K");
  // Not a terminal (a pipe): nothing is written.
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  {
    ProgressLine line(true, fds[1]);
    CHECK_FALSE(line.on());
    line.update("x", true);
    line.finish();
  }
  ::close(fds[1]);
  char c;
  CHECK(::read(fds[0], &c, 1) == 0);
  ::close(fds[0]);
}
