#include "ropetrack/formats/image_header.hpp"

#include "ropetrack/formats/input_file.hpp"
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>

namespace ropetrack::formats {
namespace {

uint32_t be32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
unsigned be16(const unsigned char* p) { return (unsigned{p[0]} << 8) | unsigned{p[1]}; }

bool fail(std::string* error, const std::string& text) {
  if (error) *error = text;
  return false;
}

bool parse_png(const unsigned char* d, size_t size, ImageHeader& h, std::string* error) {
  // Signature (8), then the IHDR chunk: length (4) "IHDR" width (4) height (4) depth (1) colour type (1).
  if (size < 8 + 8 + 10) return fail(error, "PNG header truncated (" + std::to_string(size) + " bytes)");
  if (be32(d + 8) != 13 || std::memcmp(d + 12, "IHDR", 4) != 0) return fail(error, "PNG without an IHDR chunk first");
  const uint32_t w = be32(d + 16), ht = be32(d + 20);
  if (w == 0 || ht == 0 || w > 0x7fffffffu || ht > 0x7fffffffu) {
    return fail(error, "PNG size " + std::to_string(w) + "x" + std::to_string(ht) + " is not valid");
  }
  const int depth = d[24], type = d[25];
  int channels = 0;
  switch (type) {
    case 0: channels = 1; break;  // grey
    case 2: channels = 3; break;  // RGB
    case 3: channels = 3; break;  // palette, decoded to RGB
    case 4: channels = 2; break;  // grey + alpha
    case 6: channels = 4; break;  // RGBA
    default: return fail(error, "PNG colour type " + std::to_string(type) + " is not valid");
  }
  if (depth != 1 && depth != 2 && depth != 4 && depth != 8 && depth != 16) {
    return fail(error, "PNG bit depth " + std::to_string(depth) + " is not valid");
  }
  h.format = ImageHeader::Format::kPng;
  h.width = static_cast<int>(w);
  h.height = static_cast<int>(ht);
  h.bit_depth = depth;
  h.channels = channels;
  return true;
}

bool parse_jpeg(const unsigned char* d, size_t size, ImageHeader& h, std::string* error) {
  // Segments after SOI: 0xFF marker, then (for all but the standalone markers) a 16-bit length
  // that counts itself. The frame header (SOFn) holds precision, height, width, components.
  size_t at = 2;
  while (at + 4 <= size) {
    if (d[at] != 0xFF)
      return fail(error, "JPEG segment at byte " + std::to_string(at) + " does not start with a marker");
    const unsigned marker = d[at + 1];
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
      at += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) return fail(error, "JPEG without a frame header before its image data");
    const unsigned length = be16(d + at + 2);
    if (length < 2)
      return fail(error, "JPEG segment length " + std::to_string(length) + " at byte " + std::to_string(at));
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (length < 8 || at + 2 + 8 > size) return fail(error, "JPEG frame header truncated");
      const unsigned char* f = d + at + 4;
      const int precision = f[0];
      const unsigned ht = be16(f + 1), w = be16(f + 3);
      const int components = f[5];
      if (w == 0 || ht == 0)
        return fail(error, "JPEG size " + std::to_string(w) + "x" + std::to_string(ht) + " is not valid");
      if (precision != 8 && precision != 12 && precision != 16)
        return fail(error, "JPEG precision " + std::to_string(precision) + " is not valid");
      if (components != 1 && components != 3 && components != 4) {
        return fail(error, "JPEG with " + std::to_string(components) + " components");
      }
      h.format = ImageHeader::Format::kJpeg;
      h.width = static_cast<int>(w);
      h.height = static_cast<int>(ht);
      h.bit_depth = precision;
      h.channels = components;
      return true;
    }
    at += 2 + length;
  }
  return fail(error, at >= kImageHeaderBytes ? "JPEG without a frame header in its first " +
                                                   std::to_string(kImageHeaderBytes / 1024) + " KB"
                                             : "JPEG header truncated (" + std::to_string(size) + " bytes)");
}

}  // namespace

const char* to_string(ImageHeader::Format format) { return format == ImageHeader::Format::kPng ? "PNG" : "JPEG"; }

bool parse_image_header(const unsigned char* data, size_t size, ImageHeader& header, std::string* error) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (size == 0) return fail(error, "empty file");
  if (size >= 8 && std::memcmp(data, kPng, 8) == 0) return parse_png(data, size, header, error);
  if (size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF) return parse_jpeg(data, size, header, error);
  if (size < 8 && (std::memcmp(data, kPng, size) == 0 || (data[0] == 0xFF && (size < 2 || data[1] == 0xD8)))) {
    return fail(error, "image header truncated (" + std::to_string(size) + " bytes)");
  }
  return fail(error, "not a PNG or JPEG image");
}

bool read_image_header(const std::string& path, ImageHeader& header, std::string* error) {
  if (const std::string problem = input_file_problem(path); !problem.empty()) return fail(error, problem);
  struct stat st {};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return fail(error, std::string("cannot open: ") + std::strerror(errno));
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return fail(error, "not a regular file");
  }
  std::vector<unsigned char> buf(
      static_cast<size_t>(std::min<off_t>(st.st_size, static_cast<off_t>(kImageHeaderBytes))));
  // A PNG's header is in its first 33 bytes: read 64 first, the rest (a JPEG's segments) only if needed.
  size_t got = 0;
  for (size_t want = std::min<size_t>(64, buf.size()); got < buf.size();) {
    const ssize_t n = ::read(fd, buf.data() + got, want - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<size_t>(n);
    if (got < want) continue;
    if (got >= 8 && buf[0] == 0x89 && buf[1] == 'P') break;  // PNG: enough
    want = buf.size();
  }
  ::close(fd);
  return parse_image_header(buf.data(), got, header, error);
}

std::string describe(const ImageHeader& h) {
  return std::to_string(h.width) + "x" + std::to_string(h.height) + " " + std::to_string(h.bit_depth) + "-bit " +
         std::to_string(h.channels) + "-channel " + to_string(h.format);
}

}  // namespace ropetrack::formats
