#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "ropetrack/formats/point_file.hpp"

using ropetrack::formats::parse_point_text;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse_point_text(text, "f.txt");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("xyz text point files", "[registration][point_file]") {
  const Eigen::MatrixX3d p = parse_point_text("# a comment\n1 2 3\n\n4.5,5e-1,-6  # trailing\n\t7 8 9\r\n", "f.txt");
  REQUIRE(p.rows() == 3);
  CHECK(p.row(0) == Eigen::RowVector3d(1, 2, 3));
  CHECK(p.row(1) == Eigen::RowVector3d(4.5, 0.5, -6));
  CHECK(p.row(2) == Eigen::RowVector3d(7, 8, 9));
  CHECK(std::isnan(parse_point_text("nan 1 2\n", "f")(0, 0)));
  CHECK(parse_point_text("", "f").rows() == 0);
  CHECK(error_of("1 2 3\n1 2\n") == "f.txt:2: expected 3 numbers (x y z), got 2 fields");
  CHECK(error_of("1 2 3\n1 2 x\n") == "f.txt:2: 'x' is not a number");
  CHECK(error_of("1 2 3 4\n").find("f.txt:1:") == 0);
}

TEST_CASE("xyz round trip is exact", "[registration][point_file]") {
  Eigen::MatrixX3d p(3, 3);
  p << 0.1, 1.0 / 3.0, -2e-17, M_PI, std::sqrt(2.0), 1e300, -0.0, 5e-324, 123456.789;
  std::ostringstream out;
  ropetrack::formats::write_xyz(out, p);
  CHECK(parse_point_text(out.str(), "x") == p);
}

TEST_CASE("PLY ASCII point files", "[registration][point_file]") {
  const std::string ply =
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n1 2 3 255\n4 5 6 0\n3 0 1 1\n";
  const Eigen::MatrixX3d p = parse_point_text(ply, "a.ply");
  REQUIRE(p.rows() == 2);
  CHECK(p.row(1) == Eigen::RowVector3d(4, 5, 6));
  // y before x is fine.
  CHECK(parse_point_text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nproperty float x\n"
                         "property float z\nend_header\n1 2 3\n",
                         "b.ply")
            .row(0) == Eigen::RowVector3d(2, 1, 3));
  CHECK(error_of("ply\nformat binary_little_endian 1.0\nend_header\n").find("only ASCII PLY") != std::string::npos);
  CHECK(error_of("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "end_header\n1 2 3\n4 5 6\n") == "f.txt:9: file ends after 2 of 3 vertex lines");
  CHECK(error_of("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                 "end_header\n1 2\n") == "f.txt:8: expected 3 values, got 2");
}

TEST_CASE("PCD ASCII point files", "[registration][point_file]") {
  const std::string pcd =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\n"
      "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
      "0.1 0.2 0.3 4.2e6\nnan nan nan 0\n";
  const Eigen::MatrixX3d p = parse_point_text(pcd, "c.pcd");
  REQUIRE(p.rows() == 2);
  CHECK(p.row(0) == Eigen::RowVector3d(0.1, 0.2, 0.3));
  CHECK(std::isnan(p(1, 2)));
  CHECK(error_of("VERSION 0.7\nFIELDS x y z\nPOINTS 1\nDATA binary\n").find("f.txt:4: only DATA ascii") == 0);
  CHECK(error_of("VERSION 0.7\nFIELDS x y z\nPOINTS 2\nDATA ascii\n1 2 3\n") ==
        "f.txt:5: POINTS says 2 but the data has 1");
  CHECK(error_of("VERSION 0.7\nFIELDS x y\nDATA ascii\n1 2\n").find("lacks x, y or z") != std::string::npos);
}

TEST_CASE("read_point_file names a missing file", "[registration][point_file]") {
  CHECK_THROWS_WITH(ropetrack::formats::read_point_file("/nonexistent/points.xyz"),
                    "/nonexistent/points.xyz: cannot open");
  const std::string path = std::string(ROPETRACK_BINARY_DIR) + "/point_file_test.xyz";
  std::ofstream(path) << "1 2 3\n";
  CHECK(ropetrack::formats::read_point_file(path).rows() == 1);
}

TEST_CASE("point files: a NUL inside a number is an error that shows it", "[registration][point_file]") {
  // strtod stops at the NUL: "1\0x" used to read as 1, and the message was cut at the NUL.
  CHECK_THROWS_WITH(parse_point_text(std::string("0 1\0x 2\n", 8), "f.xyz"), "f.xyz:1: '1\\x00x' is not a number");
  CHECK_THROWS_WITH(ropetrack::formats::read_point_file("/"), "/: is a directory, expected a file");
}
