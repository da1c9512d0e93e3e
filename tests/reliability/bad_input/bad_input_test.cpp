// The bad-input matrix (docs/reliability.md): each input kind the product reads from outside x
// each fault that applies to it -> an error naming the input (path or message type) and the
// fault; the CLI commands exit with the documented status and say the same on stderr; nothing
// crashes or hangs (children are waited on with a timeout) and no decoder allocates more than
// the bytes it was given. The tables below are the matrix; docs/reliability.md copies them.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>
#include <vector>

#include "../../tools/service/service_test_util.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"
#include "ropetrack/formats/point_file.hpp"
#include "ropetrack/driver/backends.hpp"
#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/config/options_io.hpp"

#include <opencv2/imgcodecs.hpp>

using ropetrack::driver::LcmLogSource;
using ropetrack::driver::missing_backend;
using ropetrack::driver::open_source;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;

// The largest single allocation while `g_track_allocations` is set: a decoder handed a few bytes
// must not allocate megabytes because a size field says so. (GCC flags the replaced operator
// delete's free() of memory from the replaced operator new as mismatched; here it is the pair.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<bool> g_track_allocations{false};
std::atomic<size_t> g_largest_allocation{0};
}  // namespace

void* operator new(size_t size) {
  if (g_track_allocations.load(std::memory_order_relaxed)) {
    size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
    while (size > seen && !g_largest_allocation.compare_exchange_weak(seen, size)) {
    }
  }
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) { return ::operator new(size); }
// The nothrow forms too (std::stable_sort's buffer, Catch2's teardown): left to the runtime, ASan's
// nothrow new would be paired with the free() below and reported as an alloc-dealloc mismatch.
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  try {
    return ::operator new(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](size_t size, const std::nothrow_t& tag) noexcept { return ::operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

using namespace ropetrack;
namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

// ---- message helpers ----

template <class Msg>
Bytes encode(const Msg& msg) {
  Bytes out(static_cast<size_t>(msg.getEncodedSize()));
  REQUIRE(msg.encode(out.data(), 0, static_cast<int>(out.size())) == static_cast<int>(out.size()));
  return out;
}

void put_i32(Bytes& b, size_t offset, int32_t value) {
  REQUIRE(offset + 4 <= b.size());
  for (int i = 0; i < 4; ++i)
    b[offset + static_cast<size_t>(i)] = static_cast<uint8_t>(static_cast<uint32_t>(value) >> (24 - 8 * i));
}

RgbdFrame small_frame(int width = 4, int height = 3) {
  RgbdFrame f;
  f.utime = 1000;
  f.intrinsics.width = width;
  f.intrinsics.height = height;
  f.intrinsics.fx = f.intrinsics.fy = 5.0;
  f.intrinsics.cx = 1.5;
  f.intrinsics.cy = 1.0;
  f.bgr = cv::Mat(height, width, CV_8UC3, cv::Scalar(1, 2, 3));
  f.depth_mm = cv::Mat(height, width, CV_16UC1, cv::Scalar(800));
  return f;
}

// Wire offsets of rgbd_frame_t fields (LCM: fingerprint, then fields in order, big-endian).
struct FrameLayout {
  size_t camera_name, camera_fx, color_size, color_end, depth_size;
};
FrameLayout layout(const rgbd_frame_t& m) {
  FrameLayout l{};
  l.camera_name = 8 + 8 + 8 + 8;
  const size_t after_name = l.camera_name + 4 + m.camera.frame_name.size() + 1;
  l.camera_fx = after_name + 8;
  const size_t color = after_name + 8 + 72;
  l.color_size = color + 8 + 16;
  l.color_end = l.color_size + 4 + static_cast<size_t>(m.color.size) + 4;
  l.depth_size = l.color_end + 8 + 16;
  return l;
}

std::string decode_frame_error(const Bytes& b) {
  RgbdFrame frame;
  std::string error;
  g_largest_allocation = 0;
  g_track_allocations = true;
  const bool ok = wire::decode_rgbd_frame(b.data(), b.size(), frame, &error);
  g_track_allocations = false;
  CHECK(g_largest_allocation.load() <= std::max<size_t>(64 * 1024, 4 * b.size()));
  return ok ? "" : error;
}

std::string decode_image_error(const Bytes& b) {
  bot_core::image_t img;
  std::string error;
  g_largest_allocation = 0;
  g_track_allocations = true;
  const bool ok = wire::safe_decode(b.data(), b.size(), img, &error);
  g_track_allocations = false;
  CHECK(g_largest_allocation.load() <= std::max<size_t>(64 * 1024, 4 * b.size()));
  return ok ? "" : error;
}

bot_core::image_t small_image() {
  bot_core::image_t img;
  img.utime = 1;
  img.width = 2;
  img.height = 2;
  img.row_stride = 6;
  img.pixelformat = bot_core::image_t::PIXEL_FORMAT_RGB;
  img.size = 12;
  img.data.assign(12, 7);
  img.nmetadata = 1;
  img.metadata.resize(1);
  img.metadata[0].key = "exposure";
  img.metadata[0].n = 2;
  img.metadata[0].value = {1, 2};
  return img;
}
constexpr size_t kImageSizeOffset = 8 + 8 + 16;
constexpr size_t kImageNmetadataOffset = kImageSizeOffset + 4 + 12;
constexpr size_t kImageKeyLengthOffset = kImageNmetadataOffset + 4;

// ---- file helpers ----

void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  REQUIRE(out.good());
}
std::string as_text(const Bytes& b) { return std::string(b.begin(), b.end()); }

/// One LCM log event as lcm-logger writes it; lengths can be overridden to make faults.
std::string log_event(const std::string& channel, const std::string& data, int64_t eventnum = 0,
                      int32_t channel_length = -1000, int32_t data_length = -1000) {
  std::string e;
  auto be = [&](uint64_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) e += static_cast<char>((v >> (8 * i)) & 0xFF);
  };
  be(0xEDA1DA01u, 4);
  be(static_cast<uint64_t>(eventnum), 8);
  be(1000 + static_cast<uint64_t>(eventnum), 8);
  be(static_cast<uint32_t>(channel_length == -1000 ? static_cast<int32_t>(channel.size()) : channel_length), 4);
  be(static_cast<uint32_t>(data_length == -1000 ? static_cast<int32_t>(data.size()) : data_length), 4);
  return e + channel + data;
}

