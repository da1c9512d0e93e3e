// The Kinect v1 depth model both ways, libfreenect-style registration, fakenect dump writing and
// checking, and the `freenect` source on the real libfreenect with no Kinect attached.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ropetrack/driver/fakenect_dump.hpp"
#include "ropetrack/driver/freenect_source.hpp"
#include "ropetrack/driver/kinect_depth_model.hpp"
#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/synthetic/scene.hpp"

using ropetrack::driver::check_fakenect_dump;
using ropetrack::driver::FakenectDumpInfo;
using ropetrack::driver::FakenectDumpWriter;
using ropetrack::driver::FreenectLibrary;
using ropetrack::driver::KinectDepthModel;
using ropetrack::driver::KinectRegistration;
using ropetrack::driver::loaded_freenect_library;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceOptions;

using namespace ropetrack;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::path(ROPETRACK_BINARY_DIR) / "test-data" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
std::string run(const std::string& command, int* status) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) out.append(buf, n);
  *status = pclose(pipe);
  return out;
}
}  // namespace

TEST_CASE("Kinect default depth model: disparity <-> mm round trip within rounding over 0.5-4 m", "[freenect]") {
  using namespace driver::kinect;
  // The formula and its constants (Burrus): z = 1 / (a d + b).
  CHECK(default_depth_m(0) == Approx(1.0 / 3.3309495161));
  CHECK(default_depth_m(759) == Approx(1.0 / (-0.0030711016 * 759 + 3.3309495161)));
  CHECK(default_mm_from_raw(759) == 1000);  // 1.0000166 m
  CHECK(default_raw_from_mm(1000) == 759);
  CHECK(default_mm_from_raw(kRawInvalid) == 0);
  CHECK(default_mm_from_raw(2046) == 0);  // a d + b < 0: no depth
  CHECK(default_raw_from_mm(0) == kRawInvalid);
  CHECK(default_raw_from_mm(200) == kRawInvalid);  // nearer than the model's 300 mm
  CHECK(default_raw_from_mm(10001) == kRawInvalid);  // beyond 10 m

  // The forward model increases with d over its valid range, then says "no depth".
  uint16_t previous = 0;
  int valid = 0;
  for (int raw = 0; raw < kRawValues; ++raw) {
    const uint16_t mm = default_mm_from_raw(static_cast<uint16_t>(raw));
    if (mm == 0) continue;
    CHECK(mm >= previous);
    previous = mm;
    ++valid;
  }
  CHECK(valid == 1053);  // raw 0 .. 1052 (9.985 m)

  // Every millimetre from 0.5 to 4 m: back within half a raw step plus 0.5 mm.
  double worst = 0, worst_at_4m = 0, worst_at_half_m = 0;
  for (int mm = 500; mm <= 4000; ++mm) {
    const uint16_t raw = default_raw_from_mm(static_cast<uint16_t>(mm));
    REQUIRE(raw != kRawInvalid);
    const double error = std::abs(static_cast<double>(default_mm_from_raw(raw)) - mm);
    const double bound = default_rounding_bound_mm(static_cast<uint16_t>(mm));
    INFO(mm << " mm -> raw " << raw << " -> " << default_mm_from_raw(raw) << " mm, bound " << bound);
    REQUIRE(error <= bound + 1e-9);
    // The bound is half a step, |a| z^2 / 2, plus 0.5 mm.
    const double z = mm * 1e-3;
    CHECK(bound == Approx(0.5 * 3.0711016e-3 * z * z * 1e3 + 0.5).epsilon(0.03));
    worst = std::max(worst, error);
    if (mm >= 3900) worst_at_4m = std::max(worst_at_4m, error);
    if (mm <= 600) worst_at_half_m = std::max(worst_at_half_m, error);
  }
  CHECK(worst_at_4m > 10);  // 11-bit disparity is coarse at 4 m: the test sees the real quantisation
  std::printf(
      "depth model round trip 0.5-4 m: max error %.2f mm (0.5-0.6 m: %.2f mm, 3.9-4 m: %.2f mm; bound at 4 m %.2f "
      "mm)\n",
      worst, worst_at_half_m, worst_at_4m, default_rounding_bound_mm(4000));
  // Raw -> mm -> raw is exact wherever a raw step is wider than a millimetre.
  for (int raw = 0; raw <= 1000; ++raw) {
    const uint16_t mm = default_mm_from_raw(static_cast<uint16_t>(raw));
    if (mm >= 600) CHECK(default_raw_from_mm(mm) == raw);
  }
}

