#pragma once
// The header of a PNG or JPEG file, read without decoding the image: a source can compare an
// image's size and type with what it expects (a TUM folder's camera.yaml) before it spends the
// memory a decode takes (a 1 MB PNG of 20000x20000 pixels decodes to 1.2 GB).
#include <cstddef>
#include <string>

namespace ropetrack::formats {

struct ImageHeader {
  enum class Format { kPng, kJpeg };
  Format format = Format::kPng;
  int width = 0, height = 0;
  int bit_depth = 0;  ///< bits per sample (PNG 1..16, JPEG 8 or 12)
  int channels = 0;  ///< samples per pixel after decoding (a PNG palette counts as 3)
};
const char* to_string(ImageHeader::Format format);

/// How much of a file parse_image_header may need: a PNG's IHDR is in its first 33 bytes; a JPEG's
/// frame header follows its application segments (EXIF and ICC profiles), looked for this far.
inline constexpr size_t kImageHeaderBytes = 256 * 1024;

/// Parses the first bytes of an image file. Returns false and sets `error` (without a file name:
/// "empty file", "not a PNG or JPEG image", "PNG header truncated", ...) when they are not the
/// start of a PNG or a baseline/progressive JPEG with a frame header within the bytes given.
bool parse_image_header(const unsigned char* data, size_t size, ImageHeader& header, std::string* error);

/// Reads up to kImageHeaderBytes of `path` (a regular file; refuses a directory, FIFO or device by
/// name in `error`) and parses them.
bool read_image_header(const std::string& path, ImageHeader& header, std::string* error);

/// "640x480 16-bit 1-channel PNG"
std::string describe(const ImageHeader& header);

}  // namespace ropetrack::formats
