// PNG and JPEG headers read without decoding (ropetrack/formats/image_header.hpp).
#include <catch2/catch.hpp>

#include <initializer_list>
#include <string>
#include <vector>

#include "ropetrack/formats/image_header.hpp"

using ropetrack::formats::describe;
using ropetrack::formats::ImageHeader;
using ropetrack::formats::parse_image_header;
using ropetrack::formats::read_image_header;

using namespace ropetrack;

namespace {

using Bytes = std::vector<unsigned char>;

void put32(Bytes& b, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<unsigned char>(v >> s));
}

// The signature and an IHDR chunk (the CRC is not checked: nothing is decoded).
Bytes png(uint32_t width, uint32_t height, int depth, int colour_type) {
  Bytes b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  put32(b, 13);
  for (char c : std::string("IHDR")) b.push_back(static_cast<unsigned char>(c));
  put32(b, width);
  put32(b, height);
  b.push_back(static_cast<unsigned char>(depth));
  b.push_back(static_cast<unsigned char>(colour_type));
  b.insert(b.end(), {0, 0, 0, 0, 0, 0, 0});  // compression, filter, interlace, CRC
  return b;
}

// SOI, an APP0 segment of `app_bytes`, then a baseline frame header.
Bytes jpeg(unsigned width, unsigned height, int components, size_t app_bytes = 14) {
  Bytes b;
  auto add = [&](std::initializer_list<unsigned> bytes) {
    for (unsigned v : bytes) b.push_back(static_cast<unsigned char>(v));
  };
  add({0xFF, 0xD8, 0xFF, 0xE0, static_cast<unsigned>((app_bytes + 2) >> 8),
       static_cast<unsigned>((app_bytes + 2) & 0xFF)});
  b.resize(b.size() + app_bytes, 0);
  add({0xFF, 0xC0, 0, 8 + 3 * static_cast<unsigned>(components), 8, height >> 8, height & 0xFF, width >> 8,
       width & 0xFF, static_cast<unsigned>(components)});
  b.resize(b.size() + static_cast<size_t>(3 * components), 1);
  return b;
}

std::string error_of(const Bytes& b) {
  ImageHeader h;
  std::string error;
  return parse_image_header(b.data(), b.size(), h, &error) ? "" : error;
}

}  // namespace

TEST_CASE("image header: PNG size, depth and channels from IHDR", "[driver][image_header]") {
  ImageHeader h;
  std::string error;
  Bytes b = png(20000, 20000, 8, 2);
  REQUIRE(parse_image_header(b.data(), b.size(), h, &error));
  CHECK(h.format == ImageHeader::Format::kPng);
  CHECK(h.width == 20000);
  CHECK(h.height == 20000);
  CHECK(h.bit_depth == 8);
  CHECK(h.channels == 3);
  CHECK(describe(h) == "20000x20000 8-bit 3-channel PNG");
  b = png(640, 480, 16, 0);
  REQUIRE(parse_image_header(b.data(), b.size(), h, &error));
  CHECK(h.bit_depth == 16);
  CHECK(h.channels == 1);
  CHECK(error_of(png(0, 480, 16, 0)) == "PNG size 0x480 is not valid");
  CHECK(error_of(png(4, 3, 16, 5)) == "PNG colour type 5 is not valid");
  CHECK(error_of(png(4, 3, 7, 0)) == "PNG bit depth 7 is not valid");
  b = png(4, 3, 8, 0);
  b.resize(20);
  CHECK(error_of(b) == "PNG header truncated (20 bytes)");
  CHECK(error_of({}) == "empty file");
  CHECK(error_of({'G', 'I', 'F', '8', '9', 'a', 0, 0, 0, 0}) == "not a PNG or JPEG image");
  CHECK(error_of({0x89, 'P', 'N'}) == "image header truncated (3 bytes)");
}

TEST_CASE("image header: JPEG frame header after application segments", "[driver][image_header]") {
  ImageHeader h;
  std::string error;
  Bytes b = jpeg(640, 480, 3, 5000);
  REQUIRE(parse_image_header(b.data(), b.size(), h, &error));
  CHECK(h.format == ImageHeader::Format::kJpeg);
  CHECK(h.width == 640);
  CHECK(h.height == 480);
  CHECK(h.bit_depth == 8);
  CHECK(h.channels == 3);
  b.resize(b.size() - 12);  // the frame header cut
  CHECK(error_of(b) == "JPEG frame header truncated");
  b = jpeg(640, 480, 3);
  b[2 + 2 + 2 + 14] = 0x00;  // no marker where the next segment should start
  CHECK_THAT(error_of(b), Catch::Contains("does not start with a marker"));
  CHECK(error_of({0xFF, 0xD8, 0xFF, 0xDA, 0, 2}) == "JPEG without a frame header before its image data");
  CHECK(error_of({0xFF, 0xD8, 0xFF, 0xE0, 0, 0}) == "JPEG segment length 0 at byte 2");
}

TEST_CASE("image header: a file is read only as far as its header", "[driver][image_header]") {
  ImageHeader h;
  std::string error;
  CHECK_FALSE(read_image_header("/nonexistent/a.png", h, &error));
  CHECK(error == "no such file");
  CHECK_FALSE(read_image_header("/", h, &error));
  CHECK(error == "is a directory, expected a file");
  CHECK_FALSE(read_image_header("/dev/zero", h, &error));
  CHECK(error == "not a regular file (a FIFO or device is not read)");
}
