// Synthetic RGB-D scenes: per-pixel ray casting against the table plane, the rope (a tube made of
// capsules between dense centreline samples) and boxes, each object rasterised only over its
// projected bounding box; Lambert shading; a Kinect-v1-like depth-noise model.
#include "ropetrack/synthetic/scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#include "family_scenes.hpp"
#include "scripts.hpp"
#include "world.hpp"

namespace ropetrack::synthetic {
namespace {

using detail::Box;
using detail::WorldState;

// Centreline integration steps: 49 · 40, so the 50 default truth nodes fall on samples exactly.
constexpr int kCentrelineSteps = 1960;
// Render the tube from every 8th sample: capsules 4 mm long for a 5 mm radius look smooth.
constexpr int kCapsuleStride = 8;

// Lighting: from above, a little from the camera's side. Shade = ambient + diffuse · max(0, n·l),
// the levels and the rope's colour from the scene's Look.
const detail::Albedo kTableAlbedo{62, 150, 58};  // green

// Depth noise (Kinect v1-like): sigma = Look::depth_sigma_mm (1.5 mm) · (z / 1 m)², a shadow band
// left of foreground edges as wide as the projector-camera parallax, 1 px invalid on the other
// sides, dropouts.
constexpr double kEdgeJumpM = 0.02;  // depth jump between neighbours that counts as an edge
constexpr double kBaselineFocalPx = 0.075 * 525.0;  // IR baseline (m) · focal length (px)
constexpr double kForegroundEdgeDropout = 0.3;  // probability a foreground edge pixel is lost
constexpr double kRandomDropout = 0.001;
constexpr double kColorNoiseSigma = 2.0;  // grey levels
// Noise fields hold width·height samples (×3 for colour) plus this many, the range of per-frame
// start offsets.
constexpr size_t kNoiseFieldSlack = 1 << 16;

struct CameraBox {
  Eigen::Matrix3d to_box;  // camera → box frame rotation
  Eigen::Vector3d origin;  // camera origin in the box frame
  Eigen::Matrix3d axes;  // box axes in the camera frame (columns)
  Eigen::Vector3d half;
  detail::Albedo albedo;
};

struct NoiseFields {
  std::vector<float> depth;  // unit-variance samples, width·height + kNoiseFieldSlack
  std::vector<int8_t> color;  // grey-level samples of sigma kColorNoiseSigma, 3× as many
};

// Fills the noise fields from the seed. Each sample is an Irwin-Hall sum of four 16-bit uniforms
// (mean 0, unit variance, |x| ≤ 3.46): Gaussian enough for sensor noise and ~100× faster to make
// than std::normal_distribution, which matters because scenes are made often.
NoiseFields make_noise_fields(size_t pixels, unsigned seed) {
  NoiseFields fields;
  uint64_t state = 0x9E3779B97F4A7C15ull ^ (static_cast<uint64_t>(seed) * 0xBF58476D1CE4E5B9ull);
  const auto unit_gauss = [&state] {
    const uint64_t r = detail::splitmix64(state);
    const int64_t sum =
        static_cast<int64_t>((r & 0xFFFF) + ((r >> 16) & 0xFFFF) + ((r >> 32) & 0xFFFF) + (r >> 48)) - 131070;
    return static_cast<float>(sum) * static_cast<float>(1.7320508075688772 / 65536.0);
  };
  fields.depth.resize(pixels + kNoiseFieldSlack);
  for (float& n : fields.depth) n = unit_gauss();
  {
    // Two samples per random word, each the sum of four bytes: mean 510, sigma ≈ 147.8.
    fields.color.resize(3 * (pixels + kNoiseFieldSlack));
    const float scale = static_cast<float>(kColorNoiseSigma / std::sqrt(4.0 * (256.0 * 256.0 - 1.0) / 12.0));
    const auto to_level = [scale](uint64_t word) {
      const int sum =
          static_cast<int>((word & 0xFF) + ((word >> 8) & 0xFF) + ((word >> 16) & 0xFF) + ((word >> 24) & 0xFF)) - 510;
      const float x = static_cast<float>(sum) * scale;
      return static_cast<int8_t>(x >= 0 ? x + 0.5f : x - 0.5f);
    };
    for (size_t i = 0; i + 1 < fields.color.size(); i += 2) {
      const uint64_t r = detail::splitmix64(state);
      fields.color[i] = to_level(r);
      fields.color[i + 1] = to_level(r >> 32);
    }
  }
  return fields;
}

// Scenes are made often (tests, sources, soak runs) and their fields depend only on the seed and
// the image size: share them while any scene of that kind is alive.
std::shared_ptr<const NoiseFields> shared_noise_fields(size_t pixels, unsigned seed) {
  static std::mutex mutex;
  static std::map<std::pair<size_t, unsigned>, std::weak_ptr<const NoiseFields>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  std::weak_ptr<const NoiseFields>& slot = cache[{pixels, seed}];
  if (auto fields = slot.lock()) return fields;
  auto fields = std::make_shared<const NoiseFields>(make_noise_fields(pixels, seed));
  slot = fields;
  return fields;
}

}  // namespace

// The rows of a frame's z-buffer and colour image that hold a copy of the empty table, made when
// a rasteriser is about to draw there; finish() reads the other rows from the table itself, so
// most of the image is never copied.
struct DrawnRows {
  std::vector<uint8_t> copied;
  bool contains(int v) const { return copied[static_cast<size_t>(v)] != 0; }
};

struct Scene::Impl {
  std::string name;
  std::string description;
  SceneOptions options;
  int frames = 0;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_to_camera = Eigen::Isometry3d::Identity();
  detail::Script script;
  detail::Look look;
  std::vector<std::pair<std::string, std::string>> parameters;
  Eigen::Vector3d light_camera;  // unit light direction in the camera frame
  std::vector<double> ray_x, ray_y;  // (u - cx) / fx per column, (v - cy) / fy per row
  cv::Mat1f table_depth_m;  // the empty table, optical depth in metres
  std::vector<uint8_t> table_row_has_edge;  // rows of the empty table where finish() finds a depth jump
  cv::Vec3b table_bgr;
  cv::Mat3b table_image;  // the empty table's colour image (copied row by row per frame)
  std::shared_ptr<const NoiseFields> noise;  // shared by the scenes of one seed and image size

