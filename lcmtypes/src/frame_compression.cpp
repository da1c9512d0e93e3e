#include "ropetrack/wire/frame_compression.hpp"

#include <cstring>

#include <zstd.h>

namespace ropetrack::wire {
namespace {

constexpr int kZstdLevel = 1;  // 3-5x faster than the default (3) and smaller on these deltas

// Residuals of the left (or, at a row's start, upper) prediction, in place of the samples.
template <class T, int C>
void delta_forward(const cv::Mat& in, T* out) {
  for (int y = 0; y < in.rows; ++y) {
    const T* row = in.ptr<T>(y);
    const T* up = y > 0 ? in.ptr<T>(y - 1) : nullptr;
    for (int x = 0; x < in.cols * C; ++x) {
      const T prediction = x >= C ? row[x - C] : (up ? up[x] : T{0});
      *out++ = static_cast<T>(row[x] - prediction);
    }
  }
}

template <class T, int C>
void delta_inverse(const T* in, cv::Mat& out) {
  for (int y = 0; y < out.rows; ++y) {
    T* row = out.ptr<T>(y);
    const T* up = y > 0 ? out.ptr<T>(y - 1) : nullptr;
    for (int x = 0; x < out.cols * C; ++x) {
      const T prediction = x >= C ? row[x - C] : (up ? up[x] : T{0});
      row[x] = static_cast<T>(*in++ + prediction);
    }
  }
}

bool fail(std::string* error, const std::string& text) {
  if (error) *error = text;
  return false;
}

}  // namespace

const char* to_string(FrameCompression compression) {
  switch (compression) {
    case FrameCompression::kNone: return "none";
    case FrameCompression::kLossless: return "lossless";
    case FrameCompression::kJpeg: return "jpeg";
  }
  return "?";
}

bool parse_frame_compression(const std::string& text, FrameCompression& out) {
  for (FrameCompression c : {FrameCompression::kNone, FrameCompression::kLossless, FrameCompression::kJpeg}) {
    if (text == to_string(c)) {
      out = c;
      return true;
    }
  }
  return false;
}

bot_core::image_t image_header(int64_t utime, const cv::Mat& mat, int32_t pixelformat) {
  bot_core::image_t img;  // lcm-gen leaves scalars uninitialised: every one is set here
  img.utime = utime;
  img.width = mat.cols;
  img.height = mat.rows;
  img.row_stride = static_cast<int32_t>(mat.cols * mat.elemSize());
  img.pixelformat = pixelformat;
  img.size = 0;
  img.nmetadata = 0;
  return img;
}

bot_core::image_t compress_image(int64_t utime, const cv::Mat& mat, int32_t pixelformat) {
  bot_core::image_t img = image_header(utime, mat, pixelformat);
  const size_t bytes = static_cast<size_t>(img.row_stride) * static_cast<size_t>(img.height);
  std::vector<uint8_t> filtered(bytes);
  if (mat.type() == CV_16UC1) {
    std::vector<uint16_t> residual(mat.total());
    delta_forward<uint16_t, 1>(mat, residual.data());
    const size_t n = residual.size();
    for (size_t i = 0; i < n; ++i) {
      filtered[i] = static_cast<uint8_t>(residual[i] & 0xFF);
      filtered[n + i] = static_cast<uint8_t>(residual[i] >> 8);
    }
  } else {
    delta_forward<uint8_t, 3>(mat, filtered.data());
  }
  img.data.resize(ZSTD_compressBound(bytes));
  const size_t written = ZSTD_compress(img.data.data(), img.data.size(), filtered.data(), bytes, kZstdLevel);
  img.data.resize(ZSTD_isError(written) ? 0 : written);  // cannot fail with a bound-sized buffer
  img.size = static_cast<int32_t>(img.data.size());
  bot_core::image_metadata_t m;
  m.key = kCompressionKey;
  m.value.assign(kDeltaZstd, kDeltaZstd + std::strlen(kDeltaZstd));
  m.n = static_cast<int32_t>(m.value.size());
  img.metadata.push_back(m);
  img.nmetadata = 1;
  return img;
}

bool image_compression(const bot_core::image_t& img, std::string& codec) {
  for (const auto& m : img.metadata) {
    if (m.key == kCompressionKey) {
      codec.assign(m.value.begin(), m.value.end());
      return true;
    }
  }
  return false;
}

bool decompress_image(const bot_core::image_t& img, int type, const char* name, cv::Mat& out, std::string* error) {
  const std::string n = name;
  const size_t bytes = static_cast<size_t>(img.row_stride) * static_cast<size_t>(img.height);
  const int bpp = type == CV_16UC1 ? 2 : 3;
  if (static_cast<int64_t>(img.row_stride) != static_cast<int64_t>(img.width) * bpp)
    return fail(error, n + ": row_stride of a compressed image must be width × bytes per pixel");
  // The decoded size is known before anything is allocated: a frame claiming another is refused.
  const unsigned long long content = ZSTD_getFrameContentSize(img.data.data(), img.data.size());
  if (content == ZSTD_CONTENTSIZE_ERROR) return fail(error, n + ": compressed data is not a zstd frame");
  if (content != bytes)
    return fail(error, n + ": compressed data decodes to " +
                           (content == ZSTD_CONTENTSIZE_UNKNOWN ? std::string("an unknown size")
                                                                : std::to_string(content) + " bytes") +
                           ", not row_stride × height = " + std::to_string(bytes));
  std::vector<uint8_t> filtered(bytes);
  const size_t got = ZSTD_decompress(filtered.data(), bytes, img.data.data(), img.data.size());
  if (ZSTD_isError(got) || got != bytes)
    return fail(error, n + ": compressed data is corrupt (" +
                           std::string(ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short") + ")");
  out.create(img.height, img.width, type);
  if (type == CV_16UC1) {
    const size_t count = bytes / 2;
    std::vector<uint16_t> residual(count);
    for (size_t i = 0; i < count; ++i)
      residual[i] = static_cast<uint16_t>(filtered[i] | (static_cast<uint16_t>(filtered[count + i]) << 8));
    delta_inverse<uint16_t, 1>(residual.data(), out);
  } else {
    delta_inverse<uint8_t, 3>(filtered.data(), out);
  }
  return true;
}

}  // namespace ropetrack::wire