std::string source_error(const std::string& uri) {
  try {
    auto source = open_source(uri, SourceOptions{});
    RgbdFrame frame;
    int frames = 0;
    while (source->read(frame) == SourceStatus::kFrame) ++frames;
    if (auto* log = dynamic_cast<LcmLogSource*>(source.get())) {
      return log->malformed_messages() ? log->last_error() + " (after " + std::to_string(frames) + " frames)" : "";
    }
    return "";
  } catch (const SourceError& e) {
    return e.what();
  }
}

std::string config_error(const fs::path& path) {
  try {
    config::load_config(path.string());
    return "";
  } catch (const config::ConfigError& e) {
    return e.what();
  }
}

std::string points_error(const fs::path& path) {
  try {
    ropetrack::formats::read_point_file(path.string());
    return "";
  } catch (const std::runtime_error& e) {
    return e.what();
  }
}

const char* kCamera =
    "image_width: 4\nimage_height: 3\n"
    "camera_matrix: {rows: 3, cols: 3, data: [5, 0, 1.5, 0, 5, 1, 0, 0, 1]}\n"
    "distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n"
    "depth_scale: 5000\n";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

struct Row {
  std::string input;  ///< the kind of input
  std::string fault;
  std::string names;  ///< what the error must name: the path or the message type
  std::string expected;  ///< a part of the error text; empty: accepted by design (see fault)
  std::function<std::string()> error;  ///< runs the product's reader, returns its error ("" if none)
};

struct Fixture {
  fs::path dir = svc_test::make_temp_dir("badinput");
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path file(const std::string& name, const std::string& bytes) {
    write_file(dir / name, bytes);
    return dir / name;
  }
  fs::path tum(const std::string& name, const std::string& rgb, const std::string& depth, const std::string& camera) {
    const fs::path d = dir / name;
    fs::create_directories(d);
    write_file(d / "rgb.txt", rgb);
    write_file(d / "depth.txt", depth);
    if (!camera.empty()) write_file(d / "camera.yaml", camera);
    return d;
  }
};

