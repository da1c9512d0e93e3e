#include <sys/stat.h>

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/driver/tum_source.hpp"
#include "ropetrack/synthetic/scene.hpp"

using namespace ropetrack;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::path(ROPETRACK_BINARY_DIR) / "test-data" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
}  // namespace

TEST_CASE("tum: a synthetic scene written as TUM reads back bit-exact", "[driver][tum]") {
  synthetic::SceneOptions options;
  const auto scene = synthetic::Scene::make("static", options);
  const fs::path dir = temp_dir("tum_static");
  synthetic::write_tum(scene, dir.string());
  auto source = open_source("tum:" + dir.string());
  CHECK_FALSE(source->is_live());
  RgbdFrame frame;
  int n = 0;
  while (source->read(frame) == SourceStatus::kFrame) {
    if (n % 25 == 0) {
      const auto expected = scene.render(n).frame;
      CHECK(frame.utime == expected.utime);
      CHECK(cv::countNonZero(frame.depth_mm != expected.depth_mm) == 0);
      cv::Mat diff;
      cv::absdiff(frame.bgr, expected.bgr, diff);
      CHECK(cv::countNonZero(diff.reshape(1)) == 0);
      CHECK(frame.intrinsics.fx == expected.intrinsics.fx);
    }
    ++n;
  }
  CHECK(n == scene.frame_count());
}

TEST_CASE("tum: bad folders and files are refused with the path", "[driver][tum]") {
  CHECK_THROWS_WITH(open_source("tum:/nonexistent"), Catch::Contains("not a directory"));
  const fs::path dir = temp_dir("tum_bad");
  CHECK_THROWS_WITH(open_source("tum:" + dir.string()), Catch::Contains("camera.yaml: cannot open"));
  CHECK_THROWS_WITH(parse_tum_index("# x\n1.0 rgb/a.png extra\n", "rgb.txt"), "rgb.txt:2: unexpected third field 'extra'");
  CHECK_THROWS_WITH(parse_tum_index("abc rgb/a.png\n", "rgb.txt"), "rgb.txt:1: bad timestamp 'abc'");
  CHECK_THROWS_WITH(parse_tum_index("1.0\n", "rgb.txt"), "rgb.txt:1: expected 'timestamp file'");
  CHECK_THROWS_WITH(parse_tum_index("2.0 a.png\n1.0 b.png\n", "rgb.txt"), "rgb.txt:2: timestamps go backwards");
  CHECK_THROWS_WITH(parse_tum_index("1.0 ../../etc/passwd\n", "rgb.txt"), Catch::Contains("relative path inside the folder"));
  CHECK(parse_tum_index("", "rgb.txt").empty());
  CHECK_THROWS_WITH(parse_tum_camera_yaml("image_width: 640\n", "camera.yaml"), "camera.yaml: missing image_height");
  CHECK_THROWS_WITH(parse_tum_camera_yaml("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [1,2,3]}\n", "camera.yaml"),
                    "camera.yaml: camera_matrix.data: expected 9 numbers, got 3");
  CHECK_THROWS_WITH(parse_tum_camera_yaml("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0,320,0,525,240,0,0,1]}\ndepth_scale: -1\n", "camera.yaml"),
                    "camera.yaml: depth_scale must be a positive number");
  CHECK_THROWS_WITH(parse_tum_camera_yaml("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [.nan,0,320,0,525,240,0,0,1]}\n", "camera.yaml"),
                    Catch::Contains("NaN"));
  const auto cam = parse_tum_camera_yaml("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0,320,0,525,240,0,0,1]}\n", "camera.yaml");
  CHECK(cam.depth_scale == 5000.0);  // TUM's default

  // Index files pointing at missing images: the pairs are skipped and counted, not fatal.
  write(dir / "camera.yaml", "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0,320,0,525,240,0,0,1]}\n");
  write(dir / "rgb.txt", "1.0 rgb/1.png\n");
  write(dir / "depth.txt", "1.001 depth/1.png\n");
  TumSource source(dir.string(), {});
  RgbdFrame f;
  CHECK(source.read(f) == SourceStatus::kEndOfStream);
  CHECK(source.skipped() == 1);
  // No pairs within 20 ms.
  write(dir / "depth.txt", "1.5 depth/1.png\n");
  CHECK_THROWS_WITH(TumSource(dir.string(), {}), Catch::Contains("no colour/depth pairs"));
}

