#include "ropetrack/wire/codec.hpp"

#include "ropetrack/wire/frame_compression.hpp"
#include "ropetrack/wire/wire_layouts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace ropetrack::wire {
namespace {

std::vector<std::vector<double>> rows_of(const Eigen::MatrixX3d& m, int rows) {
  std::vector<std::vector<double>> out(static_cast<size_t>(rows), std::vector<double>(3, 0.0));
  if (m.rows() != rows) return out;  // absent (e.g. no registration yet): zeros, num_nodes rules
  for (int i = 0; i < rows; ++i) out[i] = {m(i, 0), m(i, 1), m(i, 2)};
  return out;
}

bot_core::image_t make_image(int64_t utime, const cv::Mat& mat, int32_t format) {
  bot_core::image_t img = image_header(utime, mat, format);
  img.size = img.row_stride * img.height;
  img.data.resize(static_cast<size_t>(img.size));
  for (int y = 0; y < mat.rows; ++y) {
    std::memcpy(img.data.data() + static_cast<size_t>(y) * img.row_stride, mat.ptr(y),
                static_cast<size_t>(img.row_stride));
  }
  return img;
}

bool fail(std::string* error, const std::string& m) {
  if (error) *error = m;
  return false;
}

// A bounded walk over an LCM message body (big-endian, as lcm_coretypes.h): every length field
// is checked against the bytes left before anything is skipped, so the generated decode() that
// runs afterwards never sizes a vector or a string beyond the buffer. The first fault is kept.
class WireCheck {
 public:
  WireCheck(const void* data, size_t size, std::string type)
      : data_(static_cast<const uint8_t*>(data)), size_(size), type_(std::move(type)) {}

  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  const std::string& type() const { return type_; }

  bool fingerprint(int64_t expected) {
    if (size_ == 0) return fault("", "empty message");
    if (size_ < 8) return fault("", "truncated message (" + std::to_string(size_) + " bytes, no fingerprint)");
    int64_t hash = 0;
    read_i64("", hash);
    if (hash != expected) return fault("", "wrong fingerprint (not a " + type_ + " message, or another version of it)");
    return true;
  }
  bool skip(const std::string& field, size_t bytes) {
    if (!ok_) return false;
    if (bytes > left()) {
      return fault(
          field, "truncated message (" + std::to_string(bytes) + " bytes needed, " + std::to_string(left()) + " left)");
    }
    pos_ += bytes;
    return true;
  }
  bool read_i32(const std::string& field, int32_t& value) {
    if (!skip(field, 4)) return false;
    const uint8_t* p = data_ + pos_ - 4;
    value =
        static_cast<int32_t>((uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]});
    return true;
  }
  bool read_i64(const std::string& field, int64_t& value) {
    if (!skip(field, 8)) return false;
    uint64_t v = 0;
    for (size_t i = 0; i < 8; ++i) v = (v << 8) | data_[pos_ - 8 + i];
    value = static_cast<int64_t>(v);
    return true;
  }
  /// An LCM string: int32 length including the terminating NUL (so >= 1), then the bytes.
  bool string(const std::string& field) {
    int32_t length = 0;
    if (!read_i32(field, length)) return false;
    if (length < 1) return fault(field, "string length " + std::to_string(length) + " (must be at least 1)");
    if (static_cast<size_t>(length) > left()) {
      return fault(field, "string length " + std::to_string(length) + " exceeds the " + std::to_string(left()) +
                              " bytes left (oversize size field or truncated message)");
    }
    pos_ += static_cast<size_t>(length);
    return true;
  }
  /// A count read from the message: 0 <= count and count × min_bytes_each <= bytes left.
  bool count(const std::string& field, int64_t count, size_t min_bytes_each) {
    if (!ok_) return false;
    if (count < 0) return fault(field, "negative size field " + std::to_string(count));
    const uint64_t needed = static_cast<uint64_t>(count) * min_bytes_each;
    if (count > std::numeric_limits<int32_t>::max() || needed > left()) {
      return fault(field, "size field " + std::to_string(count) + " needs " + std::to_string(needed) + " bytes, " +
                              std::to_string(left()) + " left (oversize size field or truncated message)");
    }
    return true;
  }
  /// A big-endian signed integer of `bytes` (1, 2, 4 or 8) bytes.
  bool read_int(const std::string& field, int bytes, int64_t& value) {
    if (!skip(field, static_cast<size_t>(bytes))) return false;
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | data_[pos_ - static_cast<size_t>(bytes) + static_cast<size_t>(i)];
    const int unused = 64 - 8 * bytes;  // sign-extend
    value = unused > 0 ? static_cast<int64_t>(v << unused) >> unused : static_cast<int64_t>(v);
    return true;
  }
  bool fault(const std::string& field, const std::string& what) {
    if (ok_) error_ = type_ + " does not decode: " + (field.empty() ? "" : field + ": ") + what;
    ok_ = false;
    return false;
  }
  size_t position() const { return pos_; }