  // Frame `index` without its images: its world, the rope's centreline samples and the boxes in
  // the camera frame, and the ground truth that follows from them. Throws for an index outside the
  // scene.
  struct Geometry {
    WorldState world;
    std::vector<Eigen::Vector3d> centre;
    std::vector<CameraBox> boxes;
    GroundTruth truth;
  };
  Geometry geometry(int index) const;

  WorldState world_at(int index) const {
    const double t = (index - options.background_frames) / options.fps;
    WorldState world = script(t);
    if (index < options.background_frames) {
      world.rope_present = false;
      std::erase_if(world.boxes, [](const Box& box) { return !box.prop; });
    }
    return world;
  }

  cv::Vec3b shade(const detail::Albedo& albedo, const Eigen::Vector3d& normal_camera) const {
    const double s = look.ambient + look.diffuse * std::max(0.0, normal_camera.dot(light_camera));
    return cv::Vec3b(cv::saturate_cast<uint8_t>(albedo[0] * s), cv::saturate_cast<uint8_t>(albedo[1] * s),
                     cv::saturate_cast<uint8_t>(albedo[2] * s));
  }

  // Pixel rectangle [u0, u1] x [v0, v1] covering the camera-frame points, grown by margin_px.
  bool bounding_rect(const Eigen::Vector3d* points, int count, double margin_px, int& u0, int& u1, int& v0,
                     int& v1) const {
    double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
    for (int i = 0; i < count; ++i) {
      if (points[i].z() < 0.05) {  // behind or at the camera: fall back to the whole image
        umin = vmin = -1e30;
        umax = vmax = 1e30;
        break;
      }
      const Eigen::Vector2d px = intrinsics.project(points[i]);
      umin = std::min(umin, px.x());
      umax = std::max(umax, px.x());
      vmin = std::min(vmin, px.y());
      vmax = std::max(vmax, px.y());
    }
    u0 = static_cast<int>(std::max(0.0, std::floor(umin - margin_px)));
    v0 = static_cast<int>(std::max(0.0, std::floor(vmin - margin_px)));
    u1 = static_cast<int>(std::min<double>(intrinsics.width - 1, std::ceil(umax + margin_px)));
    v1 = static_cast<int>(std::min<double>(intrinsics.height - 1, std::ceil(vmax + margin_px)));
    return u0 <= u1 && v0 <= v1;
  }

