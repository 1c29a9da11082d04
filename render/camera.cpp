#include "render/camera.hpp"

#include "core/error.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace slosh::render {

Eigen::Matrix4d Camera::view() const {
  const Eigen::Vector3d f = (target - position).normalized();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(position);
  m(1, 3) = -u.dot(position);
  m(2, 3) = f.dot(position);
  return m;
}

Eigen::Matrix4d Camera::projection() const {
  // gluPerspective: maps eye depth [-near, -far] to NDC z [-1, 1].
  const double t = 1.0 / std::tan(0.5 * fov_deg * std::numbers::pi / 180.0);
  const double aspect = double(width) / double(height);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (far_m + near_m) / (near_m - far_m);
  p(2, 3) = 2.0 * far_m * near_m / (near_m - far_m);
  p(3, 2) = -1.0;
  return p;
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector4d clip = projection() * view() * world.homogeneous();
  if (clip.w() <= 0.0) return std::nullopt;
  const double nx = clip.x() / clip.w(), ny = clip.y() / clip.w();
  return Eigen::Vector2d(0.5 * (nx + 1.0) * width, 0.5 * (1.0 - ny) * height);
}

double Camera::pixels_per_metre_at_unit_depth() const {
  return 0.5 * height / std::tan(0.5 * fov_deg * std::numbers::pi / 180.0);
}

void check_camera_preset(const std::string& preset, int dimension, const std::string& subject) {
  if (preset != "front" && preset != "side" && preset != "top" && preset != "iso")
    throw InputError(fmt::format("{} is unknown (choose front, side, top or iso)", subject));
  if (dimension == 2 && preset != "front")
    throw InputError(fmt::format("{}: a 2D run is viewed from the front only (use preset = \"front\" or give position and target)", subject));
}

Camera make_camera(const CameraOptions& options, const RunGeometry& geometry, int width, int height, const double* pose) {
  if (width < 1 || height < 1) throw InputError(fmt::format("image size {} x {}: both must be at least 1 px", width, height));
  if (!(options.fov_deg > 0.0 && options.fov_deg < 179.0))
    throw InputError(fmt::format("camera fov_deg = {}: must lie in (0, 179) degrees", options.fov_deg));
  const Eigen::Vector3d lo(geometry.bounds_min.data()), hi(geometry.bounds_max.data());
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  std::string preset = options.preset.empty() ? (geometry.dimension == 2 ? "front" : "iso") : options.preset;
  check_camera_preset(preset, geometry.dimension, fmt::format("camera preset '{}'", preset));

  // Direction of view and up for the preset.
  Eigen::Vector3d dir, up;
  if (geometry.dimension == 2) {
    dir = Eigen::Vector3d(0, 0, -1);
    up = Eigen::Vector3d::UnitY();
  } else if (preset == "front") {
    dir = Eigen::Vector3d(0, 1, 0), up = Eigen::Vector3d::UnitZ();
  } else if (preset == "side") {
    dir = Eigen::Vector3d(-1, 0, 0), up = Eigen::Vector3d::UnitZ();
  } else if (preset == "top") {
    dir = Eigen::Vector3d(0, 0, -1), up = Eigen::Vector3d::UnitY();
  } else {  // iso (check_camera_preset knows no other)
    dir = Eigen::Vector3d(-1, 1, -1).normalized(), up = Eigen::Vector3d::UnitZ();
  }

  // Fit: every corner c of the bounds, at lateral offsets (x, y) and depth z beyond the centre,
  // must satisfy |x| <= (d + z) tan(fov_x / 2) and |y| <= (d + z) tan(fov_y / 2).
  // Margins: 10 % vertically, 50 % horizontally, which keeps the content clear of the time stamp
  // (top left) and the colour bar (right).
  const double ty = std::tan(0.5 * options.fov_deg * std::numbers::pi / 180.0) / 1.10;
  const double tx = std::tan(0.5 * options.fov_deg * std::numbers::pi / 180.0) * double(width) / double(height) / 1.50;
  const Eigen::Vector3d right = dir.cross(up).normalized(), true_up = right.cross(dir);
  double distance = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d r = c - centre;
    distance = std::max({distance, std::abs(r.dot(right)) / tx - r.dot(dir), std::abs(r.dot(true_up)) / ty - r.dot(dir)});
  }
  const double extent = std::max((hi - lo).norm(), 1e-6);
  distance = std::max(distance, 0.05 * extent);

  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.fov_deg = options.fov_deg;
  cam.position = options.position ? Eigen::Vector3d(options.position->data()) : Eigen::Vector3d(centre - distance * dir);
  cam.target = options.target ? Eigen::Vector3d(options.target->data()) : centre;
  cam.up = options.up ? Eigen::Vector3d(options.up->data()) : true_up;
  if (pose != nullptr) {
    Eigen::Matrix3d r;
    r << pose[0], pose[1], pose[2], pose[3], pose[4], pose[5], pose[6], pose[7], pose[8];
    const Eigen::Vector3d t(pose[9], pose[10], pose[11]);
    cam.position = r * cam.position + t;
    cam.target = r * cam.target + t;
    cam.up = r * cam.up;
  }
  const Eigen::Vector3d forward = cam.target - cam.position;
  if (forward.norm() < 1e-12) throw InputError("camera position and target coincide: move one of them");
  if (!(cam.up.norm() > 1e-12)) throw InputError("camera up is the zero vector: give the direction that is up in the image (for example 0,0,1)");
  if (forward.normalized().cross(cam.up).norm() < 1e-9)
    throw InputError("camera up is parallel to the view direction (target - position): choose another up");

  // Near and far enclose the bounds with room for a tank that moves up to one extent away.
  const double to_centre = (centre - cam.position).norm();
  cam.far_m = to_centre + 2.0 * extent;
  cam.near_m = std::max(to_centre - 2.0 * extent, 1e-4 * cam.far_m);
  return cam;
}

}  // namespace slosh::render
