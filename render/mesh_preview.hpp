#pragma once
// A still of one mesh for slosh check-mesh --preview: the mesh shaded by the wall pass from the
// isometric preset, then marked layers (problem edges as 3-pixel lines, problem triangles as
// squares) drawn over it without depth test, so that a hole at the back still shows, and a key
// naming each layer present with its count.
#include "render/colormap.hpp"
#include "render/render.hpp"

#include <string>
#include <vector>

namespace slosh::render {

struct PreviewLayer {
  std::string label;             // in the key, followed by the count
  Rgb color;
  std::vector<double> segments;  // m, S x 6: the two end points of each marked edge
  std::vector<double> points;    // m, P x 3: a square marker at each (a degenerate triangle)
};

// InputError when no headless GL context can be created.
Image render_mesh_preview(const output::RunWall& mesh, const std::vector<PreviewLayer>& layers, int width, int height);

}  // namespace slosh::render