  // Rows v0..v1 of the frame start as the empty table before anything is drawn on them.
  void copy_table_rows(int v0, int v1, DrawnRows& rows, cv::Mat1f& zbuf, cv::Mat3b& bgr) const {
    for (int v = v0; v <= v1; ++v) {
      if (rows.contains(v)) continue;
      rows.copied[static_cast<size_t>(v)] = 1;
      std::memcpy(zbuf[v], table_depth_m[v], sizeof(float) * static_cast<size_t>(zbuf.cols));
      std::memcpy(bgr.ptr<uint8_t>(v), table_image.ptr<uint8_t>(v), 3 * static_cast<size_t>(bgr.cols));
    }
  }

  // Ray-capsule intersection for rays from the camera origin with direction (x', y', 1), so the
  // ray parameter is the optical depth. Writes the nearest hits into the z-buffer.
  void raster_capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, DrawnRows& touched, cv::Mat1f& zbuf,
                      cv::Mat3b& bgr, const detail::Albedo& albedo) const {
    const Eigen::Vector3d ends[2] = {a, b};
    const double zmin = std::min(a.z(), b.z()) - r;
    if (zmin < 0.05) return;
    const double margin = intrinsics.fx * r / zmin + 1.5;
    int u0, u1, v0, v1;
    if (!bounding_rect(ends, 2, margin, u0, u1, v0, v1)) return;
    copy_table_rows(v0, v1, touched, zbuf, bgr);
    const Eigen::Vector3d ba = b - a;
    const Eigen::Vector3d oa = -a;
    const double baba = ba.dot(ba);
    const double baoa = ba.dot(oa);
    const double oaoa = oa.dot(oa);
    const double r2 = r * r;
    for (int v = v0; v <= v1; ++v) {
      float* zrow = zbuf[v];
      cv::Vec3b* crow = bgr[v];
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector3d d(ray_x[u], ray_y[v], 1.0);
        const double dd = d.dot(d);
        const double bard = ba.dot(d);
        const double rdoa = d.dot(oa);
        // Infinite cylinder: |w|² − (w·ba)²/|ba|² = r² with w = t·d − a.
        const double qa = baba * dd - bard * bard;
        const double qb = baba * rdoa - baoa * bard;
        const double qc = baba * oaoa - baoa * baoa - r2 * baba;
        double t = std::numeric_limits<double>::infinity();
        bool hit = false;
        if (qa > 1e-18) {
          const double h = qb * qb - qa * qc;
          if (h < 0.0) continue;  // misses the infinite cylinder, so the capsule too
          const double tc = (-qb - std::sqrt(h)) / qa;
          const double y = baoa + tc * bard;
          if (y > 0.0 && y < baba) {
            t = tc;
            hit = true;
          }
        }
        if (!hit) {  // end spheres
          for (const Eigen::Vector3d& c : ends) {
            const double b_half = -d.dot(c);
            const double cc = c.dot(c) - r2;
            const double h = b_half * b_half - dd * cc;
            if (h < 0.0) continue;
            const double ts = (-b_half - std::sqrt(h)) / dd;
            if (ts > 0.0 && ts < t) {
              t = ts;
              hit = true;
            }
          }
        }
        if (!hit || t >= zrow[u]) continue;
        zrow[u] = static_cast<float>(t);
        const Eigen::Vector3d p = t * d;
        const double along = std::clamp((p - a).dot(ba) / baba, 0.0, 1.0);
        crow[u] = shade(albedo, (p - (a + along * ba)) / r);
      }
    }
  }

  void raster_box(const CameraBox& box, DrawnRows& touched, cv::Mat1f& zbuf, cv::Mat3b& bgr) const {
    Eigen::Vector3d corners[8];
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d sign((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
      corners[i] = box.axes * sign.cwiseProduct(box.half) - box.axes * box.origin;
    }
    int u0, u1, v0, v1;
    if (!bounding_rect(corners, 8, 1.0, u0, u1, v0, v1)) return;
    copy_table_rows(v0, v1, touched, zbuf, bgr);
    for (int v = v0; v <= v1; ++v) {
      float* zrow = zbuf[v];
      cv::Vec3b* crow = bgr[v];
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector3d d = box.to_box * Eigen::Vector3d(ray_x[u], ray_y[v], 1.0);
        double t_enter, t_exit;
        int axis;
        if (!detail::ray_slab(box.origin, d, box.half, t_enter, t_exit, axis)) continue;
        if (t_enter <= 0.0 || t_enter >= zrow[u]) continue;
        zrow[u] = static_cast<float>(t_enter);
        const double sign = d[axis] > 0 ? -1.0 : 1.0;
        crow[u] = shade(box.albedo, sign * box.axes.col(axis));
      }
    }
  }

  CameraBox to_camera(const Box& box) const {
    CameraBox out;
    out.axes = world_to_camera.linear() * box.axes;
    out.to_box = out.axes.transpose();
    out.origin = out.to_box * (-(world_to_camera * box.centre));
    out.half = box.half;
    out.albedo = box.albedo;
    return out;
  }

  // Is the straight segment from the camera to p (camera frame) blocked by a box?
  static bool blocked(const std::vector<CameraBox>& boxes, const Eigen::Vector3d& p) {
    for (const CameraBox& box : boxes) {
      double t_enter, t_exit;
      int axis;
      if (detail::ray_slab(box.origin, box.to_box * p, box.half, t_enter, t_exit, axis) && t_enter < 1.0 - 1e-9 &&
          t_exit > 0.0)
        return true;
    }
    return false;
  }

  // Noise, quantisation and invalid pixels: zbuf (metres, clean) → depth_mm; colour noise in place.
  // This pass touches every pixel, so it dominates the frame time. Per-pixel noise is read from
  // fields of independent samples made once per seed (NoiseFields),
  // starting at an offset drawn from (seed, frame index): every frame gets fresh values at every
  // pixel, deterministically. The depth pass runs eight pixels at a time, the edge pass skips
  // rows of bare table (no jump there) and four-pixel runs without one; the output is the same,
  // bit for bit, as the plain per-pixel loops it replaced (checked on whole scenes).
  void finish(int index, const cv::Mat1f& zbuf, const DrawnRows& touched, cv::Mat3b& bgr, cv::Mat1w& depth_mm) const {
    const int w = intrinsics.width, h = intrinsics.height;
    const bool depth_noise = options.depth_noise;
    const bool color_noise = options.color_noise;
    uint64_t state = (static_cast<uint64_t>(options.seed) << 32) ^
                     (static_cast<uint64_t>(index) * 0xD1B54A32D192ED03ull) ^ 0x243F6A8885A308D3ull;
    detail::splitmix64(state);
    const size_t depth_offset = detail::splitmix64(state) % kNoiseFieldSlack;
    const size_t color_offset = detail::splitmix64(state) % (3 * kNoiseFieldSlack);
    const float sigma_at_1m_mm = static_cast<float>(look.depth_sigma_mm);
    // A row nothing was drawn on is the table's own row (zbuf and bgr hold no copy of it).
    const auto z_row = [&](int v) { return touched.contains(v) ? zbuf[v] : table_depth_m[v]; };
    for (int v = 0; v < h; ++v) {
      const float* zrow = z_row(v);
      uint16_t* drow = depth_mm[v];
      if (depth_noise) {
        const float* nrow = noise->depth.data() + depth_offset + static_cast<size_t>(v) * w;
        int u = 0;
        // Eight pixels at a time, the same float operations in the same order as the scalar tail
        // (so the same values): z·1000 + ((n·σ)·z)·z, + 0.5, clamped, truncated.
        const cv::v_float32x4 k1000 = cv::v_setall_f32(1000.0f), sigma = cv::v_setall_f32(sigma_at_1m_mm);
        const cv::v_float32x4 half = cv::v_setall_f32(0.5f), lo = cv::v_setall_f32(0.0f),
                              hi = cv::v_setall_f32(65535.0f);
        const auto to_mm = [&](int at) {
          const cv::v_float32x4 z = cv::v_load(zrow + at);
          const cv::v_float32x4 z_mm = z * k1000 + ((cv::v_load(nrow + at) * sigma) * z) * z;
          return cv::v_reinterpret_as_u32(cv::v_trunc(cv::v_min(cv::v_max(z_mm + half, lo), hi)));
        };
        for (; u + 8 <= w; u += 8) cv::v_store(drow + u, cv::v_pack(to_mm(u), to_mm(u + 4)));
        for (; u < w; ++u) {
          const float z = zrow[u];
          const float z_mm = z * 1000.0f + nrow[u] * sigma_at_1m_mm * z * z;  // sigma ∝ z²
          drow[u] = static_cast<uint16_t>(std::clamp(z_mm + 0.5f, 0.0f, 65535.0f));
        }
      } else {
        for (int u = 0; u < w; ++u) drow[u] = static_cast<uint16_t>(std::min(zrow[u] * 1000.0f + 0.5f, 65535.0f));
      }
      if (!touched.contains(v))
        std::memcpy(bgr.ptr<uint8_t>(v), table_image.ptr<uint8_t>(v), 3 * static_cast<size_t>(w));
      if (color_noise) {
        uint8_t* crow = bgr.ptr<uint8_t>(v);
        const int8_t* nrow = noise->color.data() + color_offset + static_cast<size_t>(v) * 3 * w;
        for (int i = 0; i < 3 * w; ++i)
          crow[i] = static_cast<uint8_t>(std::clamp(static_cast<int>(crow[i]) + nrow[i], 0, 255));
      }
    }
    if (depth_noise) {  // random dropouts
      const uint64_t dropouts = static_cast<uint64_t>(kRandomDropout * w * h + 0.5);
      for (uint64_t i = 0; i < dropouts; ++i) {
        const uint64_t pixel = detail::splitmix64(state) % (static_cast<uint64_t>(w) * h);
        depth_mm(static_cast<int>(pixel / w), static_cast<int>(pixel % w)) = 0;
      }
    }
    if (!depth_noise) return;
    // Edges: the far side of a depth jump loses its pixel; along rows the far side to the left of
    // a foreground object loses a band as wide as the IR projector's parallax (Kinect shadow);
    // the near side's edge pixel is lost with probability kForegroundEdgeDropout.
    const float jump = static_cast<float>(kEdgeJumpM);
    const auto coin = [&state] {
      return static_cast<double>(detail::splitmix64(state) >> 11) * 0x1.0p-53 < kForegroundEdgeDropout;
    };
    for (int v = 0; v < h; ++v) {
      // Rows v and v + 1 are the bare table and it has no jump there: nothing to do (no coin).
      if (!touched.contains(v) && !touched.contains(std::min(v + 1, h - 1)) && !table_row_has_edge[v]) continue;
      const float* zrow = z_row(v);
      const float* znext = z_row(std::min(v + 1, h - 1));
      uint16_t* drow = depth_mm[v];
      uint16_t* dnext = depth_mm[std::min(v + 1, h - 1)];
      const cv::v_float32x4 vjump = cv::v_setall_f32(jump);
      for (int u = 0; u + 1 < w; ++u) {
        // Four pixels at once where none has a neighbour beyond the jump (nearly everywhere):
        // the rule below does nothing there and draws no coin, so skipping them changes nothing.
        if (u + 4 < w) {
          const cv::v_float32x4 z0 = cv::v_load(zrow + u);
          const cv::v_float32x4 far =
              cv::v_max(cv::v_abs(z0 - cv::v_load(zrow + u + 1)), cv::v_abs(z0 - cv::v_load(znext + u)));
          if (!cv::v_check_any(far > vjump)) {
            u += 3;
            continue;
          }
        }
        const float z0 = zrow[u];
        const float dh = z0 - zrow[u + 1];
        const float dv = z0 - znext[u];
        if (std::max(std::abs(dh), std::abs(dv)) <= jump) continue;  // the common case
        if (dh > jump) {  // right neighbour nearer: shadow band to the left
          const double z1 = zrow[u + 1];
          const int band = std::max(1, static_cast<int>(std::lround(kBaselineFocalPx * (1.0 / z1 - 1.0 / z0))));
          for (int k = 0; k < band && u - k >= 0; ++k) drow[u - k] = 0;
          if (coin()) drow[u + 1] = 0;
        } else if (dh < -jump) {
          drow[u + 1] = 0;
          if (coin()) drow[u] = 0;
        }
        if (v + 1 < h) {
          if (dv > jump)
            drow[u] = 0;
          else if (dv < -jump)
            dnext[u] = 0;
        }
      }
    }
  }
};