std::vector<Row> matrix(Fixture& fx) {
  std::vector<Row> rows;
  // --- ropetrack.rgbd_frame_t message (LCM channel PREFIX_FRAME, lcmlog: recordings) ---
  const rgbd_frame_t frame_msg = wire::to_lcm(small_frame());
  const Bytes frame = encode(frame_msg);
  const FrameLayout at = layout(frame_msg);
  auto frame_row = [&](const std::string& fault, const std::string& expected, Bytes bytes) {
    rows.push_back(
        {"rgbd_frame_t message", fault, "rgbd_frame_t", expected, [bytes] { return decode_frame_error(bytes); }});
  };
  frame_row("empty", "empty message", {});
  frame_row("truncated (half)", "truncated message",
            Bytes(frame.begin(), frame.begin() + static_cast<long>(frame.size() / 2)));
  {
    Bytes b = frame;
    b[0] ^= 0xFF;
    frame_row("wrong magic (fingerprint)", "wrong fingerprint", b);
  }
  {
    Bytes b(frame.begin(), frame.begin() + static_cast<long>(at.color_size + 8));  // cut just after the size field
    put_i32(b, at.color_size, INT32_MAX);
    frame_row("oversize size field (color.size = 2^31-1)",
              "rgbd_frame_t does not decode: color.size: size field 2147483647 needs", b);
  }
  {
    Bytes b = frame;
    put_i32(b, at.depth_size, -1);
    frame_row("negative size (depth.size = -1)", "rgbd_frame_t does not decode: depth.size: negative size field -1", b);
  }
  {
    Bytes b = frame;
    put_i32(b, at.camera_name, 0);
    frame_row("bad string length (camera.frame_name = 0)",
              "rgbd_frame_t does not decode: camera.frame_name: string length 0", b);
  }
  {
    RgbdFrame f = small_frame();
    rgbd_frame_t m = wire::to_lcm(f);
    m.camera.width = 5;
    frame_row("wrong dimensions (camera 5x3, images 4x3)", "images differ from camera width/height", encode(m));
    m = wire::to_lcm(f);
    m.color.width = 0;
    frame_row("wrong dimensions (color width 0)", "rgbd_frame_t.color: size 0x3 not in 1..8192", encode(m));
    m = wire::to_lcm(f);
    m.depth.row_stride = 2;
    frame_row("wrong dimensions (depth row_stride < width x 2)", "rgbd_frame_t.depth: row_stride below width",
              encode(m));
    m = wire::to_lcm(f);
    m.camera.fx = std::nan("");
    frame_row("NaN intrinsics (camera.fx)", "rgbd_frame_t.camera: intrinsics: fx, fy, cx, cy must be finite",
              encode(m));
    m = wire::to_lcm(f);
    m.camera.distortion[0] = INFINITY;
    frame_row("Inf intrinsics (distortion)", "distortion coefficients must be finite", encode(m));
    m = wire::to_lcm(f);
    m.camera.fy = -5;
    frame_row("negative focal length", "fx and fy must be positive", encode(m));
    m = wire::to_lcm(f);
    m.depth.pixelformat = bot_core::image_t::PIXEL_FORMAT_GRAY;
    frame_row("wrong type (depth pixelformat GRAY)", "rgbd_frame_t.depth: unsupported pixelformat", encode(m));
    m = wire::to_lcm(f);
    m.color.pixelformat = bot_core::image_t::PIXEL_FORMAT_MJPEG;
    frame_row("wrong type (MJPEG that is not a JPEG)", "rgbd_frame_t.color: MJPEG data is not a JPEG", encode(m));
  }
  // --- bot_core.image_t message ---
  const Bytes image = encode(small_image());
  auto image_row = [&](const std::string& fault, const std::string& expected, Bytes bytes) {
    rows.push_back(
        {"bot_core.image_t message", fault, "image_t", expected, [bytes] { return decode_image_error(bytes); }});
  };
  image_row("empty", "empty message", {});
  image_row("truncated (no data)", "image_t does not decode: size: size field 12 needs 12 bytes, 0 left",
            Bytes(image.begin(), image.begin() + static_cast<long>(kImageSizeOffset + 4)));
  {
    Bytes b = image;
    b[7] ^= 1;
    image_row("wrong magic (fingerprint)", "wrong fingerprint", b);
    b = Bytes(image.begin(), image.begin() + static_cast<long>(kImageSizeOffset + 4));
    put_i32(b, kImageSizeOffset, INT32_MAX);
    image_row("oversize size field (36-byte message, size = 2^31-1)",
              "image_t does not decode: size: size field 2147483647", b);
    b = image;
    put_i32(b, kImageSizeOffset, -12);
    image_row("negative size", "image_t does not decode: size: negative size field -12", b);
    b = image;
    put_i32(b, kImageNmetadataOffset, INT32_MAX);
    image_row("oversize count (nmetadata = 2^31-1)", "image_t does not decode: nmetadata: size field 2147483647", b);
    b = image;
    put_i32(b, kImageNmetadataOffset, -1);
    image_row("negative count (nmetadata = -1)", "image_t does not decode: nmetadata: negative size field -1", b);
    b = image;
    put_i32(b, kImageKeyLengthOffset, 0);
    image_row("bad string length (metadata key = 0)", "image_t does not decode: metadata[0].key: string length 0", b);
  }
  // --- LCM log file (lcmlog:PATH) ---
  const std::string good_event = log_event("ROPETRACK_FRAME", as_text(frame));
  auto log_row = [&](const std::string& fault, const std::string& expected, const std::string& name,
                     const std::string& bytes) {
    const fs::path path = fx.file(name, bytes);
    rows.push_back({"LCM log (lcmlog:)", fault, path.string(), expected,
                    [path] { return source_error("lcmlog:" + path.string()); }});
  };
  rows.push_back({"LCM log (lcmlog:)", "missing file", (fx.dir / "missing.lcmlog").string(), "not a file",
                  [&fx] { return source_error("lcmlog:" + (fx.dir / "missing.lcmlog").string()); }});
  log_row("empty", "empty file (no LCM events)", "empty.lcmlog", "");
  log_row("wrong magic (a text file)", "not an LCM log (no event header at byte 0: wrong magic)", "text.lcmlog",
          "hello, not a log\n");
  log_row("truncated (last event cut)", "event of", "truncated.lcmlog",
          good_event + log_event("ROPETRACK_FRAME", as_text(frame), 1).substr(0, good_event.size() - 10));
  log_row("truncated (header cut)", "event header truncated", "header_cut.lcmlog",
          good_event + log_event("X", "", 1).substr(0, 12));
  log_row("oversize size field (data length 2^31-1)", "byte 0: event of 2147483662 bytes but only 316 left",
          "oversize.lcmlog", log_event("ROPETRACK_FRAME", "abc", 0, -1000, INT32_MAX) + good_event);
  log_row("negative size (data length -5)", "negative data length -5", "negative.lcmlog",
          good_event + log_event("ROPETRACK_FRAME", "abc", 1, -1000, -5));
  log_row("oversize channel length (5000)", "channel length 5000 not in 1..999", "channel.lcmlog",
          good_event + log_event("ROPETRACK_FRAME", "abc", 1, 5000));
  {
    Bytes bad = frame;
    put_i32(bad, at.depth_size, -1);
    log_row("malformed frame message inside",
            "on ROPETRACK_FRAME: rgbd_frame_t does not decode: depth.size: negative size field -1", "malformed.lcmlog",
            good_event + log_event("ROPETRACK_FRAME", as_text(bad), 1));
  }
  // --- OpenNI recording (oni:PATH): checked before OpenNI is asked ---
#if ROPETRACK_WITH_OPENNI2
  rows.push_back({"OpenNI recording (oni:)", "missing file", (fx.dir / "missing.oni").string(), "no such file",
                  [&fx] { return source_error("oni:" + (fx.dir / "missing.oni").string()); }});
  {
    const fs::path empty = fx.file("empty.oni", ""), text = fx.file("text.oni", "not an ONI recording\n");
    rows.push_back({"OpenNI recording (oni:)", "empty", empty.string(), "is not an OpenNI recording (.oni)",
                    [empty] { return source_error("oni:" + empty.string()); }});
    rows.push_back({"OpenNI recording (oni:)", "wrong magic", text.string(), "is not an OpenNI recording (.oni)",
                    [text] { return source_error("oni:" + text.string()); }});
  }
#else
  rows.push_back({"OpenNI recording (oni:)", "not in this build", "oni:x.oni",
                  "this ropetrack was built without OpenNI2", [] { return source_error("oni:x.oni"); }});
#endif
  // --- TUM folder (tum:DIR): rgb.txt, depth.txt, camera.yaml ---
  const std::string rgb = "# colour\n1.000 rgb/1.png\n1.033 rgb/2.png\n";
  const std::string depth = "1.001 depth/1.png\n1.034 depth/2.png\n";
  auto tum_row = [&](const std::string& fault, const std::string& expected, const std::string& name,
                     const std::string& r, const std::string& d, const std::string& c, const std::string& names_file) {
    const fs::path path = fx.tum(name, r, d, c);
    rows.push_back({"TUM folder (tum:)", fault, names_file.empty() ? path.string() : (path / names_file).string(),
                    expected, [path] { return source_error("tum:" + path.string()); }});
  };
  tum_row("missing camera.yaml", "cannot open", "tum_no_camera", rgb, depth, "", "camera.yaml");
  tum_row("empty rgb.txt", "no colour/depth pairs within 20 ms", "tum_empty", "", depth, kCamera, "");
  tum_row("wrong format (index line without file)", "rgb.txt:2: expected 'timestamp file'", "tum_format", "# c\n1.0\n",
          depth, kCamera, "rgb.txt");
  tum_row("wrong type (timestamp 'abc')", "rgb.txt:1: bad timestamp 'abc'", "tum_type", "abc rgb/1.png\n", depth,
          kCamera, "rgb.txt");
  tum_row("NaN timestamp", "depth.txt:1: bad timestamp 'nan'", "tum_nan", rgb, "nan depth/1.png\n", kCamera,
          "depth.txt");
  tum_row("negative timestamp", "rgb.txt:1: bad timestamp '-1.0'", "tum_negative", "-1.0 rgb/1.png\n", depth, kCamera,
          "rgb.txt");
  tum_row("path outside the folder", "must be a relative path inside the folder", "tum_escape",
          "1.0 ../../etc/passwd\n", depth, kCamera, "rgb.txt");
  tum_row("timestamps backwards", "rgb.txt:2: timestamps go backwards", "tum_backwards", "2.0 a.png\n1.0 b.png\n",
          depth, kCamera, "rgb.txt");
  tum_row("unknown field (third column)", "rgb.txt:1: unexpected third field 'x'", "tum_extra", "1.0 a.png x\n", depth,
          kCamera, "rgb.txt");
  tum_row("camera.yaml not YAML (truncated)", "camera.yaml: not valid YAML", "tum_yaml", rgb, depth,
          "image_width: [4, 3\n", "camera.yaml");
  tum_row("camera.yaml missing key", "camera.yaml: missing image_height", "tum_missing_key", rgb, depth,
          replace(kCamera, "image_height: 3\n", ""), "camera.yaml");
  tum_row("camera.yaml wrong type", "camera.yaml: image_width: expected an integer", "tum_wrong_type", rgb, depth,
          replace(kCamera, "image_width: 4", "image_width: four"), "camera.yaml");
  tum_row(
      "camera.yaml wrong type (matrix a scalar)", "camera.yaml: camera_matrix: expected a mapping with 'data'",
      "tum_matrix_scalar", rgb, depth,
      replace(kCamera, "camera_matrix: {rows: 3, cols: 3, data: [5, 0, 1.5, 0, 5, 1, 0, 0, 1]}", "camera_matrix: 5"),
      "camera.yaml");
  tum_row("camera.yaml NaN", "camera.yaml: camera_matrix.data: NaN or Inf", "tum_cam_nan", rgb, depth,
          replace(kCamera, "data: [5, 0,", "data: [.nan, 0,"), "camera.yaml");
  tum_row("camera.yaml Inf", "camera.yaml: camera_matrix.data: NaN or Inf", "tum_cam_inf", rgb, depth,
          replace(kCamera, "data: [5, 0,", "data: [.inf, 0,"), "camera.yaml");
  tum_row("camera.yaml wrong dimensions (8 numbers)", "camera_matrix.data: expected 9 numbers, got 8", "tum_cam_dims",
          rgb, depth, replace(kCamera, "0, 0, 1]", "0, 1]"), "camera.yaml");
  tum_row("camera.yaml negative size", "camera.yaml: intrinsics: image size -4x3 is not in 1..8192", "tum_cam_negative",
          rgb, depth, replace(kCamera, "image_width: 4", "image_width: -4"), "camera.yaml");
  tum_row("camera.yaml oversize size", "camera.yaml: intrinsics: image size 100000x3 is not in 1..8192",
          "tum_cam_oversize", rgb, depth, replace(kCamera, "image_width: 4", "image_width: 100000"), "camera.yaml");
  tum_row("camera.yaml negative depth_scale", "camera.yaml: depth_scale must be a positive number", "tum_cam_scale",
          rgb, depth, replace(kCamera, "depth_scale: 5000", "depth_scale: -1"), "camera.yaml");
  // --- YAML config (ropetrack --config, ropetrackd --config) ---
  auto config_row = [&](const std::string& fault, const std::string& expected, const std::string& name,
                        const std::string& text) {
    const fs::path path = fx.file(name, text);
    rows.push_back({"YAML config", fault, path.string(), expected, [path] { return config_error(path); }});
  };
  rows.push_back({"YAML config", "missing file", (fx.dir / "missing.yaml").string(), "cannot open config file",
                  [&fx] { return config_error(fx.dir / "missing.yaml"); }});
  config_row("empty (accepted: all defaults)", "", "empty.yaml", "");
  config_row("truncated (not YAML)", "not valid YAML", "truncated.yaml", "tracking:\n  num_nodes: [40, 50\n");
  config_row("wrong header (a list at the top)", "expected a mapping at the top level", "list.yaml",
             "- tracking\n- daemon\n");
  config_row("unknown key", "tracking.nmu_nodes: unknown key", "unknown.yaml", "tracking:\n  nmu_nodes: 40\n");
  config_row("unknown section", "trakcing: unknown key", "unknown_section.yaml", "trakcing:\n  num_nodes: 40\n");
  config_row("wrong type (text for an integer)", "tracking.num_nodes: expected an integer, got 'many'", "type.yaml",
             "tracking:\n  num_nodes: many\n");
  config_row("wrong type (list for a number)", "registration.spr.beta: expected a number, got 'a list'",
             "type_list.yaml", "registration:\n  spr:\n    beta: [1, 2]\n");
  config_row("wrong type (a list as a key)", "tracking.(a list as a key): unknown key", "list_key.yaml",
             "tracking:\n  ? [a, b]\n  : 1\n");
  config_row("wrong type (section is a scalar)", "tracking: expected a mapping", "type_section.yaml", "tracking: 5\n");
  config_row("NaN", "tracking.gate_distance = nan is out of range", "nan.yaml", "tracking:\n  gate_distance: .nan\n");
  config_row("Inf", "tracking.gate_distance = inf is out of range", "inf.yaml", "tracking:\n  gate_distance: .inf\n");
  config_row("negative size", "tracking.num_nodes = -5 is out of range [3, 400]", "negative.yaml",
             "tracking:\n  num_nodes: -5\n");
  config_row("oversize value", "tracking.num_nodes = 100000 is out of range [3, 400]", "oversize.yaml",
             "tracking:\n  num_nodes: 100000\n");
  config_row("oversize integer (beyond int)", "tracking.num_nodes: expected an integer, got '99999999999999999999'",
             "overflow.yaml", "tracking:\n  num_nodes: 99999999999999999999\n");
  // --- point files of `ropetrack register` (xyz / PLY / PCD ASCII) ---
  auto points_row = [&](const std::string& input, const std::string& fault, const std::string& expected,
                        const std::string& name, const std::string& text) {
    const fs::path path = fx.file(name, text);
    rows.push_back({input, fault, path.string(), expected, [path] { return points_error(path); }});
  };
  rows.push_back({"xyz point file", "missing file", (fx.dir / "missing.xyz").string(), "cannot open",
                  [&fx] { return points_error(fx.dir / "missing.xyz"); }});
  points_row("xyz point file", "empty", "no points", "empty.xyz", "");
  points_row("xyz point file", "wrong dimensions (2 numbers)", ":2: expected 3 numbers (x y z), got 2 fields",
             "dims.xyz", "0 0 0.8\n0.1 0\n");
  points_row("xyz point file", "wrong type (text)", ":1: 'abc' is not a number", "type.xyz", "0 abc 0.8\n");
  points_row("xyz point file", "NaN/Inf (accepted: kept, SPR drops them and counts them)", "", "nan.xyz",
             "nan 0 0.8\n0 inf 1\n0 0 1\n");
  points_row("xyz point file", "oversize number (1e999)", ":1: '1e999' is out of range", "range.xyz", "1e999 0 0\n");
  const std::string ply_header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  points_row("PLY point file", "wrong magic (binary PLY)", "only ASCII PLY is supported (format binary_little_endian)",
             "binary.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\nend_header\n");
  points_row("PLY point file", "truncated (2 of 3 vertices)", "file ends after 2 of 3 vertex lines", "truncated.ply",
             ply_header + "0 0 0.8\n0.1 0 0.8\n");
  points_row("PLY point file", "truncated (no end_header)", "PLY header has no end_header", "no_end.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\n");
  points_row("PLY point file", "oversize size field (vertex count 10^20)", ":3: '100000000000000000000' is not a count",
             "oversize.ply", replace(ply_header, "vertex 3", "vertex 100000000000000000000"));
  points_row("PLY point file", "negative size (vertex count -3)", ":3: '-3' is not a count", "negative.ply",
             replace(ply_header, "vertex 3", "vertex -3"));
  points_row("PLY point file", "wrong dimensions (2 values for 3 properties)", ":9: expected 3 values, got 2",
             "dims.ply", ply_header + "0 0 0.8\n0.1 0\n0 0 0\n");
  points_row("PLY point file", "unknown header line", ":3: unknown PLY header line 'elephant'", "unknown.ply",
             "ply\nformat ascii 1.0\nelephant vertex 3\nend_header\n");
  points_row("PLY point file", "wrong type (text value)", ":8: 'x' is not a number", "type.ply",
             ply_header + "x 0 0.8\n0 0 0\n0 0 0\n");
  const std::string pcd_header = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nCOUNT 1 1 1\nPOINTS 2\nDATA ascii\n";
  points_row("PCD point file", "wrong magic (binary PCD)", "only DATA ascii is supported (got binary)", "binary.pcd",
             replace(pcd_header, "DATA ascii", "DATA binary"));
  points_row("PCD point file", "truncated (POINTS 2, 1 row)", "POINTS says 2 but the data has 1", "truncated.pcd",
             pcd_header + "0 0 0.8\n");
  points_row("PCD point file", "oversize size field (COUNT 2^62)", ":4: COUNT 4611686018427387904 is larger than",
             "oversize.pcd", replace(pcd_header, "COUNT 1 1 1", "COUNT 1 1 4611686018427387904"));
  points_row("PCD point file", "negative size (COUNT -1)", ":4: '-1' is not a count", "negative.pcd",
             replace(pcd_header, "COUNT 1 1 1", "COUNT 1 1 -1"));
  // Found by the point_file fuzzer (tests/fuzz/regressions/point_file/pcd_count_zero): a COUNT of 0
  // made y and z share a column index beyond the end of each row.
  points_row("PCD point file", "zero size (COUNT 0)", ":4: COUNT 0 is not positive", "zero.pcd",
             replace(pcd_header, "COUNT 1 1 1", "COUNT 2 0 0") + "8 0\n0 0\n");
  points_row("PCD point file", "wrong dimensions (2 values for 3 fields)", ":7: expected 3 values, got 2", "dims.pcd",
             pcd_header + "0 0\n0 0 0\n");
  points_row("PCD point file", "unknown header line", ":4: unknown PCD header line 'COLOURS'", "unknown.pcd",
             replace(pcd_header, "FIELDS x y z\n", "FIELDS x y z\nCOLOURS 3\n"));
  points_row("PCD point file", "wrong type (text value)", ":7: 'zz' is not a number", "type.pcd",
             pcd_header + "0 0 zz\n0 0 0\n");
  return rows;
}

}  // namespace

