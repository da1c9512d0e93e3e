#pragma once
// How an RgbdFrame's images go into a rgbd_frame_t (docs/design.md, "File formats", frames):
// raw (the default), lossless (both images filtered and zstd-compressed: the frame decodes bit for
// bit) or colour as JPEG with the depth lossless.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "bot_core/image_t.hpp"

namespace ropetrack::wire {

enum class FrameCompression : uint8_t {
  kNone = 0,  ///< colour PIXEL_FORMAT_RGB, depth LE_GRAY16, as they are (about 1.5 MB at 640×480)
  kLossless = 1,  ///< both images delta-filtered and zstd-compressed (metadata compression=delta-zstd)
  kJpeg = 2,  ///< colour PIXEL_FORMAT_MJPEG at jpeg_quality, depth as kLossless
};

struct FrameEncoding {
  FrameCompression compression = FrameCompression::kNone;
  int jpeg_quality = 90;  ///< 1..100, kJpeg only
};

const char* to_string(FrameCompression compression);
/// "none", "lossless" or "jpeg"; false for anything else.
bool parse_frame_compression(const std::string& text, FrameCompression& out);

/// The metadata key and value that mark an image's data as compressed (its pixelformat, width,
/// height and row_stride describe the decoded image).
inline constexpr const char* kCompressionKey = "compression";
inline constexpr const char* kDeltaZstd = "delta-zstd";

/// An image_t with the geometry of `mat` (utime, width, height, row_stride = width × element size,
/// pixelformat) and no data or metadata yet: what raw and compressed images share.
bot_core::image_t image_header(int64_t utime, const cv::Mat& mat, int32_t pixelformat);

/// A bot_core image of `mat` (CV_8UC3 with `pixelformat` BGR or RGB, or CV_16UC1 with LE_GRAY16),
/// delta-filtered and zstd-compressed: each sample minus its left neighbour's (the first of a row
/// minus the one above it, the first of the image as is), modulo 2^bits; 16-bit samples then as
/// two planes, all low bytes and then all high bytes; then one zstd frame at level 1.
bot_core::image_t compress_image(int64_t utime, const cv::Mat& mat, int32_t pixelformat);

/// True if the image's metadata says it is compressed (with which codec in `codec`).
bool image_compression(const bot_core::image_t& img, std::string& codec);

/// The decoded samples of a delta-zstd image of `type` (CV_8UC3 or CV_16UC1), its size and
/// row_stride already checked against each other; false, with `error` naming `name` and the fault,
/// for data that is not one zstd frame of exactly row_stride × height bytes.
bool decompress_image(const bot_core::image_t& img, int type, const char* name, cv::Mat& out, std::string* error);

}  // namespace ropetrack::wire