std::vector<Eigen::Vector3d> detail::integrate_centreline(const RopeSpec& spec, double length, double radius,
                                                          int steps) {
  const double ds = length / steps;
  const double s_held = spec.lift_s * length;
  const double w = spec.lift_half_width;
  auto height = [&](double s) {
    const double x = s - s_held;
    if (spec.lift_height <= 0.0 || std::abs(x) >= w) return radius;
    const double c = std::cos(0.5 * M_PI * x / w);
    return radius + spec.lift_height * c * c;
  };
  std::vector<Eigen::Vector3d> points(steps + 1);
  points[0] = Eigen::Vector3d(0, 0, radius);
  double heading = 0.0;
  std::vector<double> headings(steps + 1, 0.0);
  for (int k = 0; k < steps; ++k) {
    const double s_mid = (k + 0.5) * ds;
    const double kappa = spec.curvature ? spec.curvature(s_mid) : 0.0;
    const double heading_mid = heading + 0.5 * ds * kappa;
    heading += ds * kappa;
    headings[k + 1] = heading;
    const double rise = std::clamp((height((k + 1) * ds) - height(k * ds)) / ds, -1.0, 1.0);
    const double horizontal = std::sqrt(1.0 - rise * rise);
    points[k + 1] =
        points[k] + ds * Eigen::Vector3d(horizontal * std::cos(heading_mid), horizontal * std::sin(heading_mid), rise);
  }
  // Rigid placement: the midpoint to spec.mid, its tangent to spec.mid_heading.
  const int mid = steps / 2;
  const double turn = spec.mid_heading - headings[mid];
  const Eigen::Rotation2Dd rotation(turn);
  const Eigen::Vector2d pivot = points[mid].head<2>();
  for (Eigen::Vector3d& p : points) p.head<2>() = spec.mid + rotation * (p.head<2>() - pivot);
  return points;
}

