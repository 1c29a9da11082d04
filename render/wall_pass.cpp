// Walls in their pose: flat-shaded triangles (normals from screen-space derivatives, lit from
// both sides), and edges widened to quads in screen space by a geometry shader, so that lines
// have a width in pixels on any GL (core profiles need not draw lines wider than 1 px).
#include "render/passes.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace slosh::render {
namespace {

constexpr const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_model_view;
uniform mat4 u_projection;
out vec3 v_eye;
void main() {
  vec4 e = u_model_view * vec4(a_position, 1.0);
  v_eye = e.xyz;
  gl_Position = u_projection * e;
}
)";

constexpr const char* kSurface = R"(#version 330 core
in vec3 v_eye;
uniform vec3 u_colour;
uniform vec3 u_light;
uniform float u_alpha;
out vec4 o_colour;
void main() {
  vec3 n = normalize(cross(dFdx(v_eye), dFdy(v_eye)));
  float diffuse = abs(dot(n, u_light));
  o_colour = vec4(u_colour * (0.45 + 0.55 * diffuse), u_alpha);
}
)";

constexpr const char* kLineGeometry = R"(#version 330 core
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 u_viewport;
uniform float u_width;
void main() {
  vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;
  // Clip the segment to the half-space in front of the eye before dividing by w.
  const float eps = 1e-5;
  if (a.w < eps && b.w < eps) return;
  if (a.w < eps) a = mix(a, b, (eps - a.w) / (b.w - a.w));
  if (b.w < eps) b = mix(b, a, (eps - b.w) / (a.w - b.w));
  vec2 sa = a.xy / a.w * 0.5 * u_viewport, sb = b.xy / b.w * 0.5 * u_viewport;
  vec2 d = sb - sa;
  d = length(d) > 1e-6 ? normalize(d) : vec2(1.0, 0.0);
  vec2 offset = vec2(-d.y, d.x) * 0.5 * u_width / (0.5 * u_viewport);
  gl_Position = vec4(a.xy + offset * a.w, a.zw); EmitVertex();
  gl_Position = vec4(a.xy - offset * a.w, a.zw); EmitVertex();
  gl_Position = vec4(b.xy + offset * b.w, b.zw); EmitVertex();
  gl_Position = vec4(b.xy - offset * b.w, b.zw); EmitVertex();
  EndPrimitive();
}
)";

constexpr const char* kLineFragment = R"(#version 330 core
uniform vec3 u_colour;
out vec4 o_colour;
void main() {
  // A small bias towards the eye keeps an edge visible on the faces it bounds.
  gl_FragDepth = gl_FragCoord.z - 2e-5;
  o_colour = vec4(u_colour, 1.0);
}
)";

// Feature edges: welded (positions equal to 1e-9 of the extent), boundary or non-manifold
// edges, and edges whose two faces meet at more than 30 degrees.
std::vector<unsigned> feature_edges(const output::RunWall& w) {
  const std::size_t nv = w.vertices.size() / 3;
  double extent = 0.0;
  for (double x : w.vertices) extent = std::max(extent, std::abs(x));
  const double quantum = std::max(extent, 1e-12) * 1e-9;
  std::map<std::array<long long, 3>, unsigned> weld;
  std::vector<unsigned> id(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    std::array<long long, 3> key;
    for (int a = 0; a < 3; ++a) key[a] = std::llround(w.vertices[3 * v + a] / quantum);
    id[v] = weld.emplace(key, static_cast<unsigned>(v)).first->second;
  }
  auto normal = [&](std::size_t f) {
    Eigen::Vector3d p[3];
    for (int k = 0; k < 3; ++k) {
      const int v = w.faces[3 * f + k];
      p[k] = Eigen::Vector3d(w.vertices[3 * v], w.vertices[3 * v + 1], w.vertices[3 * v + 2]);
    }
    const Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
    return n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d(Eigen::Vector3d::Zero());
  };
  std::map<std::pair<unsigned, unsigned>, std::vector<std::size_t>> faces_of;
  const std::size_t nf = w.faces.size() / 3;
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      unsigned a = id[w.faces[3 * f + k]], b = id[w.faces[3 * f + (k + 1) % 3]];
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      faces_of[{a, b}].push_back(f);
    }
  const double cos_feature = std::cos(30.0 * 3.14159265358979323846 / 180.0);
  std::vector<unsigned> edges;
  for (const auto& [edge, faces] : faces_of) {
    bool is_feature = faces.size() != 2;
    if (!is_feature) is_feature = std::abs(normal(faces[0]).dot(normal(faces[1]))) < cos_feature;
    if (is_feature) edges.insert(edges.end(), {edge.first, edge.second});
  }
  return edges;
}

