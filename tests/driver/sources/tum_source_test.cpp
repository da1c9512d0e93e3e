#include <sys/stat.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include <opencv2/imgcodecs.hpp>

#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/driver/tum_source.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/wire/lcm_log.hpp"

using ropetrack::driver::open_source;
using ropetrack::driver::SourceEvent;
using ropetrack::driver::SourceStatus;
using ropetrack::driver::SourceUri;
using ropetrack::driver::TumSource;
using ropetrack::formats::parse_tum_camera_yaml;
using ropetrack::formats::parse_tum_index;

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
  CHECK_THROWS_WITH(parse_tum_index("# x\n1.0 rgb/a.png extra\n", "rgb.txt"),
                    "rgb.txt:2: unexpected third field 'extra'");
  CHECK_THROWS_WITH(parse_tum_index("abc rgb/a.png\n", "rgb.txt"), "rgb.txt:1: bad timestamp 'abc'");
  CHECK_THROWS_WITH(parse_tum_index("1.0\n", "rgb.txt"), "rgb.txt:1: expected 'timestamp file'");
  CHECK_THROWS_WITH(parse_tum_index("2.0 a.png\n1.0 b.png\n", "rgb.txt"), "rgb.txt:2: timestamps go backwards");
  CHECK_THROWS_WITH(parse_tum_index("1.0 ../../etc/passwd\n", "rgb.txt"),
                    Catch::Contains("relative path inside the folder"));
  CHECK(parse_tum_index("", "rgb.txt").empty());
  CHECK_THROWS_WITH(parse_tum_camera_yaml("image_width: 640\n", "camera.yaml"), "camera.yaml: missing image_height");
  CHECK_THROWS_WITH(
      parse_tum_camera_yaml("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [1,2,3]}\n", "camera.yaml"),
      "camera.yaml: camera_matrix.data: expected 9 numbers, got 3");
  CHECK_THROWS_WITH(
      parse_tum_camera_yaml(
          "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0,320,0,525,240,0,0,1]}\ndepth_scale: -1\n",
          "camera.yaml"),
      "camera.yaml: depth_scale must be a positive number");
  CHECK_THROWS_WITH(
      parse_tum_camera_yaml(
          "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [.nan,0,320,0,525,240,0,0,1]}\n", "camera.yaml"),
      Catch::Contains("NaN"));
  const auto cam = parse_tum_camera_yaml(
      "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0,320,0,525,240,0,0,1]}\n", "camera.yaml");
  CHECK(cam.depth_scale == 5000.0);  // TUM's default

  // Index files pointing at missing images: the pairs are skipped and counted, not fatal.
  write(dir / "camera.yaml",
        "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0,320,0,525,240,0,0,1]}\n");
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
  std::ofstream(dir / "camera.yaml")
      << "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [525, 0, 320, 0, 525, 240, 0, 0, 1]\n";
  std::ofstream(dir / "depth.txt") << "1.0 depth/a.png\n";
  // rgb.txt a directory, then a FIFO (never read: it would block), then a BOM and a huge time.
  std::filesystem::create_directories(dir / "rgb.txt");
  CHECK_THROWS_WITH(open_source("tum:" + dir.string()), Catch::Contains("rgb.txt: is a directory, expected a file"));
  std::filesystem::remove(dir / "rgb.txt");
  REQUIRE(::mkfifo((dir / "rgb.txt").c_str(), 0600) == 0);
  CHECK_THROWS_WITH(open_source("tum:" + dir.string()), Catch::Contains("rgb.txt: not a regular file"));
  std::filesystem::remove(dir / "rgb.txt");
  CHECK(parse_tum_index("\xEF\xBB\xBF"
                        "1.0 rgb/a.png\n",
                        "rgb.txt")
            .size() == 1);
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