std::vector<Eigen::Vector3d> detail::sample_material_centreline(const Eigen::Matrix3Xd& points, int steps) {
  const Eigen::Index segments = points.cols() - 1;
  std::vector<Eigen::Vector3d> samples(static_cast<size_t>(steps) + 1);
  for (int k = 0; k <= steps; ++k) {
    const double u = static_cast<double>(k) * static_cast<double>(segments) / steps;
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(u), segments - 1);
    const double a = u - static_cast<double>(i);
    samples[static_cast<size_t>(k)] = (1.0 - a) * points.col(i) + a * points.col(i + 1);
  }
  return samples;
}

CameraIntrinsics detail::scene_intrinsics(int width, int height) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 525.0 * width / 640.0;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

bool detail::in_image(const CameraIntrinsics& k, const Eigen::Vector3d& p, double margin_px) {
  if (p.z() < 0.05) return false;
  const Eigen::Vector2d px = k.project(p);
  return px.x() >= margin_px && px.x() <= k.width - 1.0 - margin_px && px.y() >= margin_px &&
         px.y() <= k.height - 1.0 - margin_px;
}

std::vector<std::string> Scene::names() { return detail::script_names(); }
std::vector<std::string> Scene::families() { return detail::family_names(); }
std::string Scene::family_description(const std::string& family) { return detail::family_description(family); }

