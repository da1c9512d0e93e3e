// `ropetrack accuracy --family`: which frames are scored, the seed range, evaluate_track's
// `scored` mask, and the run over scenes: ordered by seed and the same for any number of jobs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "ropetrack/offline/evaluation.hpp"
#include "ropetrack/offline/family_accuracy.hpp"

using ropetrack::formats::TrackFrame;

using namespace ropetrack;
using namespace ropetrack::offline;

namespace {
// 30 frames of a straight 1 m rope along x at z = 1 m (camera frame), moving 1 cm a frame along y.
std::vector<TrackFrame> line_track(double dy = 0.0) {
  std::vector<TrackFrame> frames;
  for (int i = 0; i < 30; ++i) {
    Eigen::MatrixX3d nodes(50, 3);
    for (int k = 0; k < 50; ++k) nodes.row(k) << k / 49.0 - 0.5, 0.01 * i + dy, 1.0;
    frames.push_back({1000.0 + i / 30.0, nodes});
  }
  return frames;
}
}  // namespace

TEST_CASE("family accuracy: frames 90 % hidden or out of view and the 15 after are not scored", "[accuracy]") {
  const int bg = 10;
  std::vector<bool> present(60, true);
  std::vector<double> occluded(60, 0.0);
  for (int i = 0; i < bg; ++i) present[i] = false;  // the background frames: not "reappearing"
  for (int i = 20; i < 25; ++i) occluded[i] = 0.95;
  occluded[25] = 0.89;  // below 90 %: seen again
  for (int i = 45; i < 47; ++i) present[i] = false;  // out of view
  const std::vector<bool> scored = scored_frames(present, occluded, bg);
  REQUIRE(scored.size() == 60);
  for (int i = 0; i < 60; ++i) {
    INFO("frame " << i);
    const bool hidden_or_after = (i >= 20 && i < 25 + 15) || (i >= 45 && i < 47 + 15);
    CHECK(scored[i] == (i >= bg && !hidden_or_after));
  }
  CHECK(scored[bg]);  // the first frame with the rope
  CHECK_FALSE(scored[39]);  // the 15th after the cover
  CHECK(scored[40]);  // the 16th
}

TEST_CASE("family accuracy: a seed range is A-B or one seed, else refused naming it", "[accuracy]") {
  CHECK(parse_seed_range("21-70") == std::pair<unsigned, unsigned>{21, 70});
  CHECK(parse_seed_range("7") == std::pair<unsigned, unsigned>{7, 7});
  CHECK(parse_seed_range("0-4294967295") == std::pair<unsigned, unsigned>{0, 4294967295u});
  for (const char* bad : {"5-2", "a-b", "1-", "-3", "", "1-2-3", "1--2", "4294967296", " 1-2"})
    CHECK_THROWS_WITH(parse_seed_range(bad), Catch::Contains(std::string("--seeds '") + bad + "'"));
}

TEST_CASE("family accuracy: evaluate_track leaves unscored frames out but keeps their segment", "[accuracy][eval]") {
  const std::vector<TrackFrame> truth = line_track();
  std::vector<TrackFrame> track = truth;
  // 3 cm off in frames 10-14, and turned around in frames 12-13: all inside the unscored span.
  for (int i = 10; i < 15; ++i) track[static_cast<size_t>(i)].nodes.col(2).array() += 0.03;
  for (int i = 12; i < 14; ++i)
    track[static_cast<size_t>(i)].nodes = track[static_cast<size_t>(i)].nodes.colwise().reverse().eval();
  std::vector<bool> scored(30, true);
  for (int i = 8; i < 16; ++i) scored[static_cast<size_t>(i)] = false;
  const Evaluation all = evaluate_track(truth, track);
  const Evaluation part = evaluate_track(truth, track, {}, scored);
  CHECK(all.matched_frames == 30);
  CHECK(all.order_flips == 2);
  CHECK(all.node.max > 0.02);
  CHECK(part.matched_frames == 22);
  CHECK(part.excluded_frames == 8);
  CHECK(part.order_flips == 0);
  CHECK(part.node.max < 1e-9);
  CHECK(part.segments == 1);
  CHECK(part.timestamps.front() == truth[0].timestamp);
  CHECK(part.timestamps[8] == truth[16].timestamp);
  // An empty mask scores everything, as before.
  const Evaluation none = evaluate_track(truth, track, {}, {});
  CHECK(none.matched_frames == all.matched_frames);
  CHECK(none.node.mean == all.node.mean);
  CHECK(none.excluded_frames == 0);
  // A track that starts inside the unscored span takes its ordering from its first scored frame.
  std::vector<TrackFrame> reversed_early = truth;
  for (int i = 0; i < 10; ++i)
    reversed_early[static_cast<size_t>(i)].nodes =
        reversed_early[static_cast<size_t>(i)].nodes.colwise().reverse().eval();
  std::vector<bool> late(30, true);
  for (int i = 0; i < 10; ++i) late[static_cast<size_t>(i)] = false;
  const Evaluation from_late = evaluate_track(truth, reversed_early, {}, late);
  CHECK_FALSE(from_late.reversed);
  CHECK(from_late.order_flips == 0);
  CHECK(from_late.node.max < 1e-9);
}