TEST_CASE("unknown source schemes are refused", "[driver]") {
  CHECK_THROWS_WITH(open_source("foo:bar"), Catch::Contains("unknown scheme 'foo'"));
  CHECK_THROWS_WITH(open_source("synthetic:nope"), Catch::Contains("synthetic:nope"));
  CHECK_THROWS_WITH(open_source("lcmlog:/nonexistent.lcmlog"), Catch::Contains("not a file"));
}

TEST_CASE("tum: index files are read with bounds and named when they cannot be", "[sources]") {
  const auto dir = std::filesystem::temp_directory_path() / "ropetrack-tum-bounds";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "camera.yaml") << "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [525, 0, 320, 0, 525, 240, 0, 0, 1]\n";
  std::ofstream(dir / "depth.txt") << "1.0 depth/a.png\n";
  // rgb.txt a directory, then a FIFO (never read: it would block), then a BOM and a huge time.
  std::filesystem::create_directories(dir / "rgb.txt");
  CHECK_THROWS_WITH(open_source("tum:" + dir.string()), Catch::Contains("rgb.txt: is a directory, expected a file"));
  std::filesystem::remove(dir / "rgb.txt");
  REQUIRE(::mkfifo((dir / "rgb.txt").c_str(), 0600) == 0);
  CHECK_THROWS_WITH(open_source("tum:" + dir.string()), Catch::Contains("rgb.txt: not a regular file"));
  std::filesystem::remove(dir / "rgb.txt");
  CHECK(parse_tum_index("\xEF\xBB\xBF" "1.0 rgb/a.png\n", "rgb.txt").size() == 1);
  CHECK_THROWS_WITH(parse_tum_index("1e300 rgb/a.png\n", "rgb.txt"), Catch::Contains("is beyond"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("a bare path is recognised by its extension or its rgb.txt", "[driver]") {
  CHECK(SourceUri::parse("/data/session.oni").scheme == "oni");
  CHECK(SourceUri::parse("/data/session.oni").rest == "/data/session.oni");
  CHECK(SourceUri::parse("rec/Session.ONI").scheme == "oni");
  CHECK(SourceUri::parse("out.lcmlog").scheme == "lcmlog");
  CHECK(SourceUri::parse("out.lcmlog").rest == "out.lcmlog");
  const fs::path dir = temp_dir("bare_tum");
  CHECK(SourceUri::parse(dir.string()).scheme != "tum");  // a folder without rgb.txt
  write(dir / "rgb.txt", "");
  CHECK(SourceUri::parse(dir.string()).scheme == "tum");
  CHECK(SourceUri::parse(dir.string()).rest == dir.string());
  // Schemes stay schemes, and unknown ones stay unknown.
  CHECK(SourceUri::parse("openni").scheme == "openni");
  CHECK(SourceUri::parse("lcmlog:x.oni").scheme == "lcmlog");
  CHECK(SourceUri::parse("foo:bar").scheme == "foo");
  // Opening one: the bare path is the same source as its URI.
  const auto scene = synthetic::Scene::make("static");
  const fs::path tum = temp_dir("bare_tum_scene");
  synthetic::write_tum(scene, tum.string());
  auto source = open_source(tum.string());
  RgbdFrame frame;
  REQUIRE(source->read(frame) == SourceStatus::kFrame);
  CHECK(source->uri() == "tum:" + tum.string());
  CHECK(source->length() == scene.frame_count());
  CHECK_THROWS_WITH(open_source((tum / "missing.lcmlog").string()), Catch::Contains("source 'lcmlog:"));
}
