// write_tum: a scene as a `tum:` folder (docs/design.md, "Sources") plus its ground truth.
//
// Files written into out_dir:
//   rgb.txt, depth.txt     "# ..." header, then `timestamp rgb/<timestamp>.png` (resp. depth/...)
//                          per frame; timestamp = utime · 1e-6 s with 6 decimals (exact µs).
//   rgb/*.png              8-bit BGR colour as OpenCV writes it (PNG stores RGB order).
//   depth/*.png            16-bit depth in millimetres, 0 = invalid (depth_scale 1000 per metre).
//   camera.yaml            ROS camera_info YAML (image_width, image_height, camera_name,
//                          camera_matrix, distortion_model, distortion_coefficients,
//                          rectification_matrix, projection_matrix) + `depth_scale: 1000`.
//   groundtruth.txt        text-track format (ropetrack::formats::write_track_line): `timestamp x0 y0 z0 ...`
//                          camera optical frame, metres; only frames with the rope present.
//   scene.yaml             a ropetrack config with what a user knows of the rope: rope.radius (the
//                          length as a comment: a user who did not measure it leaves it to the
//                          tracker), then the scene's drawn parameters as comments (families).
//   grippers.txt           the robot's grippers (formats/gripper_file.hpp: `timestamp id closed x y
//                          z qx qy qz qw`), one line per gripper per frame with one; only scenes
//                          with hands.
//   groundtruth_occlusion.txt
//                          `timestamp occluded_fraction b0 b1 ... b(N-1)` with b_i = 1 when an
//                          occluder hides node i from the camera; only frames with the rope present.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "ropetrack/formats/gripper_file.hpp"
#include "ropetrack/formats/text_track.hpp"
#include "ropetrack/synthetic/scene.hpp"

namespace ropetrack::synthetic {
using ropetrack::formats::format_gripper_line;
using ropetrack::formats::utime_to_seconds;
using ropetrack::formats::write_track_line;

namespace {

std::string timestamp_text(int64_t utime) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%lld.%06lld", static_cast<long long>(utime / 1'000'000),
                static_cast<long long>(utime % 1'000'000));
  return buffer;
}

std::ofstream open_text(const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("synth: cannot open " + path.string() + " for writing: " + std::strerror(errno));
  return out;
}

void close_text(std::ofstream& out, const std::filesystem::path& path) {
  out.close();
  if (!out)
    throw std::runtime_error("synth: error writing " + path.string() + ": " + std::strerror(errno ? errno : EIO));
}

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  bool ok = false;
  errno = 0;
  try {
    ok = cv::imwrite(path.string(), image, params);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("synth: cannot write " + path.string() + ": " + e.what());
  }
  if (!ok) {
    throw std::runtime_error("synth: cannot write " + path.string() + ": " +
                             (errno != 0 ? std::strerror(errno) : "OpenCV could not write the PNG"));
  }
}

void write_camera_yaml(const std::filesystem::path& path, const Scene& scene) {
  const CameraIntrinsics& k = scene.intrinsics();
  std::ofstream out = open_text(path);
  out << std::setprecision(17);
  const auto& d = k.distortion;
  out << "# ROS camera_info of the synthetic Kinect-like camera of scene '" << scene.name() << "'\n"
      << "# depth_scale: depth PNG units per metre (millimetres)\n";
  const Eigen::Matrix4d pose = scene.camera_to_world().matrix();
  out << "# camera_to_world (optical frame -> table frame, table z = 0), row-major 4x4:";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out << ' ' << pose(r, c);
  out << "\n"
      << "image_width: " << k.width << "\n"
      << "image_height: " << k.height << "\n"
      << "camera_name: ropetrack_synth_" << scene.name() << "\n"
      << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << k.fx << ", 0, " << k.cx << ", 0, " << k.fy << ", " << k.cy
      << ", 0, 0, 1]\n"
      << "distortion_model: plumb_bob\n"
      << "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [" << d[0] << ", " << d[1] << ", " << d[2] << ", "
      << d[3] << ", " << d[4] << "]\n"
      << "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
      << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << k.fx << ", 0, " << k.cx << ", 0, 0, " << k.fy << ", "
      << k.cy << ", 0, 0, 0, 1, 0]\n"
      << "depth_scale: 1000\n";
  close_text(out, path);
}