 private:
  size_t left() const { return size_ - pos_; }
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string type_;
  bool ok_ = true;
  std::string error_;
};

// Strings or structs in one array: at most this many. Each takes a few bytes on the wire but a
// heap object in the decoded message (a 9-byte image_metadata_t is a std::string and a vector),
// so a count bounded by the bytes left alone could still multiply the memory a message takes.
constexpr int64_t kMaxCompositeElements = 1024;

size_t min_struct_bytes(const layout::Struct& s);

// The fewest bytes one element of `f` takes (its array dimensions aside): a string its length
// and NUL, a struct its fields with every variable array empty.
size_t min_element_bytes(const layout::Field& f) {
  if (f.kind == layout::Kind::kString) return 4 + 1;
  if (f.kind == layout::Kind::kStruct) return min_struct_bytes(*f.nested);
  return static_cast<size_t>(layout::primitive_bytes(f.kind));
}

size_t min_struct_bytes(const layout::Struct& s) {
  size_t total = 0;
  for (uint16_t i = 0; i < s.num_fields; ++i) {
    const layout::Field& f = s.fields[i];
    size_t n = 1;
    for (uint8_t d = 0; d < f.num_dims; ++d) n *= f.dims[d].field < 0 ? static_cast<size_t>(f.dims[d].fixed) : 0;
    total += n * min_element_bytes(f);
  }
  return total;
}

bool is_integer(layout::Kind k) {
  return k == layout::Kind::kInt8 || k == layout::Kind::kInt16 || k == layout::Kind::kInt32 ||
         k == layout::Kind::kInt64;
}

// Walks one struct (without a fingerprint: nested, or after the message's), every field as the
// generated layout has it; integer scalars are kept, since later arrays are sized by them.
bool walk_struct(WireCheck& w, const layout::Struct& s, const std::string& prefix) {
  std::vector<int64_t> values(s.num_fields, 0);
  for (uint16_t i = 0; i < s.num_fields && w.ok(); ++i) {
    const layout::Field& f = s.fields[i];
    const std::string name = prefix + f.name;
    if (f.num_dims == 0 && is_integer(f.kind)) {
      w.read_int(name, layout::primitive_bytes(f.kind), values[i]);
      continue;
    }
    int64_t fixed = 1, variable = 1;
    int size_field = -1;  // the first dimension given by a field: it names the count in messages
    for (uint8_t d = 0; d < f.num_dims; ++d) {
      const layout::Dim& dim = f.dims[d];
      if (dim.field < 0) {
        fixed *= dim.fixed;
        continue;
      }
      const int64_t n = values[static_cast<size_t>(dim.field)];
      const std::string count_name = prefix + s.fields[dim.field].name;
      if (!w.count(count_name, n, 0)) return false;  // negative
      if (size_field < 0) size_field = dim.field;
      variable *= n;
      if (!w.count(count_name, variable, 1)) return false;  // a product of counts beyond the message
    }
    const size_t each = min_element_bytes(f) * static_cast<size_t>(fixed);
    const bool composite = f.kind == layout::Kind::kString || f.kind == layout::Kind::kStruct;
    if (size_field >= 0) {
      const std::string count_name = prefix + s.fields[size_field].name;
      if (!w.count(count_name, variable, each)) return false;
      if (composite && variable * fixed > kMaxCompositeElements) {
        return w.fault(count_name, std::to_string(variable * fixed) + " strings or structs, more than the " +
                                       std::to_string(kMaxCompositeElements) + " a message may hold");
      }
    }
    const int64_t count = fixed * variable;
    if (!composite) {
      w.skip(name, static_cast<size_t>(count) * static_cast<size_t>(layout::primitive_bytes(f.kind)));
      continue;
    }
    for (int64_t k = 0; k < count && w.ok(); ++k) {
      const std::string element = f.num_dims == 0 ? name : name + "[" + std::to_string(k) + "]";
      if (f.kind == layout::Kind::kString)
        w.string(element);
      else
        walk_struct(w, *f.nested, element + ".");
    }
  }
  return w.ok();
}

