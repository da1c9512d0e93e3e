// grippers.txt (formats/gripper_file.hpp) and the gripper timeline (estimator/grippers.hpp): the
// robot's grippers as input (issue 24).
#include <catch2/catch.hpp>

#include "ropetrack/estimator/grippers.hpp"
#include "ropetrack/formats/gripper_file.hpp"

using ropetrack::formats::format_gripper_line;
using ropetrack::formats::parse_gripper_file;

using namespace ropetrack;

TEST_CASE("grippers.txt: lines with and without a quaternion, comments, and every fault named", "[formats][grippers]") {
  const auto samples = parse_gripper_file(
      "# timestamp id closed x y z [qx qy qz qw]\n"
      "1.000 0 0 0.1 0.2 1.0\n"
      "1.000 1 1 -0.1 0.2 1.1 0 0 0.7071068 0.7071068\n"
      "\n"
      "1.033 0 1 0.1 0.2 1.0\r\n",
      "grippers.txt");
  REQUIRE(samples.size() == 3);
  CHECK(samples[0].utime == 1000000);
  CHECK(samples[0].state.id == 0);
  CHECK_FALSE(samples[0].state.closed);
  CHECK(samples[0].state.orientation.isApprox(Eigen::Quaterniond::Identity()));
  CHECK(samples[1].state.closed);
  CHECK(samples[1].state.orientation.z() == Approx(0.7071068));
  CHECK(samples[2].utime == 1033000);
  // The writer's line reads back the same.
  const auto again = parse_gripper_file(format_gripper_line(samples[1]), "x");
  REQUIRE(again.size() == 1);
  CHECK(again[0].state.position.isApprox(samples[1].state.position));
  CHECK(again[0].state.orientation.isApprox(samples[1].state.orientation, 1e-6));

  const std::vector<std::pair<std::string, std::string>> bad{
      {"1 0 0 1 2\n", "g.txt:1: expected 'timestamp id closed x y z [qx qy qz qw]' (6 or 10 fields), got 5"},
      {"1 0 0 1 2 3 4 5 6 7 8 9\n", "got 11 or more"},
      {"1 0 2 1 2 3\n", "g.txt:1: closed '2' must be 0 or 1"},
      {"1 -1 0 1 2 3\n", "g.txt:1: id '-1' is not a whole number"},
      {"1 0.5 0 1 2 3\n", "id '0.5' is not a whole number"},
      {"1 0 0 nan 2 3\n", "field 4 'nan' is not a finite number"},
      {"1 0 0 1e308 2 3\n", "coordinate '1e308' is beyond 1000 m"},
      {"1 0 0 1 2 3 0 0 0 2\n", "the quaternion (qx qy qz qw) is not of unit length"},
      {"2 0 0 1 2 3\n1 0 0 1 2 3\n", "g.txt:2: timestamp '1' is before the previous line's"},
      {"1 0 0 1 2 3\n1 0 1 1 2 3\n", "g.txt:2: gripper 0 is given twice at time 1"},
      // Found by the fuzzer: times are kept in µs, so these are one time.
      {"1000.000 1 1 1 2 3\n1000.0000001 1 1 1 2 3\n", "g.txt:2: gripper 1 is given twice at time 1000.0000001"},
      {std::string("1 0 0 1\0 2 3\n", 13), "field 4 '1\\x00' is not a finite number"},
  };
  for (const auto& [text, expected] : bad) {
    INFO(text);
    CHECK_THROWS_WITH(parse_gripper_file(text, "g.txt"), Catch::Contains(expected));
  }
}

TEST_CASE("gripper timeline: interpolated between samples, held briefly, absent when stale", "[grippers]") {
  GripperTimeline timeline;
  GripperSample a, b;
  a.utime = 1000000;
  a.state.position = Eigen::Vector3d(0, 0, 1);
  b.utime = 1100000;
  b.state.position = Eigen::Vector3d(0.1, 0, 1);
  b.state.closed = true;
  REQUIRE(timeline.add(a) == GripperTimeline::Added::kAdded);
  REQUIRE(timeline.add(b) == GripperTimeline::Added::kAdded);
  auto at = timeline.at(1050000);
  REQUIRE(at.size() == 1);
  CHECK(at[0].position.x() == Approx(0.05));
  CHECK_FALSE(at[0].closed);  // the earlier sample's: not closed before it is said
  CHECK(timeline.at(1100000)[0].closed);
  CHECK(timeline.at(1190000).size() == 1);  // held 90 ms after the last
  CHECK(timeline.at(1210000).empty());  // 110 ms: stale, absent
  CHECK(timeline.at(950000).empty());  // before the first sample: not known yet

  // A gap longer than twice the age between two samples: absent in its middle.
  GripperSample c = b;
  c.utime = 2000000;
  REQUIRE(timeline.add(c) == GripperTimeline::Added::kAdded);
  CHECK(timeline.at(1500000).empty());

  // Refused: out of order, not finite, not unit, from the future, too many grippers.
  CHECK(timeline.add(a) == GripperTimeline::Added::kOutOfOrder);
  GripperSample nan = c;
  nan.utime = 3000000;
  nan.state.position.x() = std::nan("");
  CHECK(timeline.add(nan) == GripperTimeline::Added::kNotFinite);
  GripperSample skew = c;
  skew.utime = 3000000;
  skew.state.orientation = Eigen::Quaterniond(2, 0, 0, 0);
  CHECK(timeline.add(skew) == GripperTimeline::Added::kNotFinite);
  GripperSample future = c;
  future.utime = 9000000;
  CHECK(timeline.add(future, /*now_utime=*/3000000) == GripperTimeline::Added::kFuture);
  for (int id = 1; id < 8; ++id) {
    GripperSample other = a;
    other.state.id = id;
    CHECK(timeline.add(other) == GripperTimeline::Added::kAdded);
  }
  GripperSample ninth = a;
  ninth.state.id = 99;
  CHECK(timeline.add(ninth) == GripperTimeline::Added::kTooManyGrippers);
  CHECK(timeline.grippers() == 8);
}