Scene Scene::make(const std::string& name, const SceneOptions& options) {
  if (options.width <= 0 || options.height <= 0 || options.fps <= 0 || options.truth_nodes < 2 ||
      options.rope_length <= 0 || options.rope_radius <= 0 || options.background_frames < 0 || options.frames < 0)
    throw std::invalid_argument("synth scene '" + name + "': invalid SceneOptions");
  if (options.frames > kMaxSceneFrames) {
    throw std::invalid_argument("synth scene '" + name + "': " + std::to_string(options.frames) +
                                " frames is more than the " + std::to_string(kMaxSceneFrames) +
                                " (an hour at 30 Hz) a scene may have");
  }
  auto impl = std::make_unique<Impl>();
  const detail::CameraPlacement placement;
  detail::ScriptInfo info = detail::make_script(name, options, placement);
  impl->name = name;
  impl->description = info.description;
  impl->options = options;
  // A family scene draws its rope and its noise seed.
  if (info.rope_length) impl->options.rope_length = *info.rope_length;
  if (info.rope_radius) impl->options.rope_radius = *info.rope_radius;
  if (info.noise_seed) impl->options.seed = *info.noise_seed;
  impl->frames = options.frames > 0 ? options.frames : info.frames;
  impl->script = std::move(info.script);
  impl->look = info.look;
  impl->parameters = std::move(info.parameters);
  impl->intrinsics = detail::scene_intrinsics(options.width, options.height);
  const CameraIntrinsics& k = impl->intrinsics;
  impl->camera_to_world = detail::look_at(placement);
  impl->world_to_camera = impl->camera_to_world.inverse();
  impl->light_camera = impl->world_to_camera.linear() * Eigen::Vector3d(0.3, -0.4, 1.0).normalized();
  impl->ray_x.resize(k.width);
  impl->ray_y.resize(k.height);
  for (int u = 0; u < k.width; ++u) impl->ray_x[u] = (u - k.cx) / k.fx;
  for (int v = 0; v < k.height; ++v) impl->ray_y[v] = (v - k.cy) / k.fy;
  // The table is the world plane z = 0 and fills the whole view: optical depth of each pixel's
  // ray hit, t = −eye_z / (world-z component of the ray (x', y', 1)).
  const Eigen::Matrix3d& R = impl->camera_to_world.linear();
  const double eye_z = impl->camera_to_world.translation().z();
  impl->table_depth_m.create(k.height, k.width);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double dz = R(2, 0) * impl->ray_x[u] + R(2, 1) * impl->ray_y[v] + R(2, 2);
      impl->table_depth_m(v, u) = dz < -1e-6 ? static_cast<float>(-eye_z / dz) : 0.0f;
    }
  // finish()'s edge rule on the empty table, row by row (it fills the view: normally no row).
  impl->table_row_has_edge.assign(k.height, 0);
  for (int v = 0; v < k.height; ++v) {
    const float* zrow = impl->table_depth_m[v];
    const float* znext = impl->table_depth_m[std::min(v + 1, k.height - 1)];
    for (int u = 0; u + 1 < k.width; ++u)
      if (std::max(std::abs(zrow[u] - zrow[u + 1]), std::abs(zrow[u] - znext[u])) > static_cast<float>(kEdgeJumpM))
        impl->table_row_has_edge[v] = 1;
  }
  impl->table_bgr = impl->shade(kTableAlbedo, impl->world_to_camera.linear().col(2));
  impl->table_image = cv::Mat3b(k.height, k.width, impl->table_bgr);
  if (options.depth_noise || options.color_noise)
    impl->noise = shared_noise_fields(static_cast<size_t>(k.width) * k.height, impl->options.seed);
  return Scene(std::move(impl));
}