TEST_CASE("Kinect depth model from a device table, whose size is checked", "[freenect]") {
  std::vector<uint16_t> table(2048);
  for (size_t i = 0; i < table.size(); ++i) table[i] = static_cast<uint16_t>(i * 7);
  const KinectDepthModel model = KinectDepthModel::from_table(table);
  CHECK(model.from_device());
  CHECK(model.mm(100) == 700);
  CHECK(model.mm(1500) == 0);  // 10500 mm: beyond 10 m
  CHECK(model.mm(2047) == 0);
  cv::Mat raw(2, 2, CV_16UC1, cv::Scalar(100));
  raw.at<uint16_t>(1, 1) = 2047;
  const cv::Mat mm = model.to_mm(raw);
  CHECK(mm.at<uint16_t>(0, 0) == 700);
  CHECK(mm.at<uint16_t>(1, 1) == 0);
  CHECK_THROWS_WITH(KinectDepthModel::from_table(std::vector<uint16_t>(10)), Catch::Contains("expected 2048"));
  CHECK_FALSE(KinectDepthModel::default_model().from_device());
  CHECK(KinectDepthModel::default_model().mm(759) == 1000);
  CHECK(KinectDepthModel::default_model().mm(1052) == 9985);
  CHECK(KinectDepthModel::default_model().mm(1053) == 0);  // 10.3 m: beyond 10 m
}

TEST_CASE("Kinect registration tables move depth to the colour grid, nearest wins", "[freenect]") {
  std::vector<std::array<int32_t, 2>> table(640 * 480);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) table[static_cast<size_t>(y * 640 + x)] = {x * 256, y};
  std::vector<int32_t> shift(10000, 0);
  cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(0));
  depth.at<uint16_t>(10, 20) = 1000;
  depth.at<uint16_t>(10, 21) = 900;
  {
    const KinectRegistration identity(table, shift, 0);
    const cv::Mat out = identity.register_depth(depth);
    CHECK(cv::countNonZero(out != depth) == 0);
  }
  // Depth-dependent shift: +5 px at 1000 mm, +4 px at 900 mm: both land on column 25.
  shift[1000] = 5 * 256;
  shift[900] = 4 * 256;
  const KinectRegistration shifted(table, shift, 0);
  const cv::Mat out = shifted.register_depth(depth);
  CHECK(out.at<uint16_t>(10, 25) == 900);  // the nearer one
  CHECK(cv::countNonZero(out) == 1);
  // Entries outside the image (libfreenect marks them with x = 2 * 640) are dropped.
  table[static_cast<size_t>(10 * 640 + 20)] = {2 * 640 * 256, 10};
  table[static_cast<size_t>(10 * 640 + 21)] = {2 * 640 * 256, 10};
  CHECK(cv::countNonZero(KinectRegistration(table, shift, 0).register_depth(depth)) == 0);
  CHECK_THROWS_WITH(KinectRegistration({}, shift, 0), Catch::Contains("expected 640*480"));
  CHECK_THROWS_WITH(KinectRegistration(table, {}, 0), Catch::Contains("expected 10000"));
}

