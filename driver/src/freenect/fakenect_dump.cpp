#include "ropetrack/driver/fakenect_dump.hpp"

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ropetrack/driver/camera_info.hpp"  // read_source_text_file
#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/kinect_depth_model.hpp"

namespace ropetrack::driver {
namespace {

namespace fs = std::filesystem;

constexpr size_t kColorBytes = static_cast<size_t>(kinect::kWidth) * kinect::kHeight * 3;
constexpr size_t kDepthBytes = static_cast<size_t>(kinect::kWidth) * kinect::kHeight * 2;

std::string errno_text() { return std::strerror(errno); }

/// fakenect parses a name with sscanf("%c-%lf-%u-%*s"): a type letter, '-', a number, '-', an
/// unsigned integer. The same check, stricter about what follows the letter.
bool parse_name(const std::string& name, char* type, double* time, uint32_t* ts) {
  if (name.size() < 5 || name[1] != '-') return false;
  *type = name[0];
  const char* p = name.c_str() + 2;
  char* end = nullptr;
  errno = 0;
  *time = std::strtod(p, &end);
  if (end == p || errno != 0 || *end != '-' || !std::isfinite(*time)) return false;
  p = end + 1;
  if (*p < '0' || *p > '9') return false;
  const unsigned long long v = std::strtoull(p, &end, 10);
  if (errno != 0 || v > UINT32_MAX) return false;
  *ts = static_cast<uint32_t>(v);
  return true;
}

/// "P6 640 480 255" / "P5 640 480 65535": magic, width, height, maxval on one line.
bool header_ok(const std::string& header, const char* magic) {
  std::istringstream in(header);
  std::string m;
  int w = 0, h = 0, maxval = 0;
  in >> m >> w >> h >> maxval;
  return in && m == magic && w == kinect::kWidth && h == kinect::kHeight && maxval > 0;
}

}  // namespace

FakenectDumpInfo check_fakenect_dump(const std::string& dir) {
  const std::string where = "fakenect dump '" + dir + "'";
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) throw std::runtime_error(where + ": not a directory");
  const fs::path index_path = fs::path(dir) / "INDEX.txt";
  if (!fs::exists(fs::symlink_status(index_path, ec)))
    throw std::runtime_error(where + ": no INDEX.txt (not a fakenect dump?)");
  std::string all;
  try {
    all = read_source_text_file(index_path.string());  // a regular file within the size cap
  } catch (const SourceError& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  if (all.empty()) throw std::runtime_error(where + ": INDEX.txt is empty (no frames)");
  double previous_time = 0;

  FakenectDumpInfo info;
  size_t start = 0;
  int line_no = 0;
  while (start < all.size()) {
    size_t end = all.find('\n', start);
    if (end == std::string::npos) end = all.size();
    const std::string line = all.substr(start, end - start);
    start = end + 1;
    ++line_no;
    const std::string at = where + ": INDEX.txt:" + std::to_string(line_no);
    if (line.empty()) throw std::runtime_error(at + ": empty line (fakenect would stop replaying there)");
    char type = 0;
    double time = 0;
    uint32_t ts = 0;
    if (!parse_name(line, &type, &time, &ts) || (type != 'r' && type != 'd' && type != 'a'))
      throw std::runtime_error(at + ": '" + line +
                               "' is not a fakenect file name (r-TIME-TS.ppm, d-TIME-TS.pgm or a-TIME-TS.dump)");
    if (line.find('/') != std::string::npos)
      throw std::runtime_error(at + ": '" + line + "' must name a file in the folder itself");
    if (line_no > 1 && time - previous_time > info.longest_gap) {
      info.longest_gap = time - previous_time;
      info.longest_gap_line = line_no;
    }
    previous_time = time;
    const fs::path file = fs::path(dir) / line;
    // Checked before it is opened: opening a FIFO blocks, and a device never ends.
    const auto status = fs::status(file, ec);
    if (fs::exists(status) && !fs::is_regular_file(status)) {
      throw std::runtime_error(at + ": '" + line + "' is not a regular file (a FIFO or device is not read)");
    }
    std::ifstream in(file, std::ios::binary);
    if (!in || !fs::is_regular_file(status)) {
      const bool cr = line.back() == '\r';
      throw std::runtime_error(at + ": cannot open '" + line + "'" +
                               (cr ? " (INDEX.txt has CRLF line ends; fakenect needs LF)" : ""));
    }
    if (type == 'a') {
      ++info.accel_records;
      continue;
    }
    std::string header;
    std::getline(in, header);
    const bool depth = type == 'd';
    if (!in || !header_ok(header, depth ? "P5" : "P6"))
      throw std::runtime_error(at + ": '" + line + "': expected the one-line header \"" +
                               (depth ? "P5 640 480 65535" : "P6 640 480 255") + "\"");
    const auto data_start = in.tellg();
    in.seekg(0, std::ios::end);
    const auto data_bytes = static_cast<size_t>(in.tellg() - data_start);
    const size_t expected = depth ? kDepthBytes : kColorBytes;
    if (data_bytes != expected)
      throw std::runtime_error(at + ": '" + line + "' holds " + std::to_string(data_bytes) +
                               " bytes after its header, expected " + std::to_string(expected) +
                               (depth ? " (640x480 16-bit raw disparity)" : " (640x480 RGB)") +
                               (data_bytes < expected ? ": truncated" : ""));
    ++(depth ? info.depth_frames : info.color_frames);
  }
  if (info.depth_frames == 0 || info.color_frames == 0)
    throw std::runtime_error(where + ": INDEX.txt names " + std::to_string(info.depth_frames) + " depth and " +
                             std::to_string(info.color_frames) + " colour frames; both are needed");
  info.has_camera_info = fs::is_regular_file(fs::path(dir) / "camera_info.yaml", ec);
  return info;
}

struct FakenectDumpWriter::Impl {
  std::string dir;
  std::FILE* index = nullptr;
  int frames = 0;
  bool camera_info_written = false;
  std::vector<uint8_t> buffer;

