// Sphere impostors: each particle is a quad facing the eye, as wide as the sphere's silhouette
// cone at the centre's distance (r d / sqrt(d^2 - r^2)); the fragment shader intersects the eye
// ray with the sphere, discards misses and writes the hit's depth, so spheres cut each other and
// the walls exactly.
#include "render/passes.hpp"

#include <string>

namespace slosh::render {
namespace {

constexpr const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 a_centre;
layout(location = 1) in vec3 a_colour;
uniform mat4 u_view;
uniform mat4 u_projection;
uniform float u_radius;
out vec3 v_centre;
out vec3 v_point;
flat out vec3 v_colour;
void main() {
  vec3 c = (u_view * vec4(a_centre, 1.0)).xyz;
  float d2 = dot(c, c);
  float r2 = u_radius * u_radius;
  v_centre = c;
  v_colour = a_colour;
  v_point = c;
  // A sphere around or behind the eye is not drawn (clipped away).
  if (d2 <= 1.0001 * r2 || c.z > -u_radius) { gl_Position = vec4(0.0, 0.0, 2.0, 1.0); return; }
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  vec3 w = c / sqrt(d2);
  vec3 helper = abs(w.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 u = normalize(cross(helper, w));
  vec3 v = cross(w, u);
  float half_width = u_radius * sqrt(d2 / (d2 - r2));
  vec3 p = c + (corner.x * u + corner.y * v) * half_width;
  v_point = p;
  gl_Position = u_projection * vec4(p, 1.0);
}
)";

// Shared by the three fragment shaders: the eye ray through this fragment against the sphere.
constexpr const char* kHit = R"(#version 330 core
in vec3 v_centre;
in vec3 v_point;
flat in vec3 v_colour;
uniform mat4 u_projection;
uniform float u_radius;
bool hit(out vec3 p, out vec3 n, out float chord) {
  vec3 d = normalize(v_point);
  float b = dot(d, v_centre);
  float h = b * b - (dot(v_centre, v_centre) - u_radius * u_radius);
  if (h < 0.0) return false;
  float s = sqrt(h);
  p = (b - s) * d;
  n = (p - v_centre) / u_radius;
  chord = 2.0 * s;
  return true;
}
float window_depth(vec3 p) {
  vec4 clip = u_projection * vec4(p, 1.0);
  return 0.5 * clip.z / clip.w + 0.5;
}
)";

constexpr const char* kShaded = R"(
uniform int u_flat;
uniform vec3 u_light;
out vec4 o_colour;
void main() {
  vec3 p, n;
  float chord;
  if (!hit(p, n, chord)) discard;
  gl_FragDepth = window_depth(p);
  if (u_flat == 1) { o_colour = vec4(v_colour, 1.0); return; }
  float diffuse = max(dot(n, u_light), 0.0);
  vec3 h = normalize(u_light - normalize(p));
  float specular = pow(max(dot(n, h), 0.0), 48.0);
  o_colour = vec4(v_colour * (0.3 + 0.7 * diffuse) + vec3(0.25 * specular), 1.0);
}
)";

constexpr const char* kDepth = R"(
out float o_depth;
void main() {
  vec3 p, n;
  float chord;
  if (!hit(p, n, chord)) discard;
  gl_FragDepth = window_depth(p);
  o_depth = -p.z;
}
)";

constexpr const char* kThickness = R"(
out float o_thickness;
void main() {
  vec3 p, n;
  float chord;
  if (!hit(p, n, chord)) discard;
  o_thickness = chord;
}
)";

std::string with_hit(const char* body) { return std::string(kHit) + body; }

}  // namespace

SpherePass::SpherePass()
    : shaded_("sphere-shaded", kVertex, nullptr, with_hit(kShaded).c_str()),
      depth_("sphere-depth", kVertex, nullptr, with_hit(kDepth).c_str()),
      thickness_("sphere-thickness", kVertex, nullptr, with_hit(kThickness).c_str()) {
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &centres_);
  glGenBuffers(1, &colours_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, centres_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribDivisor(0, 1);
  glBindBuffer(GL_ARRAY_BUFFER, colours_);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribDivisor(1, 1);
  glBindVertexArray(0);
}

SpherePass::~SpherePass() {
  glDeleteBuffers(1, &centres_);
  glDeleteBuffers(1, &colours_);
  glDeleteVertexArrays(1, &vao_);
}

void SpherePass::upload(const std::vector<float>& centres, const std::vector<float>& colours) {
  count_ = static_cast<int>(centres.size() / 3);
  glBindBuffer(GL_ARRAY_BUFFER, centres_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(centres.size() * sizeof(float)), centres.data(), GL_STREAM_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, colours_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(colours.size() * sizeof(float)), colours.data(), GL_STREAM_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void SpherePass::draw(const Program& program, const View& view, float radius) const {
  if (count_ == 0) return;
  program.use();
  program.set("u_view", view.view);
  program.set("u_projection", view.projection);
  program.set("u_radius", radius);
  glBindVertexArray(vao_);
  glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, count_);
  glBindVertexArray(0);
}

void SpherePass::draw_shaded(const View& view, float radius, bool is_flat) const {
  shaded_.use();
  shaded_.set("u_flat", is_flat ? 1 : 0);
  shaded_.set("u_light", view.light);
  draw(shaded_, view, radius);
}

void SpherePass::draw_depth(const View& view, float radius) const { draw(depth_, view, radius); }

void SpherePass::draw_thickness(const View& view, float radius) const { draw(thickness_, view, radius); }

}  // namespace slosh::render
