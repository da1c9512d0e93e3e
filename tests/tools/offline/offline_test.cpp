// play → log/track, export, eval: deterministic files, consistent formats.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "ropetrack/offline/evaluation.hpp"
#include "ropetrack/offline/playback.hpp"

using namespace ropetrack;
using namespace ropetrack::tools;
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
  // A gap in the track (LOST) starts a segment whose ordering is decided again.
  std::vector<TrackFrame> gapped;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (i >= 8 && i < 12) continue;  // 4 frames (0.13 s) without state
    gapped.push_back({truth[i].timestamp, i < 8 ? truth[i].nodes : Eigen::MatrixX3d(truth[i].nodes.colwise().reverse())});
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
  // After a gap (a re-initialisation) the ordering is decided again: no flip either.
  std::vector<TrackFrame> gapped;
  for (size_t i = 0; i < 20; ++i)
    if (i < 8 || i >= 12) gapped.push_back(i < 8 ? truth[i] : reversed[i]);
  const auto seg = evaluate_track(truth, gapped);
  CHECK(seg.segments == 2);
  CHECK(seg.order_flips == 0);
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
