#include <catch2/catch.hpp>

#include <sstream>

#include "ropetrack/formats/text_track.hpp"

using ropetrack::formats::read_track;
using ropetrack::formats::read_track_file;
using ropetrack::formats::write_track_line;

using namespace ropetrack;

TEST_CASE("text track round trip and errors", "[driver][track]") {
  Eigen::MatrixX3d nodes(3, 3);
  nodes << 0.1, 0.2, 1.0, 1.0 / 3.0, -0.25, 1.1, 0.7, 0.0, 0.9;
  std::stringstream s;
  write_track_line(s, 1000.033333, nodes);
  write_track_line(s, 1000.066667, nodes * 2);
  const auto frames = read_track(s, "t");
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].nodes == nodes);  // exact: max_digits10
  CHECK(frames[1].nodes == nodes * 2);
  CHECK(frames[0].timestamp == Approx(1000.033333).epsilon(1e-12));
  std::stringstream bad1("1.0 0 0\n");
  CHECK_THROWS_WITH(read_track(bad1, "t"), "t:1: expected a timestamp and 3 coordinates per node, got 3 numbers");
  std::stringstream bad2("1.0 0 0 x\n");
  CHECK_THROWS_WITH(read_track(bad2, "t"), Catch::Contains("t:1: not a number"));
  std::stringstream bad3("1.0 0 0 1\n2.0 0 0 1 0 0 2\n");
  CHECK_THROWS_WITH(read_track(bad3, "t"), "t:2: 2 nodes, but earlier lines have 1");
  std::stringstream bad4("1.0 nan 0 1\n");
  CHECK_THROWS_WITH(read_track(bad4, "t"), Catch::Contains("NaN"));
  std::stringstream comments("# header\n\n1.0 0 0 1\n");
  CHECK(read_track(comments, "t").size() == 1);
  CHECK_THROWS_WITH(read_track_file("/nonexistent/track.txt"), "/nonexistent/track.txt: cannot open track file");
}

TEST_CASE("text track refuses absurd coordinates and unsorted or repeated times", "[driver][track]") {
  std::stringstream huge("1.0 0 0 1\n2.0 1e308 0 1\n");
  CHECK_THROWS_WITH(read_track(huge, "t"), "t:2: coordinate 1e+308 is beyond 1000 m");
  std::stringstream negative("1.0 0 -2000 1\n");
  CHECK_THROWS_WITH(read_track(negative, "t"), "t:1: coordinate -2000 is beyond 1000 m");
  std::stringstream backwards("2.0 0 0 1\n1.0 0 0 1\n");
  CHECK_THROWS_WITH(read_track(backwards, "t"), Catch::StartsWith("t:2: timestamp 1 is before the previous line's 2"));
  std::stringstream repeated("1.5 0 0 1\n1.5 0 0 1\n");
  CHECK_THROWS_WITH(read_track(repeated, "t"),
                    Catch::StartsWith("t:2: timestamp 1.5 is the same as the previous line's 1.5"));
  std::stringstream edge("1.0 1000 -1000 0\n2.0 0 0 0\n");  // the limit itself is accepted
  CHECK(read_track(edge, "t").size() == 2);
}

TEST_CASE("text track quotes a bad field with its control bytes escaped", "[driver][track]") {
  std::stringstream nul(std::string("1.0 0 0\0x 1\n", 12));
  CHECK_THROWS_WITH(read_track(nul, "t"), "t:1: not a number: '0\\x00x'");
}
