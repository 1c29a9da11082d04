#include "render/mesh_preview.hpp"

#include "render/camera.hpp"
#include "render/font.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace slosh::render {
namespace {

constexpr int kLineHalfWidth = 1;    // px: lines 3 px wide stay visible over the shading
constexpr int kMarkerHalfWidth = 4;  // px: 9 px squares for triangles too thin to see
constexpr int kKeyScale = 2;         // font scale of the key

void stamp(Image& image, int x, int y, int half, Rgb color) {
  for (int j = y - half; j <= y + half; ++j)
    for (int i = x - half; i <= x + half; ++i) {
      if (i < 0 || j < 0 || i >= image.width || j >= image.height) continue;
      std::uint8_t* p = image.pixel(i, j);
      p[0] = color[0], p[1] = color[1], p[2] = color[2], p[3] = 255;
    }
}

// Steps one pixel at a time along the longer axis (a DDA line).
void draw_line(Image& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb color) {
  const double steps = std::max(1.0, std::ceil((b - a).cwiseAbs().maxCoeff()));
  for (int k = 0; k <= static_cast<int>(steps); ++k) {
    const Eigen::Vector2d p = a + (b - a) * (k / steps);
    stamp(image, static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())), kLineHalfWidth, color);
  }
}

}  // namespace

Image render_mesh_preview(const output::RunWall& mesh, const std::vector<PreviewLayer>& layers, int width, int height) {
  RunGeometry geometry;
  geometry.dimension = 3;
  geometry.walls = {mesh};
  geometry.bounds_min = {1e300, 1e300, 1e300};
  geometry.bounds_max = {-1e300, -1e300, -1e300};
  for (std::size_t v = 0; v + 2 < mesh.vertices.size(); v += 3)
    for (int a = 0; a < 3; ++a) {
      geometry.bounds_min[a] = std::min(geometry.bounds_min[a], mesh.vertices[v + a]);
      geometry.bounds_max[a] = std::max(geometry.bounds_max[a], mesh.vertices[v + a]);
    }
  // The renderer sizes particles by l0; there are none, so any positive length will do.
  geometry.l0 = 1e-3 * std::max(1e-9, std::hypot(geometry.bounds_max[0] - geometry.bounds_min[0], geometry.bounds_max[1] - geometry.bounds_min[1],
                                                 geometry.bounds_max[2] - geometry.bounds_min[2]));
  RenderOptions options;
  options.field = Field::none;
  options.walls = WallStyle::opaque;
  options.width = width;
  options.height = height;
  options.draw_time = false;
  options.draw_colorbar = false;
  Renderer renderer(geometry, options);
  Image image = renderer.render(output::RunFrame{});
  const Camera camera = make_camera(options.camera, geometry, width, height, nullptr);

  for (const PreviewLayer& layer : layers) {
    for (std::size_t s = 0; s + 5 < layer.segments.size(); s += 6) {
      const auto a = camera.project(Eigen::Vector3d(layer.segments[s], layer.segments[s + 1], layer.segments[s + 2]));
      const auto b = camera.project(Eigen::Vector3d(layer.segments[s + 3], layer.segments[s + 4], layer.segments[s + 5]));
      if (a && b) draw_line(image, *a, *b, layer.color);
    }
    for (std::size_t p = 0; p + 2 < layer.points.size(); p += 3)
      if (const auto x = camera.project(Eigen::Vector3d(layer.points[p], layer.points[p + 1], layer.points[p + 2])))
        stamp(image, static_cast<int>(std::floor(x->x())), static_cast<int>(std::floor(x->y())), kMarkerHalfWidth, layer.color);
  }

  // The key: one swatch and label per layer present, or a line saying there is nothing to mark.
  const int line = text_height(kKeyScale) + 6;
  int y = 8;
  bool any = false;
  for (const PreviewLayer& layer : layers) {
    const std::size_t count = layer.segments.size() / 6 + layer.points.size() / 3;
    if (count == 0) continue;
    any = true;
    const std::string text = fmt::format("{} {}", layer.label, count);
    fill_rect(image, 4, y - 2, 4 + line + text_width(text, kKeyScale) + 12, y + line - 2, {255, 255, 255}, 0.8);
    fill_rect(image, 8, y, 8 + line - 6, y + line - 6, layer.color);
    draw_text(image, 8 + line, y + 1, text, kKeyScale, {20, 20, 20});
    y += line;
  }
  if (!any) {
    const std::string text = "no problem edges";
    fill_rect(image, 4, y - 2, 12 + text_width(text, kKeyScale), y + line - 2, {255, 255, 255}, 0.8);
    draw_text(image, 8, y + 1, text, kKeyScale, {20, 20, 20});
  }
  return image;
}

}  // namespace slosh::render