// Walks a message, then runs the generated decode, which must end where the walk did: a layout
// table that disagreed with the generated code would be a build fault, said rather than hidden.
template <class Msg>
bool safe_decode_as_generated(const void* data, size_t size, Msg& msg, std::string* error) {
  const layout::Struct& s = layout::LayoutOf<Msg>::value;
  WireCheck w(data, size, s.name);
  if (w.fingerprint(Msg::getHash())) walk_struct(w, s, "");
  if (!w.ok()) return fail(error, w.error());
  if (size > static_cast<size_t>(std::numeric_limits<int>::max()))
    return fail(error, w.type() + ": message larger than 2 GiB");
  const int decoded = msg.decode(data, 0, static_cast<int>(size));
  if (decoded < 0) return fail(error, w.type() + ": message does not decode");
  if (static_cast<size_t>(decoded) != w.position()) {
    return fail(error, w.type() + ": the generated decode read " + std::to_string(decoded) +
                           " bytes, the layout walk " + std::to_string(w.position()) +
                           " (lcmtypes/wire_layout_gen.py disagrees with lcm-gen)");
  }
  return true;
}

// The frame size of a baseline/progressive JPEG from its SOF marker, without decoding: the
// header is read before cv::imdecode so that a small message cannot make the decoder allocate
// an image far larger than the message says (and imdecode would decode any format it knows).
bool jpeg_size(const std::vector<uint8_t>& d, int& width, int& height) {
  const size_t n = d.size();
  if (n < 4 || d[0] != 0xFF || d[1] != 0xD8) return false;
  size_t pos = 2;
  while (pos + 4 <= n) {
    if (d[pos] != 0xFF) return false;
    const uint8_t marker = d[pos + 1];
    if (marker == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // no length field
      pos += 2;
      continue;
    }
    const size_t length = (size_t{d[pos + 2]} << 8) | d[pos + 3];
    if (length < 2) return false;
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (pos + 9 > n) return false;
      height = (d[pos + 5] << 8) | d[pos + 6];
      width = (d[pos + 7] << 8) | d[pos + 8];
      return true;
    }
    if (marker == 0xDA || marker == 0xD9) return false;  // scan or end before any frame header
    pos += 2 + length;
  }
  return false;
}

// Checks the geometry fields of an image against its payload.
bool check_image(const bot_core::image_t& img, const char* name, int bytes_per_pixel, std::string* error) {
  const std::string n = name;
  if (img.width <= 0 || img.height <= 0 || img.width > 8192 || img.height > 8192) {
    return fail(error,
                n + ": size " + std::to_string(img.width) + "x" + std::to_string(img.height) + " not in 1..8192");
  }
  if (img.size < 0 || static_cast<size_t>(img.size) != img.data.size())
    return fail(error, n + ": size field disagrees with the data");
  if (bytes_per_pixel > 0) {
    const int64_t min_stride = static_cast<int64_t>(img.width) * bytes_per_pixel;
    if (img.row_stride < min_stride) return fail(error, n + ": row_stride below width × bytes per pixel");
    if (static_cast<int64_t>(img.row_stride) * img.height > img.size)
      return fail(error, n + ": data shorter than row_stride × height");
  }
  return true;
}

}  // namespace