TEST_CASE("bad-input matrix: every reader names the input and the fault", "[reliability]") {
  Fixture fx;
  const auto rows = matrix(fx);
  CHECK(rows.size() > 80);
  for (const Row& row : rows) {
    INFO(row.input << " x " << row.fault);
    const std::string error = row.error();
    if (row.expected.empty()) {
      CHECK(error.empty());
      continue;
    }
    CHECK_THAT(error, Catch::Contains(row.expected));
    if (!row.names.empty()) CHECK_THAT(error, Catch::Contains(row.names));
  }
}

namespace {

struct CliRow {
  std::string command;  ///< shown in the matrix
  std::string fault;
  std::vector<std::string> argv;
  int exit_status;
  std::vector<std::string> stderr_has;  ///< path and fault
};

}  // namespace

TEST_CASE("bad-input matrix: CLI commands exit with the documented status and say why", "[reliability]") {
  Fixture fx;
  const std::string rt = svc_test::ropetrack_path(), rtd = svc_test::ropetrackd_path();
  const std::string d = fx.dir.string();
  fx.file("unknown.yaml", "tracking:\n  nmu_nodes: 40\n");
  fx.file("type.yaml", "tracking:\n  num_nodes: many\n");
  fx.file("nan.yaml", "tracking:\n  gate_distance: .nan\n");
  fx.file("good.yaml", "daemon:\n  source: \"synthetic:straight\"\n");
  fx.file("truncated.ply",
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
          "end_header\n0 0 0.8\n0.1 0 0.8\n");
  fx.file("nodes.xyz", "0 0 0.8\n0.1 0 0.8\n0.2 0 0.8\n");
  fx.file("type.xyz", "0 0 0.8\n0 abc 0.8\n");
  fx.file("empty.lcmlog", "");
  fx.file("text.lcmlog", "hello\n");
  // Issue 23: a 28-byte log whose one event claims 4 GB (0xFFFFFFF0 as a signed length) said only
  // "the source gave no frame".
  fx.file("claims4g.lcmlog",
          log_event("ROPETRACK_FRAME", "", 0, -1000, static_cast<int32_t>(0xFFFFFFF0u)).substr(0, 28));
  fx.file("garbage.oni", "not an ONI recording\n");
  const fs::path tum =
      fx.tum("tum_nan", "1.0 rgb/1.png\n", "1.0 depth/1.png\n", replace(kCamera, "data: [5, 0,", "data: [.nan, 0,"));
  const std::string lcm_url = "file://" + d + "/out.lcmlog?mode=w";
  // A TUM folder whose every depth image is 8-bit: each pair skipped, named, and the reason given.
  const fs::path tum8 =
      fx.tum("tum_depth8", "1.0 rgb/1.png\n1.033 rgb/2.png\n", "1.0 depth/1.png\n1.033 depth/2.png\n", kCamera);
  fs::create_directories(tum8 / "rgb");
  fs::create_directories(tum8 / "depth");
  for (const char* n : {"1.png", "2.png"}) {
    REQUIRE(cv::imwrite((tum8 / "rgb" / n).string(), cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
    REQUIRE(cv::imwrite((tum8 / "depth" / n).string(), cv::Mat(3, 4, CV_8UC1, cv::Scalar(80))));
  }
  // Twelve bad pairs: ten warning lines, then one saying the rest are only counted.
  std::string rgb12, depth12;
  for (int i = 0; i < 12; ++i) {
    rgb12 += std::to_string(1 + i) + ".0 rgb/" + std::to_string(i) + ".png\n";
    depth12 += std::to_string(1 + i) + ".0 depth/" + std::to_string(i) + ".png\n";
  }
  const fs::path tum12 = fx.tum("tum_twelve", rgb12, depth12, kCamera);  // no image exists
  const fs::path tum_scale = fx.tum("tum_scale", "1.0 rgb/1.png\n", "1.0 depth/1.png\n",
                                    replace(kCamera, "depth_scale: 5000", "depth_scale: 1e30"));
  // Tracks for eval: one with 1e308, one out of time order, one with a repeated time.
  fx.file("truth.txt", "1.0 0 0 1 0.1 0 1\n2.0 0 0 1 0.1 0 1\n");
  fx.file("huge.txt", "1.0 0 0 1 0.1 0 1\n2.0 1e308 0 1 0.1 0 1\n");
  fx.file("unsorted.txt", "2.0 0 0 1 0.1 0 1\n1.0 0 0 1 0.1 0 1\n");
  fx.file("repeated.txt", "1.0 0 0 1 0.1 0 1\n1.0 0 0 1 0.1 0 1\n");
  fs::create_directories(fx.dir / "a_folder");
  fs::create_directories(fx.dir / "full");
  fx.file("full/x.txt", "");
  const std::string folder = d + "/a_folder";
  // Without OpenNI2 in the build, oni: is refused by name before its file is looked at.
  const std::string no_openni = missing_backend("oni");
  const std::vector<CliRow> rows = {
      {"ropetrack config --check FILE",
       "unknown key",
       {rt, "config", "--check", d + "/unknown.yaml"},
       1,
       {d + "/unknown.yaml: tracking.nmu_nodes: unknown key"}},
      {"ropetrack config --check FILE",
       "missing file",
       {rt, "config", "--check", d + "/missing.yaml"},
       1,
       {d + "/missing.yaml: cannot open config file"}},
      {"ropetrack config --set k=v",
       "unknown key",
       {rt, "config", "--set", "tracking.nope=1"},
       1,
       {"--set tracking.nope: unknown key"}},
      {"ropetrackd --config FILE --check-config",
       "wrong type",
       {rtd, "--config", d + "/type.yaml", "--check-config"},
       78,
       {d + "/type.yaml: tracking.num_nodes: expected an integer"}},
      {"ropetrackd --config FILE --check-config",
       "NaN",
       {rtd, "--config", d + "/nan.yaml", "--check-config"},
       78,
       {d + "/nan.yaml", "gate_distance = nan is out of range"}},
      {"ropetrackd --config FILE",
       "missing file",
       {rtd, "--config", d + "/missing.yaml", "--lcm-url", lcm_url},
       78,
       {d + "/missing.yaml: cannot open config file"}},
      {"ropetrackd --config FILE --source URI",
       "LCM log with wrong magic",
       {rtd, "--config", d + "/good.yaml", "--source", "lcmlog:" + d + "/text.lcmlog", "--lcm-url", lcm_url},
       78,
       {d + "/text.lcmlog", "wrong magic"}},
      {"ropetrack register --cloud FILE",
       "truncated PLY",
       {rt, "register", "--cloud", d + "/truncated.ply", "--nodes", d + "/nodes.xyz"},
       1,
       {d + "/truncated.ply:", "file ends after 2 of 3 vertex lines"}},
      {"ropetrack register --nodes FILE",
       "wrong type",
       {rt, "register", "--cloud", d + "/nodes.xyz", "--nodes", d + "/type.xyz"},
       1,
       {d + "/type.xyz:2: 'abc' is not a number"}},
      {"ropetrack register --config FILE",
       "unknown key",
       {rt, "register", "--cloud", d + "/nodes.xyz", "--config", d + "/unknown.yaml"},
       1,
       {d + "/unknown.yaml: tracking.nmu_nodes"}},
      {"ropetrack play --source lcmlog:FILE",
       "empty",
       {rt, "play", "--quiet", "--source", "lcmlog:" + d + "/empty.lcmlog"},
       1,
       {d + "/empty.lcmlog", "empty file"}},
      {"ropetrack play --source lcmlog:FILE",
       "wrong magic",
       {rt, "play", "--quiet", "--source", "lcmlog:" + d + "/text.lcmlog"},
       1,
       {d + "/text.lcmlog", "wrong magic"}},
      {"ropetrack play --source lcmlog:FILE",
       "28 bytes, one event claiming 4 GB",
       {rt, "play", "--quiet", "--source", "lcmlog:" + d + "/claims4g.lcmlog"},
       1,
       {"no frame was read; the source reported 1 x corrupt region of the log skipped: " + d +
        "/claims4g.lcmlog: byte 0: negative data length -16"}},
      {"ropetrack play --source tum:DIR",
       "NaN in camera.yaml",
       {rt, "play", "--quiet", "--source", "tum:" + tum.string()},
       1,
       {tum.string() + "/camera.yaml: camera_matrix.data: NaN or Inf"}},
      {"ropetrack play --source tum:DIR",
       "every depth image 8-bit",
       {rt, "play", "--quiet", "--source", "tum:" + tum8.string()},
       1,
       {"depth/1.png: depth image is 8-bit 1-channel PNG, expected a 16-bit 1-channel PNG: pair skipped", "depth/2.png",
        "frames: 0: no frame was read; the source reported 2 x depth image is 8-bit"}},
      {"ropetrack play --source tum:DIR",
       "12 missing images",
       {rt, "play", "--quiet", "--source", "tum:" + tum12.string()},
       1,
       {"rgb/9.png: colour image: no such file: pair skipped",
        "more source events are counted in the summary, not printed",
        "frames: 0: no frame was read; the source reported 12 x colour image: no such file: pair skipped"}},
      {"ropetrackd --source tum:DIR",
       "12 missing images",
       {rtd, "--config", d + "/good.yaml", "--source", "tum:" + tum12.string(), "--lcm-url", lcm_url},
       0,
       {"warning: tum:" + tum12.string() + ": rgb/0.png: colour image: no such file: pair skipped", "rgb/9.png",
        "12 source events"}},
      {"ropetrack play --source tum:DIR",
       "depth_scale 1e30",
       {rt, "play", "--quiet", "--source", "tum:" + tum_scale.string()},
       1,
       {tum_scale.string() + "/camera.yaml: depth_scale 1e+30 is out of range [1, 100000]"}},
      {"ropetrack eval --track FILE",
       "coordinate 1e308",
       {rt, "eval", "--json", "--truth", d + "/truth.txt", "--track", d + "/huge.txt"},
       1,
       {d + "/huge.txt:2: coordinate 1e+308 is beyond 1000 m"}},
      {"ropetrack eval --track FILE",
       "timestamps not in order",
       {rt, "eval", "--truth", d + "/truth.txt", "--track", d + "/unsorted.txt"},
       1,
       {d + "/unsorted.txt:2: timestamp 1 is before the previous line's 2"}},
      {"ropetrack eval --truth FILE",
       "timestamp repeated",
       {rt, "eval", "--truth", d + "/repeated.txt", "--track", d + "/truth.txt"},
       1,
       {d + "/repeated.txt:2: timestamp 1 is the same as the previous line's 1"}},
      {"ropetrack eval --track DIR",
       "a directory",
       {rt, "eval", "--truth", d + "/truth.txt", "--track", folder},
       1,
       {folder + ": is a directory, expected a file"}},
      {"ropetrack eval --occlusion DIR",
       "a directory",
       {rt, "eval", "--truth", d + "/truth.txt", "--track", d + "/truth.txt", "--occlusion", folder},
       1,
       {folder + ": is a directory, expected a file"}},
      {"ropetrack register --cloud DIR",
       "a directory",
       {rt, "register", "--cloud", folder},
       1,
       {folder + ": is a directory, expected a file"}},
      {"ropetrack export LOG",
       "a directory",
       {rt, "export", folder, "--track", d + "/exported.txt"},
       1,
       {folder + ": is a directory, expected a file"}},
      {"ropetrack play --source lcmlog:DIR",
       "a directory",
       {rt, "play", "--quiet", "--source", "lcmlog:" + folder},
       1,
       {folder + "': not a file: is a directory, expected a file"}},
      {"ropetrack play --source oni:DIR",
       "a directory",
       {rt, "play", "--quiet", "--source", "oni:" + folder},
       1,
       {no_openni.empty() ? folder + "': is a directory, expected a file" : no_openni}},
      {"ropetrack play --config DIR",
       "a directory",
       {rt, "play", "--quiet", "--source", "synthetic:static", "--config", folder},
       1,
       {folder + ": is a directory, expected a config file"}},
      {"ropetrack synth SCENE DIR",
       "folder not empty",
       {rt, "synth", "static", d + "/full", "--frames", "1"},
       1,
       {d + "/full: folder is not empty", "--force"}},
      {"ropetrack play --source oni:FILE",
       "not an ONI file",
       {rt, "play", "--quiet", "--source", "oni:" + d + "/garbage.oni"},
       1,
       {d + "/garbage.oni", no_openni.empty() ? "is not an OpenNI recording (.oni)" : no_openni}},
  };
  for (const CliRow& row : rows) {
    INFO(row.command << " x " << row.fault);
    const fs::path out = fx.dir / "stdout", err = fx.dir / "stderr";
    svc_test::Child child(row.argv, {"LCM_DEFAULT_URL=" + lcm_url}, out, err);
    const auto status = child.wait_exit(std::chrono::milliseconds(20000));
    REQUIRE(status.has_value());  // no hang
    const std::string stderr_text = svc_test::read_text(err);
    INFO("stderr: " << stderr_text);
    CHECK(svc_test::exit_code(*status) == row.exit_status);
    for (const auto& text : row.stderr_has) CHECK_THAT(stderr_text, Catch::Contains(text));
  }
}
