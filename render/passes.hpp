#pragma once
// The GL passes a Renderer runs (internal): sphere impostors, wall meshes and edges, and the
// screen-space liquid surface. Each pass owns its programs and buffers; the Renderer owns the
// framebuffers and the order.
#include "output/run_reader.hpp"
#include "render/gl_util.hpp"

#include <Eigen/Core>

#include <vector>

namespace slosh::render {

// What every pass needs of the camera for one image.
struct View {
  Eigen::Matrix4f view, projection;   // world -> eye, eye -> clip
  Eigen::Matrix3f eye_to_world;       // rotation only
  Eigen::Vector3f light;              // eye space, unit, towards the light
  Eigen::Vector3f world_up;           // z in 3D, y in 2D
  int width = 0, height = 0;          // px
  float tan_half_x = 0, tan_half_y = 0;
  float pixels_per_metre = 0;         // at unit depth: height / (2 tan(fov_y / 2))
};

// Fluid particles as ray-cast spheres on camera-facing quads (one instanced quad per particle,
// sized to the sphere's exact perspective silhouette), with per-fragment depth and normal.
class SpherePass {
 public:
  SpherePass();
  ~SpherePass();
  SpherePass(const SpherePass&) = delete;
  SpherePass& operator=(const SpherePass&) = delete;
  // centres: N x 3 (m, world); colours: N x 3 in [0, 1].
  void upload(const std::vector<float>& centres, const std::vector<float>& colours);
  void draw_shaded(const View& view, float radius, bool is_flat) const;  // colour + depth
  void draw_depth(const View& view, float radius) const;     // R32F eye distance along -z, + depth
  void draw_thickness(const View& view, float radius) const;  // R32F chord length, add-blended
  int count() const { return count_; }

 private:
  void draw(const Program& program, const View& view, float radius) const;
  Program shaded_, depth_, thickness_;
  GLuint vao_ = 0, centres_ = 0, colours_ = 0;
  int count_ = 0;
};

// The walls: triangles (3D) shaded flat, or edges as screen-space lines of a width in pixels;
// 2D walls are segments, always drawn as lines.
class WallPass {
 public:
  WallPass(const std::vector<output::RunWall>& walls);
  ~WallPass();
  WallPass(const WallPass&) = delete;
  WallPass& operator=(const WallPass&) = delete;
  // pose: W x 12 (R row-major, t) or empty for identity.
  // cull_near: hide each closed wall's faces that face the camera (a cut-away view into the tank).
  void draw_surfaces(const View& view, const std::vector<double>& pose, Eigen::Vector3f color, float alpha, bool cull_near) const;
  // Feature edges (boundary, or faces meeting at more than 30 degrees) in 3D; all segments in 2D.
  void draw_edges(const View& view, const std::vector<double>& pose, Eigen::Vector3f color, float width_px) const;
  bool empty() const { return walls_.empty(); }

 private:
  struct Wall {
    GLuint vao = 0, vertices = 0, triangles = 0, edges = 0;
    int triangle_indices = 0, edge_indices = 0;
    bool is_closed = false;
    bool is_inward = false;  // triangles wound clockwise seen from outside (negative volume)
  };
  Eigen::Matrix4f model(const std::vector<double>& pose, std::size_t w) const;
  std::vector<Wall> walls_;
  Program surface_, line_;
};

// Screen-space liquid surface (van der Laan, Green and Sainz 2009): sphere depths are smoothed
// by a separable bilateral filter whose width follows the particle size on screen, normals are
// rebuilt from the smoothed depth, and the surface is shaded as water: Fresnel reflection of a
// sky gradient, refraction of what lies behind, Beer-Lambert absorption by the summed thickness.
class SurfacePass {
 public:
  SurfacePass(int width, int height);
  ~SurfacePass();
  SurfacePass(const SurfacePass&) = delete;
  SurfacePass& operator=(const SurfacePass&) = delete;
  // Renders depth and thickness of the uploaded spheres, smooths, and composites over the scene
  // (colour and depth textures) into the bound framebuffer, writing the surface's depth.
  // scene_size: the scene's extent (m), which scales absorption so a glass and a tank both read
  // as water.
  void run(const View& view, const SpherePass& spheres, float radius, GLuint scene_color, GLuint scene_depth,
           const Framebuffer& target, float scene_size, bool is_2d);
  // The raw (unsmoothed) sphere depth of the last run, R32F; 0 where no fluid.
  GLuint fluid_depth() const { return fluid_depth_.id; }
  const Framebuffer& fluid_framebuffer() const { return fluid_fbo_; }
  void render_fluid_depth(const View& view, const SpherePass& spheres, float radius);

 private:
  int width_, height_;
  Texture fluid_depth_, fluid_zbuffer_, thickness_, smooth_a_, smooth_b_;
  Framebuffer fluid_fbo_, thickness_fbo_, smooth_a_fbo_, smooth_b_fbo_;
  Program smooth_, composite_;
  GLuint empty_vao_ = 0;
};

}  // namespace slosh::render