  void write_file(const std::string& name, const std::string& header, const void* data, size_t bytes) {
    const std::string path = dir + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) throw std::runtime_error("fakenect dump: cannot create " + path + ": " + errno_text());
    const bool ok =
        std::fwrite(header.data(), 1, header.size(), f) == header.size() && std::fwrite(data, 1, bytes, f) == bytes;
    const std::string error = ok ? "" : errno_text();
    if (std::fclose(f) != 0 || !ok)
      throw std::runtime_error("fakenect dump: cannot write " + path + ": " + (ok ? errno_text() : error));
  }

  void add_to_index(const std::string& name) {
    if (std::fprintf(index, "%s\n", name.c_str()) < 0 || std::fflush(index) != 0)
      throw std::runtime_error("fakenect dump: cannot write " + dir + "/INDEX.txt: " + errno_text());
  }

  void write_camera_info(const CameraIntrinsics& k) {
    const std::string path = dir + "/camera_info.yaml";
    std::ofstream out(path);
    out << std::setprecision(17);
    const auto& d = k.distortion;
    out << "# ROS camera_info of the colour grid the depth of this fakenect dump is registered to\n"
        << "image_width: " << k.width << "\n"
        << "image_height: " << k.height << "\n"
        << "camera_name: kinect_rgb\n"
        << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << k.fx << ", 0, " << k.cx << ", 0, " << k.fy << ", "
        << k.cy << ", 0, 0, 1]\n"
        << "distortion_model: plumb_bob\n"
        << "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [" << d[0] << ", " << d[1] << ", " << d[2] << ", "
        << d[3] << ", " << d[4] << "]\n"
        << "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
        << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << k.fx << ", 0, " << k.cx << ", 0, 0, " << k.fy
        << ", " << k.cy << ", 0, 0, 0, 1, 0]\n";
    out.close();
    if (!out) throw std::runtime_error("fakenect dump: cannot write " + path + ": " + errno_text());
    camera_info_written = true;
  }
};

