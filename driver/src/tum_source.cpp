#include "ropetrack/driver/tum_source.hpp"

#include "ropetrack/driver/camera_info.hpp"  // read_source_text_file
#include "ropetrack/formats/tum.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

namespace ropetrack {
namespace {

constexpr double kMaxPairGap = 0.02;  // s, as TUM's associate.py

}  // namespace

TumSource::TumSource(const std::string& dir, const SourceOptions& options) : dir_(dir), pacer_(options.realtime) {
  namespace fs = std::filesystem;
  if (dir.empty() || !fs::is_directory(dir)) {
    throw SourceError(SourceError::Kind::kFatal, "source 'tum:" + dir + "': not a directory");
  }
  try {
    camera_ = parse_tum_camera_yaml(read_source_text_file(dir + "/camera.yaml"), dir + "/camera.yaml");
    const auto rgb = parse_tum_index(read_source_text_file(dir + "/rgb.txt"), dir + "/rgb.txt");
    const auto depth = parse_tum_index(read_source_text_file(dir + "/depth.txt"), dir + "/depth.txt");
    // Pair each colour image with the nearest depth image (both lists are sorted).
    size_t j = 0;
    for (const auto& c : rgb) {
      while (j + 1 < depth.size() && std::abs(depth[j + 1].timestamp - c.timestamp) <= std::abs(depth[j].timestamp - c.timestamp)) ++j;
      if (!depth.empty() && std::abs(depth[j].timestamp - c.timestamp) <= kMaxPairGap) {
        pairs_.push_back({c.timestamp, c.file, depth[j].file});
      }
    }
  } catch (const SourceError&) {
    throw;
  } catch (const std::exception& e) {
    throw SourceError(SourceError::Kind::kFatal, e.what());
  }
  if (pairs_.empty()) {
    throw SourceError(SourceError::Kind::kFatal, "source 'tum:" + dir + "': no colour/depth pairs within 20 ms");
  }
}

SourceStatus TumSource::read(RgbdFrame& frame) {
  // A bad image ends the stream for this frame only: it is skipped and the next one tried.
  while (next_ < pairs_.size()) {
    const Pair& p = pairs_[next_];
    const auto index = next_++;
    cv::Mat bgr = cv::imread(dir_ + "/" + p.rgb, cv::IMREAD_COLOR);
    cv::Mat depth = cv::imread(dir_ + "/" + p.depth, cv::IMREAD_ANYDEPTH);
    if (bgr.empty() || depth.empty() || depth.type() != CV_16UC1 || bgr.size() != depth.size() ||
        bgr.cols != camera_.intrinsics.width || bgr.rows != camera_.intrinsics.height) {
      ++skipped_;
      continue;
    }
    frame.bgr = bgr;
    if (camera_.depth_scale == 1000.0) {
      frame.depth_mm = depth;
    } else {
      depth.convertTo(frame.depth_mm, CV_16UC1, 1000.0 / camera_.depth_scale);
    }
    frame.intrinsics = camera_.intrinsics;
    frame.utime = static_cast<int64_t>(std::llround(p.timestamp * 1e6));
    frame.sequence = static_cast<int64_t>(index);
    pacer_.wait_for(frame.utime);
    return SourceStatus::kFrame;
  }
  return SourceStatus::kEndOfStream;
}

}  // namespace ropetrack