ropetrack::rgbd_frame_t to_lcm(const RgbdFrame& frame, const FrameEncoding& encoding) {
  ropetrack::rgbd_frame_t msg;
  msg.utime = frame.utime;
  msg.sequence = frame.sequence;
  auto& cam = msg.camera;
  cam.utime = frame.utime;
  cam.frame_name = "camera_optical";
  cam.width = frame.intrinsics.width;
  cam.height = frame.intrinsics.height;
  cam.fx = frame.intrinsics.fx;
  cam.fy = frame.intrinsics.fy;
  cam.cx = frame.intrinsics.cx;
  cam.cy = frame.intrinsics.cy;
  for (int i = 0; i < 5; ++i) cam.distortion[i] = frame.intrinsics.distortion[static_cast<size_t>(i)];
  switch (encoding.compression) {
    case FrameCompression::kNone: {
      cv::Mat rgb;
      cv::cvtColor(frame.bgr, rgb, cv::COLOR_BGR2RGB);
      msg.color = make_image(frame.utime, rgb, bot_core::image_t::PIXEL_FORMAT_RGB);
      msg.depth = make_image(frame.utime, frame.depth_mm, bot_core::image_t::PIXEL_FORMAT_LE_GRAY16);
      return msg;
    }
    case FrameCompression::kLossless:
      msg.color = compress_image(frame.utime, frame.bgr, bot_core::image_t::PIXEL_FORMAT_BGR);
      break;
    case FrameCompression::kJpeg: {
      msg.color.utime = frame.utime;
      msg.color.width = frame.bgr.cols;
      msg.color.height = frame.bgr.rows;
      msg.color.row_stride = 0;
      msg.color.pixelformat = bot_core::image_t::PIXEL_FORMAT_MJPEG;
      cv::imencode(".jpg", frame.bgr, msg.color.data,
                   {cv::IMWRITE_JPEG_QUALITY, std::clamp(encoding.jpeg_quality, 1, 100)});
      msg.color.size = static_cast<int32_t>(msg.color.data.size());
      msg.color.nmetadata = 0;
      break;
    }
  }
  msg.depth = compress_image(frame.utime, frame.depth_mm, bot_core::image_t::PIXEL_FORMAT_LE_GRAY16);
  return msg;
}