double signed_volume(const output::RunWall& w) {
  double v = 0.0;
  for (std::size_t f = 0; f + 2 < w.faces.size(); f += 3) {
    const double* a = &w.vertices[3 * w.faces[f]];
    const double* b = &w.vertices[3 * w.faces[f + 1]];
    const double* c = &w.vertices[3 * w.faces[f + 2]];
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return v / 6.0;
}

}  // namespace

WallPass::WallPass(const std::vector<output::RunWall>& walls)
    : surface_("wall-surface", kVertex, nullptr, kSurface), line_("wall-edges", kVertex, kLineGeometry, kLineFragment) {
  for (const output::RunWall& w : walls) {
    Wall g;
    g.is_closed = w.is_closed;
    std::vector<float> vertices(w.vertices.begin(), w.vertices.end());
    std::vector<unsigned> triangles, edges;
    if (w.face_size == 3) {
      triangles.assign(w.faces.begin(), w.faces.end());
      edges = feature_edges(w);
      g.is_inward = signed_volume(w) < 0.0;
    } else {
      edges.assign(w.faces.begin(), w.faces.end());
    }
    g.triangle_indices = static_cast<int>(triangles.size());
    g.edge_indices = static_cast<int>(edges.size());
    glGenVertexArrays(1, &g.vao);
    glGenBuffers(1, &g.vertices);
    glGenBuffers(1, &g.triangles);
    glGenBuffers(1, &g.edges);
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.vertices);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)), vertices.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    // Element buffers bind to the vertex array object; fill them while it is bound.
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.triangles);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(triangles.size() * sizeof(unsigned)), triangles.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.edges);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(edges.size() * sizeof(unsigned)), edges.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
    walls_.push_back(g);
  }
}

WallPass::~WallPass() {
  for (Wall& g : walls_) {
    glDeleteBuffers(1, &g.vertices);
    glDeleteBuffers(1, &g.triangles);
    glDeleteBuffers(1, &g.edges);
    glDeleteVertexArrays(1, &g.vao);
  }
}

Eigen::Matrix4f WallPass::model(const std::vector<double>& pose, std::size_t w) const {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  if (pose.size() < 12 * (w + 1)) return m;
  const double* p = &pose[12 * w];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = static_cast<float>(p[3 * r + c]);
    m(r, 3) = static_cast<float>(p[9 + r]);
  }
  return m;
}

void WallPass::draw_surfaces(const View& view, const std::vector<double>& pose, Eigen::Vector3f color, float alpha,
                             bool cull_near) const {
  surface_.use();
  surface_.set("u_projection", view.projection);
  surface_.set("u_colour", color);
  surface_.set("u_light", view.light);
  surface_.set("u_alpha", alpha);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& g = walls_[w];
    if (g.triangle_indices == 0) continue;
    // Outward-wound faces towards the eye are counter-clockwise on screen (GL's front faces).
    if (cull_near && g.is_closed) {
      glEnable(GL_CULL_FACE);
      glCullFace(g.is_inward ? GL_BACK : GL_FRONT);
    }
    surface_.set("u_model_view", Eigen::Matrix4f(view.view * model(pose, w)));
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.triangles);
    glDrawElements(GL_TRIANGLES, g.triangle_indices, GL_UNSIGNED_INT, nullptr);
    glDisable(GL_CULL_FACE);
  }
  glBindVertexArray(0);
}

void WallPass::draw_edges(const View& view, const std::vector<double>& pose, Eigen::Vector3f color, float width_px) const {
  line_.use();
  line_.set("u_projection", view.projection);
  line_.set("u_colour", color);
  line_.set("u_viewport", float(view.width), float(view.height));
  line_.set("u_width", width_px);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& g = walls_[w];
    if (g.edge_indices == 0) continue;
    line_.set("u_model_view", Eigen::Matrix4f(view.view * model(pose, w)));
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.edges);
    glDrawElements(GL_LINES, g.edge_indices, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
}

}  // namespace slosh::render
