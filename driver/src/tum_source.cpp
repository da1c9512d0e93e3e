#include "ropetrack/driver/tum_source.hpp"

#include "ropetrack/formats/gripper_file.hpp"

#include "ropetrack/driver/camera_info.hpp"  // read_source_text_file
#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/formats/image_header.hpp"
#include "ropetrack/formats/tum.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

namespace ropetrack::driver {
using ropetrack::formats::ImageHeader;
using ropetrack::formats::parse_gripper_file;
using ropetrack::formats::parse_tum_camera_yaml;
using ropetrack::formats::parse_tum_index;
using ropetrack::formats::read_image_header;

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
    const std::string grippers_path = dir + "/grippers.txt";
    std::error_code ec;
    if (fs::exists(fs::symlink_status(grippers_path, ec))) {
      // A file is kept whole (a live stream's timeline keeps its last max_samples).
      GripperTimeline::Options whole_file;
      whole_file.max_samples = std::numeric_limits<size_t>::max();
      grippers_ = GripperTimeline(whole_file);
      for (const GripperSample& sample : parse_gripper_file(read_source_text_file(grippers_path), grippers_path)) {
        // The parser has checked each line; a file of more grippers than a timeline keeps is refused.
        if (grippers_.add(sample) == GripperTimeline::Added::kTooManyGrippers) {
          throw SourceError(
              SourceError::Kind::kFatal,
              grippers_path + ": more than " + std::to_string(grippers_.options().max_grippers) + " grippers");
        }
      }
    }
    // Pair each colour image with the nearest depth image (both lists are sorted).
    size_t j = 0;
    for (const auto& c : rgb) {
      while (j + 1 < depth.size() &&
             std::abs(depth[j + 1].timestamp - c.timestamp) <= std::abs(depth[j].timestamp - c.timestamp))
        ++j;
      if (!depth.empty() && std::abs(depth[j].timestamp - c.timestamp) <= kMaxPairGap) {
        pairs_.push_back({c.timestamp, c.file, depth[j].file});
      }
    }
  } catch (const SourceError&) {
    throw;
  } catch (const std::exception& e) {
    throw SourceError(SourceError::Kind::kFatal, e.what());
  }
  for (const std::string& w : camera_.warnings) events_.push_back({dir + "/camera.yaml", w});
  if (pairs_.empty()) {
    throw SourceError(SourceError::Kind::kFatal, "source 'tum:" + dir + "': no colour/depth pairs within 20 ms");
  }
}

std::string TumSource::check_headers(const Pair& p, std::string& subject) {
  const int want_w = camera_.intrinsics.width, want_h = camera_.intrinsics.height;
  const std::string camera_size = std::to_string(want_w) + "x" + std::to_string(want_h);
  for (const std::string* file : {&p.rgb, &p.depth}) {
    const bool is_depth = file == &p.depth;
    subject = *file;
    ImageHeader h;
    std::string error;
    if (!read_image_header(dir_ + "/" + *file, h, &error))
      return (is_depth ? "depth image: " : "colour image: ") + error;
    const std::string size = std::to_string(h.width) + "x" + std::to_string(h.height);
    int* last = last_size_[is_depth ? 1 : 0];
    const bool changed = last[0] != 0 && (h.width != last[0] || h.height != last[1]);
    const std::string previous = std::to_string(last[0]) + "x" + std::to_string(last[1]);
    last[0] = h.width;
    last[1] = h.height;
    if (h.width != want_w || h.height != want_h) {
      // The first image of a new size says so; later ones of that size say only that they differ.
      return (changed ? "image size changed from " + previous + " to " + size : size + " image") +
             ", camera.yaml says " + camera_size;
    }
    if (is_depth && (h.format != ImageHeader::Format::kPng || h.bit_depth != 16 || h.channels != 1)) {
      return "depth image is " + std::to_string(h.bit_depth) + "-bit " + std::to_string(h.channels) + "-channel " +
             to_string(h.format) + ", expected a 16-bit 1-channel PNG";
    }
  }
  subject.clear();
  return "";
}

std::vector<SourceEvent> TumSource::take_events() {
  std::vector<SourceEvent> out;
  out.swap(events_);
  return out;
}

SourceStatus TumSource::read(RgbdFrame& frame) {
  // A bad pair is skipped (and reported as an event naming the file) and the next one tried. The
  // headers are checked first: an image of another size or type is never decoded.
  while (next_ < pairs_.size()) {
    const Pair& p = pairs_[next_];
    const auto index = next_++;
    std::string subject;
    std::string why = check_headers(p, subject);
    cv::Mat bgr, depth;
    if (why.empty()) {
      bgr = cv::imread(dir_ + "/" + p.rgb, cv::IMREAD_COLOR);
      depth = bgr.empty() ? cv::Mat() : cv::imread(dir_ + "/" + p.depth, cv::IMREAD_ANYDEPTH);
      if (bgr.empty() || depth.empty()) {
        subject = bgr.empty() ? p.rgb : p.depth;
        why = "cannot be decoded (truncated or corrupt)";
      } else if (depth.type() != CV_16UC1 || bgr.cols != camera_.intrinsics.width ||
                 bgr.rows != camera_.intrinsics.height || depth.size() != bgr.size()) {
        subject = p.depth;  // the header said otherwise
        why = "decoded image does not match its header";
      }
    }
    if (!why.empty()) {
      ++skipped_;
      events_.push_back({printable(subject), why + ": pair skipped"});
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
    frame.grippers = grippers_.at(frame.utime);
    pacer_.wait_for(frame.utime);
    return SourceStatus::kFrame;
  }
  return SourceStatus::kEndOfStream;
}

}  // namespace ropetrack::driver