void write_scene_yaml(const std::filesystem::path& path, const Scene& scene) {
  std::ofstream out = open_text(path);
  out << std::setprecision(6);
  out << "# ropetrack synthetic scene '" << scene.name() << "': " << scene.description() << "\n"
      << "# A ropetrack config with the rope's radius, as a user knows it:\n"
      << "#   ropetrack play --source tum:DIR --config DIR/scene.yaml\n"
      << "# The rope is " << scene.rope_length() << " m long; rope.length stays 0 (estimated by the tracker)\n"
      << "# unless you add `length: " << scene.rope_length() << "` below.\n"
      << "rope:\n"
      << "  radius: " << scene.rope_radius() << "\n";
  if (!scene.parameters().empty()) {
    out << "# What the scene drew:\n";
    for (const auto& [key, value] : scene.parameters()) out << "#   " << key << ": " << value << "\n";
  }
  close_text(out, path);
}

}  // namespace

void write_occlusion_header(std::ostream& out, const Scene& scene) {
  out << "# ground truth occlusion: fraction of the centreline hidden by occluders, then per "
         "node 1 = hidden by an occluder\n"
      << "# ropetrack synthetic scene '" << scene.name() << "': " << scene.description() << "\n"
      << "# timestamp occluded_fraction node_occluded_0 ... node_occluded_N-1\n";
}

void write_occlusion_line(std::ostream& out, const SceneFrame& f) {
  const auto precision = out.precision(6);
  out << timestamp_text(f.frame.utime) << ' ' << f.truth.occluded_fraction;
  for (bool hidden : f.truth.node_occluded) out << (hidden ? " 1" : " 0");
  out << '\n';
  out.precision(precision);
}

void write_tum(const Scene& scene, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const fs::path root(out_dir);
  for (const fs::path& dir : {root, root / "rgb", root / "depth"}) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
      throw std::runtime_error("synth: cannot create directory " + dir.string() +
                               (ec ? ": " + ec.message() : std::string()));
  }
  write_camera_yaml(root / "camera.yaml", scene);
  write_scene_yaml(root / "scene.yaml", scene);

  const fs::path rgb_list = root / "rgb.txt", depth_list = root / "depth.txt";
  const fs::path truth_path = root / "groundtruth.txt";
  const fs::path occlusion_path = root / "groundtruth_occlusion.txt";
  std::ofstream rgb = open_text(rgb_list), depth = open_text(depth_list);
  std::ofstream truth = open_text(truth_path), occlusion = open_text(occlusion_path);
  const std::string header = "# ropetrack synthetic scene '" + scene.name() + "': " + scene.description() + "\n";
  rgb << "# color images\n" << header << "# timestamp filename\n";
  depth << "# depth maps (16-bit PNG, millimetres, 0 = invalid)\n" << header << "# timestamp filename\n";
  truth << "# ground truth rope nodes, camera optical frame (x right, y down, z forward), metres\n"
        << header << "# timestamp x0 y0 z0 x1 y1 z1 ...\n";
  write_occlusion_header(occlusion, scene);

  std::string gripper_lines;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const SceneFrame f = scene.render(i);
    for (const GripperState& g : f.truth.grippers) gripper_lines += format_gripper_line({f.frame.utime, g});
    const std::string stamp = timestamp_text(f.frame.utime);
    const std::string rgb_name = "rgb/" + stamp + ".png";
    const std::string depth_name = "depth/" + stamp + ".png";
    write_png(root / rgb_name, f.frame.bgr);
    write_png(root / depth_name, f.frame.depth_mm);
    rgb << stamp << ' ' << rgb_name << '\n';
    depth << stamp << ' ' << depth_name << '\n';
    if (f.truth.rope_present) {
      write_track_line(truth, utime_to_seconds(f.frame.utime), f.truth.nodes);
      write_occlusion_line(occlusion, f);
    }
  }
  close_text(rgb, rgb_list);
  close_text(depth, depth_list);
  close_text(truth, truth_path);
  close_text(occlusion, occlusion_path);
  if (!gripper_lines.empty()) {
    const fs::path grippers_path = root / "grippers.txt";
    std::ofstream grippers = open_text(grippers_path);
    grippers << "# the robot's grippers: the hands' held points, camera optical frame, metres\n"
             << header << "# timestamp id closed x y z qx qy qz qw\n"
             << gripper_lines;
    close_text(grippers, grippers_path);
  }
}

}  // namespace ropetrack::synthetic
