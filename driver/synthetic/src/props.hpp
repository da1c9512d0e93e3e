#pragma once
// Internal to ropetrack_synthetic: the colours and box builders shared by the scripted scenes
// (scripts.cpp) and the physics scenes (physics_scripts.cpp).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "world.hpp"

namespace ropetrack::synthetic::detail {

inline const Albedo kSleeveBlue{165, 95, 45};  // arm: blue sleeve (hue ≈ 215°)
inline const Albedo kGloveGrey{178, 172, 168};  // hand: light grey glove
inline const Albedo kOccluderGrey{140, 118, 104};  // a bluish-grey box
inline const Albedo kDistractorRed{38, 38, 200};  // same red as the rope

inline Box make_box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, double yaw, const Albedo& albedo,
                    bool prop = false) {
  Box box;
  box.centre = centre;
  box.half = half;
  box.axes = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  box.albedo = albedo;
  box.prop = prop;
  return box;
}

// A box whose long axis (its local z) runs from `from` along unit `direction` for `length`.
inline Box make_beam(const Eigen::Vector3d& from, const Eigen::Vector3d& direction, double length, double half_section,
                     const Albedo& albedo) {
  Box box;
  const Eigen::Vector3d z = direction.normalized();
  const Eigen::Vector3d x_raw = Eigen::Vector3d::UnitX() - z * z.x();  // world x, ⟂ to z
  const Eigen::Vector3d x = x_raw.norm() > 1e-6 ? x_raw.normalized() : Eigen::Vector3d::UnitY();
  box.axes.col(0) = x;
  box.axes.col(1) = z.cross(x);
  box.axes.col(2) = z;
  box.half = Eigen::Vector3d(half_section, half_section, 0.5 * length);
  box.centre = from + 0.5 * length * z;
  box.albedo = albedo;
  return box;
}

}  // namespace ropetrack::synthetic::detail