FakenectDumpWriter::FakenectDumpWriter(const std::string& dir) : impl_(std::make_unique<Impl>()) {
  impl_->dir = dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error("fakenect dump: cannot create directory " + dir + (ec ? ": " + ec.message() : ""));
  const std::string index = dir + "/INDEX.txt";
  if (fs::exists(index, ec))
    throw std::runtime_error("fakenect dump: " + index + " exists; not overwriting a dump (use another folder)");
  impl_->index = std::fopen(index.c_str(), "wx");
  if (impl_->index == nullptr) throw std::runtime_error("fakenect dump: cannot create " + index + ": " + errno_text());
}

FakenectDumpWriter::~FakenectDumpWriter() {
  if (impl_->index != nullptr) std::fclose(impl_->index);
}

void FakenectDumpWriter::write(const RgbdFrame& frame) {
  Impl& s = *impl_;
  if (s.index == nullptr) throw std::runtime_error("fakenect dump: " + s.dir + " is closed");
  if (frame.bgr.type() != CV_8UC3 || frame.depth_mm.type() != CV_16UC1 || frame.bgr.cols != kinect::kWidth ||
      frame.bgr.rows != kinect::kHeight || frame.depth_mm.size() != frame.bgr.size())
    throw std::runtime_error("fakenect dump: " + s.dir + ": frame " + std::to_string(frame.sequence) + " is " +
                             std::to_string(frame.bgr.cols) + "x" + std::to_string(frame.bgr.rows) +
                             "; fakenect replays 640x480 colour (8-bit) and depth (16-bit) only");
  if (!s.camera_info_written) s.write_camera_info(frame.intrinsics);

  // Names as fakenect-record makes them: TYPE-TIME-TS.EXT, TIME in seconds ("%f"), TS the camera
  // clock (60 MHz ticks, wrapping at 2^32 like the device's).
  const double time = static_cast<double>(frame.utime) * 1e-6;
  const auto ticks = static_cast<uint32_t>(
      static_cast<uint64_t>(std::llround(static_cast<double>(frame.utime) * (kKinectTicksPerSecond / 1e6))) &
      0xffffffffULL);
  char stem[96];
  std::snprintf(stem, sizeof(stem), "-%f-%" PRIu32, time, ticks);

  s.buffer.resize(kColorBytes);
  for (int y = 0; y < kinect::kHeight; ++y) {
    const cv::Vec3b* in = frame.bgr.ptr<cv::Vec3b>(y);
    uint8_t* out = s.buffer.data() + static_cast<size_t>(y) * kinect::kWidth * 3;
    for (int x = 0; x < kinect::kWidth; ++x) {
      out[3 * x + 0] = in[x][2];
      out[3 * x + 1] = in[x][1];
      out[3 * x + 2] = in[x][0];
    }
  }
  const std::string rgb_name = std::string("r") + stem + ".ppm";
  s.write_file(rgb_name, "P6 640 480 255\n", s.buffer.data(), kColorBytes);

  std::vector<uint16_t> raw(static_cast<size_t>(kinect::kWidth) * kinect::kHeight);
  for (int y = 0; y < kinect::kHeight; ++y) {
    const uint16_t* in = frame.depth_mm.ptr<uint16_t>(y);
    uint16_t* out = raw.data() + static_cast<size_t>(y) * kinect::kWidth;
    for (int x = 0; x < kinect::kWidth; ++x) out[x] = kinect::default_raw_from_mm(in[x]);
  }
  const std::string depth_name = std::string("d") + stem + ".pgm";
  s.write_file(depth_name, "P5 640 480 65535\n", raw.data(), kDepthBytes);  // host order, as fakenect reads it

  s.add_to_index(rgb_name);
  s.add_to_index(depth_name);
  ++s.frames;
}

int FakenectDumpWriter::frames() const { return impl_->frames; }
const std::string& FakenectDumpWriter::dir() const { return impl_->dir; }

void FakenectDumpWriter::close() {
  if (impl_->index == nullptr) return;
  const int rc = std::fclose(impl_->index);
  impl_->index = nullptr;
  if (rc != 0) throw std::runtime_error("fakenect dump: cannot close " + impl_->dir + "/INDEX.txt: " + errno_text());
}

}  // namespace ropetrack::driver