TEST_CASE("family accuracy: scenes are tracked in order of family and seed, the same for any number of jobs",
          "[accuracy]") {
  FamilyRunOptions options;
  options.families = {"push", "still"};
  options.first_seed = 3;
  options.last_seed = 4;
  options.max_frames = 40;  // the start of each scene: enough to track, fast
  options.jobs = 1;
  const std::vector<FamilySceneScore> one = run_family_scenes(options);
  options.jobs = 2;
  options.per_frame = true;
  const std::vector<FamilySceneScore> two = run_family_scenes(options);
  REQUIRE(one.size() == 4);
  CHECK(one[0].family == "push");
  CHECK(one[0].seed == 3);
  CHECK(one[1].seed == 4);
  CHECK(one[3].family == "still");
  for (const FamilySceneScore& s : one) {
    CHECK(s.frames == 40);
    CHECK(s.ev.matched_frames > 20);
    CHECK(s.rope_radius >= 0.003);
    CHECK(s.description.rfind("family " + s.family + ", seed " + std::to_string(s.seed), 0) == 0);
    CHECK(s.worst_frame >= 10);
    CHECK(s.worst_error == Approx(s.ev.node.max));
  }
  // Per frame, when asked: every frame, the background without a state, the scored frames with one.
  CHECK(one[0].per_frame.empty());
  for (const FamilySceneScore& s : two) {
    REQUIRE(s.per_frame.size() == 40);
    for (const FamilyFrame& f : s.per_frame) {
      INFO(s.family << " " << s.seed << " frame " << f.frame);
      CHECK(f.frame == &f - s.per_frame.data());
      if (f.frame < s.background_frames) {
        CHECK(f.status == 0);
        CHECK(f.error == -1);
        CHECK_FALSE(f.scored);
      }
      if (f.error >= 0) {
        CHECK(f.present);
        CHECK(f.registered_error >= 0);
        CHECK(f.speed >= 0);
      }
    }
  }
  // A broken promise is a scored frame published TRACKING or OCCLUDED over 50 mm off: the same
  // count from the per-frame errors.
  for (const FamilySceneScore& s : two) {
    int broken = 0;
    for (const FamilyFrame& f : s.per_frame)
      broken += f.scored && (f.status == 2 || f.status == 3) && f.error > kBrokenPromiseError;
    CHECK(s.broken_promises == broken);
  }
  const std::string frames = per_frame_table(two);
  CHECK(frames.find("\n| push | 3 | 0 | CAPTURING_BACKGROUND | 0.00 | background | — |") != std::string::npos);
  CHECK(std::count(frames.begin(), frames.end(), '\n') == 2 + 4 * 40);
  CHECK(family_table(one) == family_table(two));
  CHECK(per_scene_table(one) == per_scene_table(two));
  const std::string table = family_table(one);
  CHECK(table.rfind("| family | seeds |", 0) == 0);
  CHECK(table.find("\n| push | 3-4 |") != std::string::npos);
  CHECK(table.find("\n| still | 3-4 |") != std::string::npos);
  CHECK(per_scene_table(one).find("\n| still | 4 |") != std::string::npos);
  options.families = {"nope"};
  CHECK_THROWS_WITH(run_family_scenes(options), Catch::Contains("unknown scene family 'nope'"));
}