Scene::Scene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

const std::string& Scene::name() const { return impl_->name; }
const std::string& Scene::description() const { return impl_->description; }
int Scene::frame_count() const { return impl_->frames; }
int Scene::background_frames() const { return impl_->options.background_frames; }
double Scene::rope_length() const { return impl_->options.rope_length; }
double Scene::rope_radius() const { return impl_->options.rope_radius; }
const std::vector<std::pair<std::string, std::string>>& Scene::parameters() const { return impl_->parameters; }
const CameraIntrinsics& Scene::intrinsics() const { return impl_->intrinsics; }
const Eigen::Isometry3d& Scene::camera_to_world() const { return impl_->camera_to_world; }

Scene::Impl::Geometry Scene::Impl::geometry(int index) const {
  if (index < 0 || index >= frames)
    throw std::out_of_range("synth scene '" + name + "': frame " + std::to_string(index) + " outside [0, " +
                            std::to_string(frames) + ")");
  const SceneOptions& o = options;
  Geometry g;
  g.world = world_at(index);
  const WorldState& world = g.world;
  const bool explicit_rope = world.centreline.cols() >= 2;
  bool in_view = true;  // an explicit rope's truth is present only while all of it is in the image
  if (world.rope_present) {
    g.centre = explicit_rope ? detail::sample_material_centreline(world.centreline, kCentrelineSteps)
                             : detail::integrate_centreline(world.rope, o.rope_length, o.rope_radius, kCentrelineSteps);
    for (Eigen::Vector3d& p : g.centre) p = world_to_camera * p;
    if (explicit_rope)
      in_view = std::all_of(g.centre.begin(), g.centre.end(),
                            [this](const Eigen::Vector3d& p) { return detail::in_image(intrinsics, p); });
  }
  for (const Box& box : world.boxes) g.boxes.push_back(to_camera(box));

  GroundTruth& truth = g.truth;
  for (const detail::GripperPose& pose : world.grippers) {
    GripperState gripper;
    gripper.id = pose.id;
    gripper.closed = pose.closed;
    gripper.position = world_to_camera * pose.position;
    truth.grippers.push_back(gripper);
  }
  truth.rope_present = world.rope_present && in_view;
  const int n = o.truth_nodes;
  truth.nodes = Eigen::MatrixX3d::Zero(n, 3);
  truth.node_occluded.assign(n, false);
  if (truth.rope_present) {
    for (int i = 0; i < n; ++i) {
      // Equal arc length: node i at s = i·L/(n−1), linear between the 0.5 mm samples.
      const double f = static_cast<double>(i) * kCentrelineSteps / (n - 1);
      const int k = std::min(static_cast<int>(f), kCentrelineSteps - 1);
      const double a = f - k;
      const Eigen::Vector3d p = (1.0 - a) * g.centre[k] + a * g.centre[k + 1];
      truth.nodes.row(i) = p.transpose();
      truth.node_occluded[i] = blocked(g.boxes, p);
    }
    int hidden = 0;
    for (const Eigen::Vector3d& p : g.centre) hidden += blocked(g.boxes, p) ? 1 : 0;
    truth.occluded_fraction = static_cast<double>(hidden) / static_cast<double>(g.centre.size());
  }
  return g;
}