bool from_lcm(const ropetrack::rgbd_frame_t& msg, RgbdFrame& frame, std::string* error) {
  const auto& cam = msg.camera;
  CameraIntrinsics k;
  k.width = cam.width;
  k.height = cam.height;
  k.fx = cam.fx;
  k.fy = cam.fy;
  k.cx = cam.cx;
  k.cy = cam.cy;
  for (int i = 0; i < 5; ++i) k.distortion[static_cast<size_t>(i)] = cam.distortion[i];
  std::string e;
  if (!k.is_valid(&e)) return fail(error, "rgbd_frame_t.camera: " + e);

  cv::Mat bgr;
  const auto& c = msg.color;
  std::string codec;
  const bool color_compressed = image_compression(c, codec);
  if (color_compressed && codec != kDeltaZstd)
    return fail(error, "rgbd_frame_t.color: unknown compression '" + codec + "' (expected " + kDeltaZstd + ")");
  if (color_compressed && c.pixelformat != bot_core::image_t::PIXEL_FORMAT_RGB &&
      c.pixelformat != bot_core::image_t::PIXEL_FORMAT_BGR)
    return fail(error, "rgbd_frame_t.color: compressed, but pixelformat " + std::to_string(c.pixelformat) +
                           " is not RGB or BGR");
  switch (c.pixelformat) {
    case bot_core::image_t::PIXEL_FORMAT_RGB:
    case bot_core::image_t::PIXEL_FORMAT_BGR: {
      if (color_compressed) {
        if (!check_image(c, "rgbd_frame_t.color", 0, error)) return false;
        if (!decompress_image(c, CV_8UC3, "rgbd_frame_t.color", bgr, error)) return false;
        if (c.pixelformat == bot_core::image_t::PIXEL_FORMAT_RGB) cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
        break;
      }
      if (!check_image(c, "rgbd_frame_t.color", 3, error)) return false;
      cv::Mat view(c.height, c.width, CV_8UC3, const_cast<uint8_t*>(c.data.data()), static_cast<size_t>(c.row_stride));
      if (c.pixelformat == bot_core::image_t::PIXEL_FORMAT_RGB)
        cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
      else
        bgr = view.clone();
      break;
    }
    case bot_core::image_t::PIXEL_FORMAT_MJPEG: {
      if (!check_image(c, "rgbd_frame_t.color", 0, error)) return false;
      int jpeg_width = 0, jpeg_height = 0;
      if (!jpeg_size(c.data, jpeg_width, jpeg_height))
        return fail(error, "rgbd_frame_t.color: MJPEG data is not a JPEG (no frame header)");
      if (jpeg_width != c.width || jpeg_height != c.height) {
        return fail(error, "rgbd_frame_t.color: JPEG size " + std::to_string(jpeg_width) + "x" +
                               std::to_string(jpeg_height) + " differs from width/height");
      }
      bgr = cv::imdecode(c.data, cv::IMREAD_COLOR);
      if (bgr.empty()) return fail(error, "rgbd_frame_t.color: MJPEG data does not decode");
      if (bgr.cols != c.width || bgr.rows != c.height)
        return fail(error, "rgbd_frame_t.color: JPEG size differs from width/height");
      break;
    }
    default:
      return fail(error, "rgbd_frame_t.color: unsupported pixelformat " + std::to_string(c.pixelformat) +
                             " (expected RGB, BGR or MJPEG)");
  }
  const auto& d = msg.depth;
  if (d.pixelformat != bot_core::image_t::PIXEL_FORMAT_LE_GRAY16) {
    return fail(error, "rgbd_frame_t.depth: unsupported pixelformat " + std::to_string(d.pixelformat) +
                           " (expected LE_GRAY16 in mm)");
  }
  const bool depth_compressed = image_compression(d, codec);
  if (depth_compressed && codec != kDeltaZstd)
    return fail(error, "rgbd_frame_t.depth: unknown compression '" + codec + "' (expected " + kDeltaZstd + ")");
  if (!check_image(d, "rgbd_frame_t.depth", depth_compressed ? 0 : 2, error)) return false;
  if (d.width != bgr.cols || d.height != bgr.rows) return fail(error, "rgbd_frame_t: colour and depth differ in size");
  if (d.width != k.width || d.height != k.height)
    return fail(error, "rgbd_frame_t: images differ from camera width/height");
  cv::Mat depth;
  if (depth_compressed) {
    if (!decompress_image(d, CV_16UC1, "rgbd_frame_t.depth", depth, error)) return false;
  } else {
    depth.create(d.height, d.width, CV_16UC1);
    for (int y = 0; y < d.height; ++y) {
      std::memcpy(depth.ptr(y), d.data.data() + static_cast<size_t>(y) * d.row_stride,
                  static_cast<size_t>(d.width) * 2);
    }
  }
  frame.utime = msg.utime;
  frame.sequence = msg.sequence;
  frame.intrinsics = k;
  frame.bgr = bgr;
  frame.depth_mm = depth;
  return true;
}

