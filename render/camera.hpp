#pragma once
// A pinhole camera: position, target, up, vertical field of view and image size, with OpenGL's
// view and projection matrices and the pixel a world point lands on. Presets frame the scene's
// bounds from the front (looking along +y, z up), the side (along -x), the top (along -z, y up)
// or an isometric corner (along (-1, 1, -1)); 2D runs are viewed from the front along -z, y up.
#include "render/render.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>

namespace slosh::render {

struct Camera {
  Eigen::Vector3d position = Eigen::Vector3d(0, 0, 1), target = Eigen::Vector3d::Zero(), up = Eigen::Vector3d::UnitY();
  double fov_deg = 40.0;    // vertical
  int width = 1280, height = 720;  // px
  double near_m = 0.01, far_m = 100.0;  // clip distances along the view axis

  Eigen::Matrix4d view() const;        // world -> eye (right-handed, looking along -z)
  Eigen::Matrix4d projection() const;  // eye -> clip
  // The pixel of a world point: x from the left edge, y from the top edge, pixel (i, j) covering
  // [i, i + 1) x [j, j + 1); empty when the point is behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const;
  double pixels_per_metre_at_unit_depth() const;  // height / (2 tan(fov / 2))
};

// Refuses a preset that is unknown, or that a run of this dimension cannot use (2D: "front" only).
// subject: how messages name it, e.g. "camera preset 'side'".
void check_camera_preset(const std::string& preset, int dimension, const std::string& subject);

// The camera for one frame. Given position/target/up replace the preset's; the preset's distance
// fits the bounds (with margins of 10 % vertically and 50 % horizontally); near and far enclose the bounds.
// pose: wall 0's 12 numbers (R row-major, t) when riding with the tank, else nullptr.
Camera make_camera(const CameraOptions& options, const RunGeometry& geometry, int width, int height, const double* pose);

}  // namespace slosh::render
