// Fuzz target: the TUM folder: rgb.txt / depth.txt index files, camera.yaml, a whole folder
// opened as a TumSource (the input split into its three files), and the PNG / JPEG header check
// that runs before an image is decoded.
// Contract: parsed values, or std::runtime_error (SourceError for the folder) whose message starts
// with the file's name; the folder never reads outside itself; an accepted camera has a
// depth_scale in range; an accepted image header has a size, depth and channel count a decoder
// could produce, a refused one says why.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core/utils/logger.hpp>

#include "fuzz_util.hpp"
#include "ropetrack/driver/tum_source.hpp"
#include "ropetrack/formats/image_header.hpp"

using ropetrack::driver::SourceError;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;
using ropetrack::driver::TumSource;
using ropetrack::formats::describe;
using ropetrack::formats::ImageHeader;
using ropetrack::formats::kMaxDepthScale;
using ropetrack::formats::kMinDepthScale;
using ropetrack::formats::parse_image_header;
using ropetrack::formats::parse_tum_camera_yaml;
using ropetrack::formats::parse_tum_index;
using ropetrack::formats::TumCamera;

using namespace ropetrack;

namespace {

const std::filesystem::path& temp_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("ropetrack-tum-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(temp_dir(), ec);
    });
    // The folder's images do not exist: imread's warnings are expected, not news.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    return d;
  }();
  return dir;
}

void write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

void index(const std::string& text) {
  try {
    const auto entries = parse_tum_index(text, "rgb.txt");
    for (size_t i = 0; i < entries.size(); ++i) {
      const auto& e = entries[i];
      if (!std::isfinite(e.timestamp) || e.timestamp < 0 || e.file.empty() || e.file[0] == '/' ||
          e.file.find("..") != std::string::npos || (i && e.timestamp < entries[i - 1].timestamp)) {
        fuzz::violation("index entry accepted: " + e.file);
      }
    }
  } catch (const std::runtime_error& e) {
    if (!fuzz::names_input(e.what(), "rgb.txt:"))
      fuzz::violation(std::string("error does not name rgb.txt: ") + e.what());
  }
}

void camera(const std::string& text) {
  try {
    const TumCamera cam = parse_tum_camera_yaml(text, "camera.yaml");
    std::string error;
    if (!cam.intrinsics.is_valid(&error)) fuzz::violation("invalid intrinsics accepted: " + error);
    if (!(cam.depth_scale >= kMinDepthScale && cam.depth_scale <= kMaxDepthScale))
      fuzz::violation("bad depth_scale accepted");
    for (const auto& w : cam.warnings) {
      if (w.empty()) fuzz::violation("empty camera warning");
    }
  } catch (const std::runtime_error& e) {
    if (!fuzz::names_input(e.what(), "camera.yaml:"))
      fuzz::violation(std::string("error does not name camera.yaml: ") + e.what());
  }
}

void folder(const std::string& text) {
  // rgb.txt, depth.txt and camera.yaml separated by NUL bytes.
  std::string parts[3];
  size_t part = 0;
  for (char c : text) {
    if (c == '\0' && part < 2)
      ++part;
    else
      parts[part] += c;
  }
  const auto& dir = temp_dir();
  write(dir / "rgb.txt", parts[0]);
  write(dir / "depth.txt", parts[1]);
  write(dir / "camera.yaml", parts[2]);
  try {
    TumSource source(dir.string(), SourceOptions{});
    RgbdFrame frame;
    while (source.read(frame) == SourceStatus::kFrame) {
      std::string error;
      if (!frame.is_valid(&error)) fuzz::violation("TUM frame invalid: " + error);
    }
  } catch (const SourceError& e) {
    if (std::string(e.what()).find(dir.string()) == std::string::npos) {
      fuzz::violation(std::string("error does not name the folder: ") + e.what());
    }
  }
}

void image_header(const std::string& bytes) {
  ImageHeader h;
  std::string error;
  if (parse_image_header(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), h, &error)) {
    const bool png = h.format == ImageHeader::Format::kPng;
    if (h.width <= 0 || h.height <= 0 || (!png && (h.width > 65535 || h.height > 65535)))
      fuzz::violation("image size accepted: " + describe(h));
    if (h.channels < 1 || h.channels > 4) fuzz::violation("channel count accepted: " + describe(h));
    const bool depth_ok =
        png ? (h.bit_depth == 1 || h.bit_depth == 2 || h.bit_depth == 4 || h.bit_depth == 8 || h.bit_depth == 16)
            : (h.bit_depth == 8 || h.bit_depth == 12 || h.bit_depth == 16);
    if (!depth_ok) fuzz::violation("bit depth accepted: " + describe(h));
  } else if (error.empty()) {
    fuzz::violation("image header refused without a reason");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes bytes(data, size);
  const unsigned mode = bytes.pick(4);
  const std::string text = bytes.rest_text();
  if (mode == 0)
    index(text);
  else if (mode == 1)
    camera(text);
  else if (mode == 2)
    folder(text);
  else
    image_header(text);
  return 0;
}