bool safe_decode(const void* data, size_t size, bot_core::image_t& msg, std::string* error) {
  return safe_decode_as_generated(data, size, msg, error);
}
bool safe_decode(const void* data, size_t size, ropetrack::rgbd_frame_t& msg, std::string* error) {
  return safe_decode_as_generated(data, size, msg, error);
}
bool safe_decode(const void* data, size_t size, ropetrack::rope_state_t& msg, std::string* error) {
  return safe_decode_as_generated(data, size, msg, error);
}
bool safe_decode(const void* data, size_t size, ropetrack::point_cloud_t& msg, std::string* error) {
  return safe_decode_as_generated(data, size, msg, error);
}
bool safe_decode(const void* data, size_t size, ropetrack::tracker_status_t& msg, std::string* error) {
  return safe_decode_as_generated(data, size, msg, error);
}
bool safe_decode(const void* data, size_t size, ropetrack::gripper_state_t& msg, std::string* error) {
  return safe_decode_as_generated(data, size, msg, error);
}

bool from_lcm(const ropetrack::gripper_state_t& msg, std::vector<GripperSample>& samples, std::string* error) {
  const auto fail = [&](const std::string& what) {
    if (error) *error = "gripper_state_t: " + what;
    return false;
  };
  const int32_t n = msg.num_grippers;
  if (n < 0 || static_cast<size_t>(n) != msg.id.size() || static_cast<size_t>(n) != msg.closed.size() ||
      static_cast<size_t>(n) != msg.position.size() || static_cast<size_t>(n) != msg.orientation.size())
    return fail("num_grippers " + std::to_string(n) + " disagrees with the arrays");
  if (n > kMaxGrippersPerMessage)
    return fail("num_grippers " + std::to_string(n) + " is more than " + std::to_string(kMaxGrippersPerMessage));
  std::vector<GripperSample> out;
  for (int32_t i = 0; i < n; ++i) {
    const std::string at = "gripper " + std::to_string(i);
    if (msg.id[static_cast<size_t>(i)] < 0)
      return fail(at + ": negative id " + std::to_string(msg.id[static_cast<size_t>(i)]));
    for (const GripperSample& s : out)
      if (s.state.id == msg.id[static_cast<size_t>(i)])
        return fail(at + ": id " + std::to_string(s.state.id) + " given twice");
    GripperSample s;
    s.utime = msg.utime;
    s.state.id = msg.id[static_cast<size_t>(i)];
    s.state.closed = msg.closed[static_cast<size_t>(i)];
    const auto& p = msg.position[static_cast<size_t>(i)];
    const auto& q = msg.orientation[static_cast<size_t>(i)];
    s.state.position = Eigen::Vector3d(p[0], p[1], p[2]);
    s.state.orientation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
    if (!s.state.position.allFinite() || !s.state.orientation.coeffs().allFinite())
      return fail(at + ": a value is not finite");
    if (std::abs(s.state.orientation.norm() - 1.0) > 1e-3)
      return fail(at + ": the orientation is not a unit quaternion");
    out.push_back(s);
  }
  samples = std::move(out);
  return true;
}

std::string grippers_channel_for(const std::string& frame_channel) {
  const std::string suffix = "_FRAME";
  if (frame_channel.size() > suffix.size() &&
      frame_channel.compare(frame_channel.size() - suffix.size(), suffix.size(), suffix) == 0)
    return frame_channel.substr(0, frame_channel.size() - suffix.size()) + "_GRIPPERS";
  return frame_channel + "_GRIPPERS";
}

ropetrack::gripper_state_t to_lcm(int64_t utime, const std::string& frame_name,
                                  const std::vector<GripperState>& grippers) {
  ropetrack::gripper_state_t msg;
  msg.utime = utime;
  msg.frame_name = frame_name;
  msg.num_grippers = static_cast<int32_t>(grippers.size());
  for (const GripperState& g : grippers) {
    msg.id.push_back(g.id);
    msg.closed.push_back(g.closed);
    msg.position.push_back({g.position.x(), g.position.y(), g.position.z()});
    msg.orientation.push_back({g.orientation.x(), g.orientation.y(), g.orientation.z(), g.orientation.w()});
  }
  return msg;
}

