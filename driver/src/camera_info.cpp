#include "ropetrack/driver/camera_info.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/formats/tum.hpp"

namespace ropetrack::driver {
using ropetrack::formats::kMaxTumTextBytes;
using ropetrack::formats::parse_tum_camera_yaml;

std::string read_source_text_file(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw SourceError(SourceError::Kind::kFatal, path + ": cannot open (no such file)");
  if (std::filesystem::is_directory(status))
    throw SourceError(SourceError::Kind::kFatal, path + ": is a directory, expected a file");
  if (!std::filesystem::is_regular_file(status)) {
    throw SourceError(SourceError::Kind::kFatal, path + ": not a regular file (a FIFO or device is not read)");
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && static_cast<long long>(size) > kMaxTumTextBytes) {
    throw SourceError(SourceError::Kind::kFatal, path + ": " + std::to_string(size) + " bytes is larger than the " +
                                                     std::to_string(kMaxTumTextBytes >> 20) +
                                                     " MB limit of an index or camera file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SourceError(SourceError::Kind::kFatal, path + ": cannot open");
  std::string text(static_cast<size_t>(std::min<long long>(static_cast<long long>(size), kMaxTumTextBytes)), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

CameraIntrinsics load_camera_info(const std::string& path) {
  const std::string text = read_source_text_file(path);
  try {
    return parse_tum_camera_yaml(text, path).intrinsics;
  } catch (const SourceError&) {
    throw;
  } catch (const std::exception& e) {
    throw SourceError(SourceError::Kind::kFatal, e.what());
  }
}

void check_camera_info_size(const CameraIntrinsics& k, const std::string& path, int width, int height,
                            const std::string& grid) {
  if (k.width == width && k.height == height) return;
  throw SourceError(SourceError::Kind::kFatal, path + ": image " + std::to_string(k.width) + "x" +
                                                   std::to_string(k.height) + ", but " + grid + " is " +
                                                   std::to_string(width) + "x" + std::to_string(height));
}

CameraIntrinsics load_camera_info(const std::string& path, int width, int height, const std::string& grid) {
  const CameraIntrinsics k = load_camera_info(path);
  check_camera_info_size(k, path, width, height, grid);
  return k;
}

}  // namespace ropetrack::driver