TEST_CASE("fakenect dump writer: the layout fakenect reads, depth through the inverse model", "[freenect]") {
  synthetic::SceneOptions options;
  options.frames = 3;
  const auto scene = synthetic::Scene::make("slow_motion", options);
  const fs::path dir = temp_dir("fakenect_writer");
  {
    FakenectDumpWriter writer(dir.string());
    for (int i = 0; i < scene.frame_count(); ++i) writer.write(scene.render(i).frame);
    CHECK(writer.frames() == 3);
    writer.close();
  }
  const FakenectDumpInfo info = check_fakenect_dump(dir.string());
  CHECK(info.depth_frames == 3);
  CHECK(info.color_frames == 3);
  CHECK(info.has_camera_info);

  std::istringstream index(slurp(dir / "INDEX.txt"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(index, line);) lines.push_back(line);
  REQUIRE(lines.size() == 6);
  const auto frame1 = scene.render(1).frame;
  // r-TIME-TS.ppm then d-TIME-TS.pgm per frame; TIME in s ("%f"), TS in 60 MHz ticks.
  char expected[96];
  std::snprintf(expected, sizeof(expected), "r-%f-%u.ppm", frame1.utime * 1e-6,
                static_cast<unsigned>(std::llround(frame1.utime * 60.0)));
  CHECK(lines[2] == expected);
  std::string depth_name = lines[2];
  depth_name.front() = 'd';
  depth_name.replace(depth_name.size() - 3, 3, "pgm");
  CHECK(lines[3] == depth_name);

  const std::string rgb = slurp(dir / lines[2]);
  REQUIRE(rgb.rfind("P6 640 480 255\n", 0) == 0);
  REQUIRE(rgb.size() == 15 + 640 * 480 * 3);
  const cv::Vec3b bgr = frame1.bgr.at<cv::Vec3b>(240, 320);
  const size_t px = 15 + (240 * 640 + 320) * 3;
  CHECK(static_cast<uint8_t>(rgb[px]) == bgr[2]);  // stored as RGB
  CHECK(static_cast<uint8_t>(rgb[px + 2]) == bgr[0]);

  const std::string pgm = slurp(dir / lines[3]);
  REQUIRE(pgm.rfind("P5 640 480 65535\n", 0) == 0);
  REQUIRE(pgm.size() == 17 + 640 * 480 * 2);
  int checked = 0;
  for (int y = 0; y < 480; y += 7) {
    for (int x = 0; x < 640; x += 11) {
      uint16_t raw = 0;
      std::memcpy(&raw, pgm.data() + 17 + (static_cast<size_t>(y) * 640 + x) * 2, 2);  // host order
      CHECK(raw == driver::kinect::default_raw_from_mm(frame1.depth_mm.at<uint16_t>(y, x)));
      checked += frame1.depth_mm.at<uint16_t>(y, x) != 0;
    }
  }
  CHECK(checked > 1000);
  // The colour grid's intrinsics, readable by the camera_info reader.
  CHECK(slurp(dir / "camera_info.yaml").find("camera_matrix") != std::string::npos);

  CHECK_THROWS_WITH(FakenectDumpWriter(dir.string()), Catch::Contains("INDEX.txt exists; not overwriting"));
  FakenectDumpWriter other((dir / "small").string());
  RgbdFrame small;
  small.bgr = cv::Mat(240, 320, CV_8UC3, cv::Scalar(0));
  small.depth_mm = cv::Mat(240, 320, CV_16UC1, cv::Scalar(0));
  CHECK_THROWS_WITH(other.write(small), Catch::Contains("fakenect replays 640x480"));
}

TEST_CASE("fakenect dump check: empty and corrupt folders are refused with the folder, line and fault", "[freenect]") {
  CHECK_THROWS_WITH(check_fakenect_dump("/nonexistent/dump"), "fakenect dump '/nonexistent/dump': not a directory");
  const fs::path dir = temp_dir("fakenect_bad");
  const std::string d = dir.string();
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains(d) && Catch::Contains("no INDEX.txt"));
  write(dir / "INDEX.txt", "");
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains("INDEX.txt is empty"));
  write(dir / "INDEX.txt", "hello.txt\n");
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains("INDEX.txt:1: 'hello.txt' is not a fakenect file name"));
  write(dir / "INDEX.txt", "r-1.000000-100.ppm\n");
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains("INDEX.txt:1: cannot open 'r-1.000000-100.ppm'"));
  write(dir / "r-1.000000-100.ppm", "P6 640 480 255\n" + std::string(1000, 'x'));
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains("holds 1000 bytes after its header, expected 921600") &&
                                                Catch::Contains("truncated"));
  write(dir / "r-1.000000-100.ppm", "P6 320 240 255\n" + std::string(921600, 'x'));
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains("expected the one-line header \"P6 640 480 255\""));
  write(dir / "r-1.000000-100.ppm", "P6 640 480 255\n" + std::string(921600, 'x'));
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains("names 0 depth and 1 colour frames"));
  write(dir / "d-1.000000-100.pgm", "P5 640 480 65535\n" + std::string(614400, '\0'));
  write(dir / "INDEX.txt", "r-1.000000-100.ppm\n\nd-1.000000-100.pgm\n");
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains("INDEX.txt:2: empty line"));
  write(dir / "INDEX.txt", "r-1.000000-100.ppm\r\nd-1.000000-100.pgm\r\n");
  CHECK_THROWS_WITH(check_fakenect_dump(d), Catch::Contains("CRLF"));
  write(dir / "INDEX.txt", "../r-1.000000-100.ppm\n");
  CHECK_THROWS(check_fakenect_dump(d));
  write(dir / "INDEX.txt", "r-1.000000-100.ppm\nd-1.000000-100.pgm\n");
  const FakenectDumpInfo info = check_fakenect_dump(d);
  CHECK(info.depth_frames == 1);
  CHECK(info.color_frames == 1);
  CHECK_FALSE(info.has_camera_info);
}