bool decode_rgbd_frame(const void* data, size_t size, RgbdFrame& frame, std::string* error) {
  ropetrack::rgbd_frame_t msg;
  if (!safe_decode(data, size, msg, error)) return false;
  return from_lcm(msg, frame, error);
}

ChannelNames ChannelNames::with_prefix(const std::string& prefix) {
  return {prefix + "_ROPE_STATE", prefix + "_CLOUD", prefix + "_STATUS", prefix + "_FRAME", prefix + "_GRIPPERS"};
}

ropetrack::rope_state_t make_rope_state_msg(const tracker::TrackResult& result, const std::string& frame_name,
                                            int64_t publish_utime, float latency_ms) {
  ropetrack::rope_state_t msg;
  msg.utime = result.utime;
  msg.publish_utime = publish_utime;
  msg.sequence = result.sequence;
  msg.frame_name = frame_name;
  msg.status = static_cast<int8_t>(result.status);
  msg.rope_length = result.rope_length;
  const int n = result.has_state ? static_cast<int>(result.nodes.rows()) : 0;
  msg.num_nodes = n;
  msg.positions = rows_of(result.nodes, n);
  msg.velocities = rows_of(result.velocities, n);
  msg.registered_positions = rows_of(result.registered_nodes, n);
  msg.visible.assign(static_cast<size_t>(n), 0);
  if (result.node_visible.size() == static_cast<size_t>(n)) {
    for (int i = 0; i < n; ++i) msg.visible[i] = result.node_visible[i] ? 1 : 0;
  }
  msg.latency_ms = latency_ms;
  return msg;
}

ropetrack::point_cloud_t make_point_cloud_msg(const tracker::TrackResult& result, const std::string& frame_name) {
  ropetrack::point_cloud_t msg;
  msg.utime = result.utime;
  msg.frame_name = frame_name;
  const auto& cloud = result.cloud;
  const int n = cloud.size();
  msg.num_points = n;
  msg.points.resize(static_cast<size_t>(n));
  msg.source.resize(static_cast<size_t>(n));
  const bool labelled = cloud.recovered.size() == static_cast<size_t>(n);
  for (int i = 0; i < n; ++i) {
    msg.points[i] = {static_cast<float>(cloud.points(i, 0)), static_cast<float>(cloud.points(i, 1)),
                     static_cast<float>(cloud.points(i, 2))};
    msg.source[i] = labelled && cloud.recovered[i] ? ropetrack::point_cloud_t::SOURCE_RECOVERED
                                                   : ropetrack::point_cloud_t::SOURCE_OBSERVED;
  }
  return msg;
}

bool from_lcm(const ropetrack::rope_state_t& msg, RopeStateValues& values, std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error) *error = "rope_state_t: " + what;
    return false;
  };
  const auto n = static_cast<size_t>(msg.num_nodes);
  if (msg.num_nodes < 0 || msg.positions.size() != n || msg.velocities.size() != n || msg.visible.size() != n) {
    return fail("num_nodes = " + std::to_string(msg.num_nodes) + " disagrees with the node arrays");
  }
  if (!tracker::tracking_status_from_int(msg.status, values.status)) {
    return fail("status = " + std::to_string(int(msg.status)) + " is not a tracking status");
  }
  values.utime = msg.utime;
  values.sequence = msg.sequence;
  values.nodes.resize(msg.num_nodes, 3);
  values.velocities.resize(msg.num_nodes, 3);
  values.visible.assign(n, false);
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = 0; k < 3; ++k) {
      values.nodes(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = msg.positions[i][k];
      values.velocities(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = msg.velocities[i][k];
    }
    values.visible[i] = msg.visible[i] != 0;
  }
  return true;
}

}  // namespace ropetrack::wire