GroundTruth Scene::truth(int index) const { return impl_->geometry(index).truth; }

SceneFrame Scene::render(int index) const {
  const Impl& m = *impl_;
  Impl::Geometry g = m.geometry(index);
  const SceneOptions& o = m.options;

  SceneFrame out;
  RgbdFrame& frame = out.frame;
  frame.utime = 1'000'000'000LL + std::llround(index * 1e6 / o.fps);
  frame.sequence = index;
  frame.intrinsics = m.intrinsics;

  cv::Mat1f zbuf(m.intrinsics.height, m.intrinsics.width);  // rows filled when drawn on (DrawnRows)
  DrawnRows touched;
  touched.copied.assign(static_cast<size_t>(m.intrinsics.height), 0);
  cv::Mat3b bgr(m.intrinsics.height, m.intrinsics.width);
  if (g.world.rope_present) {
    const std::vector<Eigen::Vector3d>& centre = g.centre;
    for (int k = 0; k + kCapsuleStride <= kCentrelineSteps; k += kCapsuleStride)
      m.raster_capsule(centre[k], centre[k + kCapsuleStride], o.rope_radius, touched, zbuf, bgr, m.look.rope);
    if (kCentrelineSteps % kCapsuleStride != 0)
      m.raster_capsule(centre[kCentrelineSteps - kCentrelineSteps % kCapsuleStride], centre[kCentrelineSteps],
                       o.rope_radius, touched, zbuf, bgr, m.look.rope);
  }
  for (const CameraBox& box : g.boxes) m.raster_box(box, touched, zbuf, bgr);

  cv::Mat1w depth(m.intrinsics.height, m.intrinsics.width);
  m.finish(index, zbuf, touched, bgr, depth);
  frame.bgr = bgr;
  frame.depth_mm = depth;
  out.truth = std::move(g.truth);
  return out;
}

}  // namespace ropetrack::synthetic