TEST_CASE("freenect on the real libfreenect with no Kinect: recoverable 'no freenect device'", "[freenect]") {
  const FreenectLibrary lib = loaded_freenect_library();
  INFO("libfreenect in use: " << lib.path);
  REQUIRE_FALSE(lib.fakenect);  // this binary's ctest entries do not load fakenect
  CHECK(lib.path.find("libfreenect.so") != std::string::npos);
  // A mode libfreenect does not stream is refused before any device is looked for.
  SourceOptions wrong;
  wrong.width = 320;
  wrong.height = 240;
  try {
    open_source("freenect", wrong);
    FAIL("opened 320x240");
  } catch (const SourceError& e) {
    CHECK(e.kind() == SourceError::Kind::kFatal);
    CHECK_THAT(e.what(), Catch::Contains("source 'freenect': libfreenect streams 640x480 at 30 Hz only, not 320x240"));
  }
  for (const std::string uri : {"freenect", "freenect:0", "freenect:A00000000000000A"}) {
    try {
      auto source = open_source(uri);
      WARN("a Kinect is attached here: " << source->uri() << " opened; the no-device check is skipped");
    } catch (const SourceError& e) {
      INFO(e.what());
      CHECK(e.kind() == SourceError::Kind::kRecoverable);
      CHECK_THAT(e.what(), Catch::StartsWith("source '" + uri + "': no freenect device"));
    }
  }
  CHECK_THROWS_WITH(open_source("kinect:0"), Catch::Contains("expected openni, freenect, oni:"));
}

TEST_CASE("ropetrack devices names the path serving each camera", "[freenect]") {
  int status = 0;
  const std::string out = run(std::string(ROPETRACK_TOOL) + " devices", &status);
  INFO(out);
  CHECK(status == 0);
  if (out.find("No supported camera is attached") != std::string::npos) {
    // The support table: Kinect v1 through libfreenect, Kinect v2 through libfreenect2's OpenNI2
    // driver, PrimeSense through OpenNI2's PS1080 driver (installed by scripts/setup.sh).
    CHECK(out.find("045e:02ae  Microsoft Kinect v1 (Xbox 360)\n      source: freenect  (served by libfreenect") !=
          std::string::npos);
    CHECK(out.find("045e:02c4  Microsoft Kinect v2 for Windows\n      source: openni  (served by libfreenect2's "
                   "OpenNI2 driver") != std::string::npos);
    CHECK(out.find("1d27:0601  Asus Xtion Pro Live / PrimeSense Carmine 1.08\n      source: openni  (served by "
                   "OpenNI2's PS1080 driver") != std::string::npos);
    if (!fs::exists("/usr/lib/x86_64-linux-gnu/OpenNI2/Drivers/libfreenect2-openni2.so.0"))
      CHECK(out.find("MISSING: /usr/lib/x86_64-linux-gnu/OpenNI2/Drivers/libfreenect2-openni2.so.0 is not installed; "
                     "--source openni cannot open it") != std::string::npos);
  } else {
    CHECK(out.find("source: ") != std::string::npos);
  }
  // --udev-rules: the Kinect v1 camera, motor and audio with the group rule.
  const std::string rules = run(std::string(ROPETRACK_TOOL) + " devices --udev-rules", &status);
  CHECK(status == 0);
  for (const char* pid : {"02ae", "02b0", "02ad", "02bf", "02c2"})
    CHECK(rules.find(std::string("ATTR{idVendor}==\"045e\", ATTR{idProduct}==\"") + pid +
                     "\", MODE:=\"0660\", GROUP:=\"plugdev\"") != std::string::npos);
}