namespace {
// A folder of `n` pairs at 30 Hz; camera.yaml says 4x3; every image made by `make(i, depth?)`.
fs::path image_folder(const std::string& name, int n, const std::function<void(const fs::path&, int, bool)>& make,
                      const std::string& camera_extra = "") {
  const fs::path dir = temp_dir(name);
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  write(dir / "camera.yaml",
        "image_width: 4\nimage_height: 3\ncamera_matrix: {data: [5, 0, 1.5, 0, 5, 1, 0, 0, 1]}\ndepth_scale: 1000\n" +
            camera_extra);
  std::string rgb, depth;
  for (int i = 0; i < n; ++i) {
    const std::string t = std::to_string(1.0 + i / 30.0);
    rgb += t + " rgb/" + std::to_string(i) + ".png\n";
    depth += t + " depth/" + std::to_string(i) + ".png\n";
    make(dir / "rgb" / (std::to_string(i) + ".png"), i, false);
    make(dir / "depth" / (std::to_string(i) + ".png"), i, true);
  }
  write(dir / "rgb.txt", rgb);
  write(dir / "depth.txt", depth);
  return dir;
}
void good_image(const fs::path& p, int /*i*/, bool depth, int width = 4, int height = 3) {
  REQUIRE(cv::imwrite(p.string(), depth ? cv::Mat(height, width, CV_16UC1, cv::Scalar(800))
                                        : cv::Mat(height, width, CV_8UC3, cv::Scalar(1, 2, 3))));
}
struct Read {
  int frames = 0;
  size_t skipped = 0;
  std::vector<SourceEvent> events;
};
Read read_all(const fs::path& dir) {
  TumSource source(dir.string(), {});
  Read r;
  RgbdFrame frame;
  for (;;) {
    const auto status = source.read(frame);
    for (auto& e : source.take_events()) r.events.push_back(e);
    if (status != SourceStatus::kFrame) break;
    ++r.frames;
  }
  r.skipped = source.skipped();
  return r;
}
}  // namespace

TEST_CASE("tum: skipped images are events that name the file and the reason", "[driver][tum]") {
  // Every depth image 8-bit: refused from its header, each pair named.
  auto r = read_all(image_folder("tum_depth8", 3, [](const fs::path& p, int, bool depth) {
    REQUIRE(cv::imwrite(p.string(),
                        depth ? cv::Mat(3, 4, CV_8UC1, cv::Scalar(80)) : cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
  }));
  CHECK(r.frames == 0);
  CHECK(r.skipped == 3);
  REQUIRE(r.events.size() == 3);
  CHECK(r.events[0].subject == "depth/0.png");
  CHECK(r.events[2].subject == "depth/2.png");
  CHECK(r.events[0].what == "depth image is 8-bit 1-channel PNG, expected a 16-bit 1-channel PNG: pair skipped");
  // A zero-byte colour image, a truncated depth image, a JPEG depth image; the other pairs read.
  r = read_all(image_folder("tum_broken", 5, [](const fs::path& p, int i, bool depth) {
    good_image(p, i, depth);
    if (i == 1 && !depth) write(p, "");
    if (i == 2 && depth) fs::resize_file(p, 40);
    if (i == 3 && depth) {
      std::vector<unsigned char> jpg;
      REQUIRE(cv::imencode(".jpg", cv::Mat(3, 4, CV_8UC1, cv::Scalar(80)), jpg));
      std::ofstream(p, std::ios::binary)
          .write(reinterpret_cast<const char*>(jpg.data()), static_cast<std::streamsize>(jpg.size()));
    }
  }));
  CHECK(r.frames == 2);
  CHECK(r.skipped == 3);
  REQUIRE(r.events.size() == 3);
  CHECK(r.events[0].text() == "rgb/1.png: colour image: empty file: pair skipped");
  CHECK(r.events[1].text() == "depth/2.png: cannot be decoded (truncated or corrupt): pair skipped");
  CHECK(r.events[2].text() ==
        "depth/3.png: depth image is 8-bit 1-channel JPEG, expected a 16-bit 1-channel PNG: pair skipped");
}

TEST_CASE("tum: image sizes are checked from the header before decoding and a size change is named", "[driver][tum]") {
  // Pair 1 is 8x6, pair 2 a PNG header claiming 20000x20000 (1.2 GB decoded) with no image data.
  auto r = read_all(image_folder("tum_sizes", 4, [](const fs::path& p, int i, bool depth) {
    if (i == 1) {
      good_image(p, i, depth, 8, 6);
    } else if (i == 2 && !depth) {
      std::string b = "\x89PNG\r\n\x1a\n";
      b += std::string("\0\0\0\x0dIHDR\0\0\x4e\x20\0\0\x4e\x20\x08\x02\0\0\0\0\0\0\0", 25);
      write(p, b);
    } else {
      good_image(p, i, depth);
    }
  }));
  CHECK(r.frames == 2);
  REQUIRE(r.events.size() == 2);
  CHECK(r.events[0].text() == "rgb/1.png: image size changed from 4x3 to 8x6, camera.yaml says 4x3: pair skipped");
  CHECK(r.events[1].text() ==
        "rgb/2.png: image size changed from 8x6 to 20000x20000, camera.yaml says 4x3: pair skipped");
}

TEST_CASE("tum: depth_scale out of range is refused and ignored calibration is said", "[driver][tum]") {
  const std::string base = "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0,320,0,525,240,0,0,1]}\n";
  CHECK_THROWS_WITH(parse_tum_camera_yaml(base + "depth_scale: 1e30\n", "camera.yaml"),
                    "camera.yaml: depth_scale 1e+30 is out of range [1, 100000] (depth units per metre)");
  CHECK_THROWS_WITH(parse_tum_camera_yaml(base + "depth_scale: 1e-30\n", "camera.yaml"),
                    "camera.yaml: depth_scale 1e-30 is out of range [1, 100000] (depth units per metre)");
  CHECK(parse_tum_camera_yaml(base + "depth_scale: 100000\n", "camera.yaml").warnings.empty());
  const auto cam = parse_tum_camera_yaml(
      "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0.5,320,0,525,240,0,0,1]}\n"
      "distortion_coefficients: {data: [0.1, 0, 0, 0, 0]}\n",
      "camera.yaml");
  REQUIRE(cam.warnings.size() == 2);
  CHECK(cam.warnings[0] == "distortion_coefficients are not zero and are ignored (the images are taken as rectified)");
  CHECK(cam.warnings[1] == "camera_matrix skew 0.5 is not zero and is ignored");
  // The source reports them as events of camera.yaml.
  const auto dir = image_folder(
      "tum_distortion", 1, [](const fs::path& p, int i, bool depth) { good_image(p, i, depth); },
      "distortion_coefficients: {data: [0, 0.2, 0, 0, 0]}\n");
  const auto r = read_all(dir);
  CHECK(r.frames == 1);
  REQUIRE(r.events.size() == 1);
  CHECK(r.events[0].subject == (dir / "camera.yaml").string());
  CHECK_THAT(r.events[0].what, Catch::StartsWith("distortion_coefficients are not zero"));
}

TEST_CASE("camera files: the shape is bounded before a node is built", "[driver][tum]") {
  // Issue 23, item 5: 4 million distortion numbers (8 MB, under the size cap) cost 1.98 GB once
  // loaded and were accepted. The lists and maps of a camera file are short.
  const std::string base = "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [525,0,320,0,525,240,0,0,1]}\n";
  std::string huge = base + "distortion_coefficients:\n  data: [0";
  for (int i = 1; i < 4000000; ++i) huge += ",0";
  huge += "]\n";
  CHECK_THROWS_WITH(parse_tum_camera_yaml(huge, "camera.yaml"),
                    Catch::StartsWith("camera.yaml: 'distortion_coefficients.data' has more than 16 entries"));
  CHECK_THROWS_WITH(parse_tum_camera_yaml(
                        base + "distortion_coefficients: {data: [0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]}\n", "camera.yaml"),
                    Catch::Contains("has more than 16 entries"));
  std::string deep = base + "x: ";
  for (int i = 0; i < 20; ++i) deep += "[";
  for (int i = 0; i < 20; ++i) deep += "]";
  CHECK_THROWS_WITH(parse_tum_camera_yaml(deep + "\n", "camera.yaml"), Catch::Contains("nests deeper than 8 levels"));
  std::string keys = base;
  for (int i = 0; i < 70; ++i) keys.append("k").append(std::to_string(i)).append(": 1\n");
  CHECK_THROWS_WITH(parse_tum_camera_yaml(keys, "camera.yaml"), "camera.yaml: the top level has more than 64 keys");
  CHECK_THROWS_WITH(parse_tum_camera_yaml(base + "---\n" + base, "camera.yaml"),
                    "camera.yaml: more than one YAML document");
  // A full ROS camera_info file (plumb_bob, rectification and projection matrices) is read.
  const auto ros = parse_tum_camera_yaml(
      "image_width: 640\nimage_height: 480\ncamera_name: kinect\n"
      "camera_matrix: {rows: 3, cols: 3, data: [525,0,320,0,525,240,0,0,1]}\n"
      "distortion_model: plumb_bob\ndistortion_coefficients: {rows: 1, cols: 5, data: [0,0,0,0,0]}\n"
      "rectification_matrix: {rows: 3, cols: 3, data: [1,0,0,0,1,0,0,0,1]}\n"
      "projection_matrix: {rows: 3, cols: 4, data: [525,0,320,0,0,525,240,0,0,0,1,0]}\n",
      "camera.yaml");
  CHECK(ros.intrinsics.fx == 525);
  CHECK(ros.warnings.empty());
}

TEST_CASE("tum: index errors show control bytes escaped", "[driver][tum]") {
  CHECK_THROWS_WITH(parse_tum_index(std::string("1.0\0x rgb/a.png\n", 16), "rgb.txt"),
                    "rgb.txt:1: bad timestamp '1.0\\x00x'");
  CHECK_THROWS_WITH(parse_tum_index(std::string("1.0 rgb/a\0.png\n", 15), "rgb.txt"),
                    "rgb.txt:1: file 'rgb/a\\x00.png' has a NUL byte in its name");
}

TEST_CASE("tum: grippers.txt gives each frame the scene's grippers at its time; a bad one is refused by name",
          "[driver][tum][grippers]") {
  // Issue 24: the offline input of the robot's grippers.
  const fs::path dir = fs::path(ROPETRACK_BINARY_DIR) / "test-data" / "tum_grippers";
  fs::remove_all(dir);
  synthetic::SceneOptions o;
  o.frames = 50;
  const auto scene = synthetic::Scene::make("family:drag:2", o);
  synthetic::write_tum(scene, dir.string());
  auto source = open_source("tum:" + dir.string());
  RgbdFrame frame;
  int with = 0, closed = 0;
  std::map<int, int64_t> last_in_truth;  // utime a gripper was last in the scene
  for (int i = 0; source->read(frame) == SourceStatus::kFrame; ++i) {
    const auto truth = scene.truth(i).grippers;
    INFO("frame " << i);
    for (const GripperState& g : frame.grippers) {
      const auto t = std::find_if(truth.begin(), truth.end(), [&](const GripperState& s) { return s.id == g.id; });
      if (t == truth.end()) {
        // The hand has left: its last state is held for at most 100 ms, then absent.
        REQUIRE(last_in_truth.count(g.id) == 1);
        CHECK(frame.utime - last_in_truth[g.id] <= 100000);
        continue;
      }
      CHECK(g.closed == t->closed);
      CHECK((g.position - t->position).norm() < 1e-6);
    }
    for (const GripperState& t : truth) {
      CHECK(std::any_of(frame.grippers.begin(), frame.grippers.end(),
                        [&](const GripperState& g) { return g.id == t.id; }));
      last_in_truth[t.id] = frame.utime;
      closed += t.closed;
    }
    with += !truth.empty();
  }
  CHECK(with > 20);
  CHECK(closed > 10);
  // Without the file, no grippers; a bad line is refused when the folder is opened.
  std::ofstream(dir / "grippers.txt") << "1000.0 0 2 0 0 1\n";
  CHECK_THROWS_WITH(open_source("tum:" + dir.string()), Catch::Contains("grippers.txt:1: closed '2' must be 0 or 1"));
  // A long file is kept whole: 600 samples of one gripper (a live timeline keeps 512), and the
  // first frame still has the first one.
  {
    std::ofstream long_file(dir / "grippers.txt");
    for (int k = 0; k < 600; ++k) long_file << std::fixed << 1000.0 + 0.001 * k << " 3 1 0.1 0.2 1.0\n";
  }
  auto long_source = open_source("tum:" + dir.string());
  REQUIRE(long_source->read(frame) == SourceStatus::kFrame);
  REQUIRE(frame.grippers.size() == 1);
  CHECK(frame.grippers[0].id == 3);
  fs::remove(dir / "grippers.txt");
  auto plain = open_source("tum:" + dir.string());
  REQUIRE(plain->read(frame) == SourceStatus::kFrame);
  CHECK(frame.grippers.empty());
}

TEST_CASE("lcmlog: gripper states beside the frames give each frame its grippers; bad ones are a source event",
          "[driver][lcmlog][grippers]") {
  const fs::path dir = fs::path(ROPETRACK_BINARY_DIR) / "test-data" / "lcmlog_grippers";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "g.lcmlog").string();
  std::string error;
  auto log = wire::LcmLogWriter::create_path(path, &error);
  REQUIRE(log);
  auto put = [&](const std::string& channel, int64_t utime, const auto& msg) {
    std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    REQUIRE(log->write(channel, utime, bytes.data(), bytes.size(), &error));
  };
  synthetic::SceneOptions o;
  o.frames = 4;
  const auto scene = synthetic::Scene::make("static", o);
  GripperState g;
  g.id = 4;
  g.closed = true;
  for (int i = 0; i < 4; ++i) {
    RgbdFrame f = scene.render(i).frame;
    // The gripper moves 1 cm along x per frame; its message for frame 2 comes after the frame.
    g.position = Eigen::Vector3d(0.01 * i, 0.0, 1.0);
    if (i != 2) put("ROPETRACK_GRIPPERS", f.utime, wire::to_lcm(f.utime, "camera_optical", {g}));
    put("ROPETRACK_FRAME", f.utime, wire::to_lcm(f));
    if (i == 2) put("ROPETRACK_GRIPPERS", f.utime, wire::to_lcm(f.utime, "camera_optical", {g}));
  }
  put("ROPETRACK_GRIPPERS", 1, wire::to_lcm(1, "robot_base", {g}));  // not in the camera frame: skipped
  REQUIRE(log->close(&error));

  auto source = open_source("lcmlog:" + path);
  RgbdFrame frame;
  for (int i = 0; i < 4; ++i) {
    REQUIRE(source->read(frame) == SourceStatus::kFrame);
    REQUIRE(frame.grippers.size() == 1);
    CHECK(frame.grippers[0].id == 4);
    CHECK(frame.grippers[0].closed);
    CHECK(frame.grippers[0].position.x() == Approx(0.01 * i).margin(1e-9));
  }
  const auto events = source->take_events();
  REQUIRE(events.size() == 1);
  CHECK_THAT(events[0].what,
             Catch::Contains("1 gripper message(s) on ROPETRACK_GRIPPERS skipped") && Catch::Contains("robot_base"));
  CHECK(wire::grippers_channel_for("CAM2_FRAME") == "CAM2_GRIPPERS");
  CHECK(wire::grippers_channel_for("frames") == "frames_GRIPPERS");
}
