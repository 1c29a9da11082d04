// The liquid surface in screen space (van der Laan, Green and Sainz, "Screen space fluid
// rendering with curvature flow", I3D 2009; here with the bilateral smoothing of their section 4
// instead of curvature flow, which needs far more iterations on a software rasteriser).
#include "render/passes.hpp"

#include <algorithm>

namespace slosh::render {
namespace {

constexpr const char* kFullscreen = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

// One direction of a separable bilateral filter on eye depth. The spatial half-width is three
// particle radii on screen at the pixel's depth (capped), the range term keeps depth jumps of
// more than a few radii (one sheet in front of another) apart; empty pixels stay empty. With
// u_range_weight = 0 it is a plain Gaussian (used on the thickness).
constexpr const char* kSmooth = R"(#version 330 core
uniform sampler2D u_depth;
uniform sampler2D u_eye_depth;  // for the filter width when smoothing the thickness
uniform ivec2 u_step;
uniform float u_radius;
uniform float u_pixels_per_metre;
uniform int u_max_half_width;
uniform float u_range_weight;
out float o_depth;
void main() {
  ivec2 size = textureSize(u_depth, 0);
  ivec2 px = ivec2(gl_FragCoord.xy);
  float z = texelFetch(u_depth, px, 0).r;
  if (z <= 0.0) { o_depth = 0.0; return; }
  if (u_range_weight == 0.0) z = texelFetch(u_eye_depth, px, 0).r;
  float half_width = 3.0 * u_radius * u_pixels_per_metre / max(z, 1e-6);
  int taps = int(clamp(half_width, 1.0, float(u_max_half_width)));
  float inv_spatial = 1.0 / max(0.5 * float(taps), 0.5);
  float inv_range = u_range_weight / (2.0 * u_radius);
  float sum = 0.0, weights = 0.0;
  for (int i = -taps; i <= taps; ++i) {
    ivec2 q = clamp(px + i * u_step, ivec2(0), size - 1);
    float zq = texelFetch(u_depth, q, 0).r;
    if (zq <= 0.0) continue;
    float s = float(i) * inv_spatial, r = (zq - z) * inv_range;
    float w = exp(-0.5 * s * s - r * r);
    sum += w * zq;
    weights += w;
  }
  o_depth = sum / weights;
}
)";

constexpr const char* kComposite = R"(#version 330 core
uniform sampler2D u_scene_colour;
uniform sampler2D u_scene_depth;
uniform sampler2D u_depth;
uniform sampler2D u_thickness;
uniform mat4 u_projection;
uniform mat3 u_eye_to_world;
uniform vec2 u_tan_half;
uniform vec3 u_light;
uniform vec3 u_world_up;
uniform vec3 u_absorption;     // 1/m
uniform float u_refraction;    // px of shift per metre of thickness
uniform float u_thickness_scale;
out vec4 o_colour;
ivec2 size;
vec3 eye_position(ivec2 px, float z) {
  vec2 ndc = (vec2(px) + 0.5) / vec2(size) * 2.0 - 1.0;
  return vec3(ndc * u_tan_half * z, -z);
}
// The eye-space step to a neighbour along d, from the side with the smaller depth jump, so
// that normals at a silhouette do not fold over it.
vec3 derivative(ivec2 px, ivec2 d, vec3 p) {
  ivec2 a = clamp(px + d, ivec2(0), size - 1), b = clamp(px - d, ivec2(0), size - 1);
  float za = texelFetch(u_depth, a, 0).r, zb = texelFetch(u_depth, b, 0).r;
  vec3 forward = za > 0.0 ? eye_position(a, za) - p : vec3(0.0);
  vec3 backward = zb > 0.0 ? p - eye_position(b, zb) : vec3(0.0);
  if (za <= 0.0) return backward;
  if (zb <= 0.0) return forward;
  return abs(forward.z) < abs(backward.z) ? forward : backward;
}
void main() {
  size = textureSize(u_depth, 0);
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 scene = texelFetch(u_scene_colour, px, 0);
  float scene_depth = texelFetch(u_scene_depth, px, 0).r;
  float z = texelFetch(u_depth, px, 0).r;
  vec3 p = eye_position(px, max(z, 1e-6));
  vec4 clip = u_projection * vec4(p, 1.0);
  float depth = 0.5 * clip.z / clip.w + 0.5;
  if (z <= 0.0 || depth >= scene_depth) {
    o_colour = scene;
    gl_FragDepth = scene_depth;
    return;
  }
  vec3 n = cross(derivative(px, ivec2(1, 0), p), derivative(px, ivec2(0, 1), p));
  n = length(n) > 1e-12 ? normalize(n) : vec3(0.0, 0.0, 1.0);
  if (n.z < 0.0) n = -n;
  vec3 v = -normalize(p);
  float thickness = u_thickness_scale * texelFetch(u_thickness, px, 0).r;
  // What lies behind, shifted by the surface's slope, attenuated through the liquid.
  ivec2 shifted = clamp(px + ivec2(n.xy * min(thickness * u_refraction, 40.0)), ivec2(0), size - 1);
  vec3 behind = texelFetch(u_scene_colour, shifted, 0).rgb;
  vec3 transmitted = exp(-u_absorption * thickness);
  // Light scattered inside the liquid, lit from the light's side, so the faces read apart.
  vec3 deep = vec3(0.03, 0.22, 0.40) * (0.55 + 0.45 * max(dot(n, u_light), 0.0));
  vec3 water = behind * transmitted + deep * (1.0 - transmitted);
  // Schlick's Fresnel term (water, F0 = 0.02) on a sky gradient, and a sun highlight.
  float fresnel = 0.02 + 0.98 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
  vec3 r = u_eye_to_world * reflect(-v, n);
  vec3 sky = mix(vec3(0.82, 0.87, 0.92), vec3(0.32, 0.52, 0.82), clamp(0.5 + 0.5 * dot(r, u_world_up), 0.0, 1.0));
  float highlight = pow(max(dot(n, normalize(u_light + v)), 0.0), 150.0);
  o_colour = vec4(mix(water, sky, fresnel) + vec3(0.7 * highlight), 1.0);
  gl_FragDepth = depth;
}
)";

}  // namespace

SurfacePass::SurfacePass(int width, int height)
    : width_(width),
      height_(height),
      fluid_depth_(width, height, GL_R32F, GL_RED, GL_FLOAT),
      fluid_zbuffer_(width, height, GL_DEPTH_COMPONENT24, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT),
      thickness_(width, height, GL_R32F, GL_RED, GL_FLOAT),
      smooth_a_(width, height, GL_R32F, GL_RED, GL_FLOAT),
      smooth_b_(width, height, GL_R32F, GL_RED, GL_FLOAT),
      fluid_fbo_(width, height, fluid_depth_.id, fluid_zbuffer_.id, "fluid depth"),
      thickness_fbo_(width, height, thickness_.id, 0, "fluid thickness"),
      smooth_a_fbo_(width, height, smooth_a_.id, 0, "smoothing A"),
      smooth_b_fbo_(width, height, smooth_b_.id, 0, "smoothing B"),
      smooth_("surface-smooth", kFullscreen, nullptr, kSmooth),
      composite_("surface-composite", kFullscreen, nullptr, kComposite) {
  glGenVertexArrays(1, &empty_vao_);
}

SurfacePass::~SurfacePass() { glDeleteVertexArrays(1, &empty_vao_); }

void SurfacePass::render_fluid_depth(const View& view, const SpherePass& spheres, float radius) {
  fluid_fbo_.bind();
  glClearColor(0, 0, 0, 0);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  spheres.draw_depth(view, radius);
}

void SurfacePass::run(const View& view, const SpherePass& spheres, float radius, GLuint scene_color, GLuint scene_depth,
                      const Framebuffer& target, float scene_size, bool is_2d) {
  render_fluid_depth(view, spheres, radius);

  // Thickness: every sphere's chord along the eye ray, summed.
  thickness_fbo_.bind();
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_DEPTH_TEST);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE);
  spheres.draw_thickness(view, radius);
  glDisable(GL_BLEND);

  // Smoothing: depth x then y, twice; the thickness once, without the range term.
  smooth_.use();
  smooth_.set("u_depth", 0);
  smooth_.set("u_eye_depth", 1);
  smooth_.set("u_radius", radius);
  smooth_.set("u_pixels_per_metre", view.pixels_per_metre);
  smooth_.set("u_max_half_width", 16);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, fluid_depth_.id);
  glActiveTexture(GL_TEXTURE0);
  glBindVertexArray(empty_vao_);
  auto filter = [&](GLuint from, const Framebuffer& to, int dx, int dy) {
    to.bind();
    glUniform2i(smooth_.location("u_step"), dx, dy);
    glBindTexture(GL_TEXTURE_2D, from);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  };
  smooth_.set("u_range_weight", 0.0f);
  filter(thickness_.id, smooth_a_fbo_, 1, 0);
  filter(smooth_a_.id, thickness_fbo_, 0, 1);
  smooth_.set("u_range_weight", 1.0f);
  filter(fluid_depth_.id, smooth_a_fbo_, 1, 0);
  filter(smooth_a_.id, smooth_b_fbo_, 0, 1);
  filter(smooth_b_.id, smooth_a_fbo_, 1, 0);
  filter(smooth_a_.id, smooth_b_fbo_, 0, 1);
  const GLuint source = smooth_b_.id;
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, 0);
  glActiveTexture(GL_TEXTURE0);

  // Composite over the scene into the target, writing the surface's depth.
  target.bind();
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDepthMask(GL_TRUE);
  composite_.use();
  composite_.set("u_scene_colour", 0);
  composite_.set("u_scene_depth", 1);
  composite_.set("u_depth", 2);
  composite_.set("u_thickness", 3);
  composite_.set("u_projection", view.projection);
  composite_.set("u_eye_to_world", view.eye_to_world);
  composite_.set("u_tan_half", view.tan_half_x, view.tan_half_y);
  composite_.set("u_light", view.light);
  composite_.set("u_world_up", view.world_up);
  // Absorption per metre scaled to the scene: a third of its size through the liquid passes
  // about 3 % of the red, a quarter of the green and two fifths of the blue.
  const float s = 1.0f / std::max(scene_size, 1e-6f);
  composite_.set("u_absorption", Eigen::Vector3f(10.0f * s, 4.0f * s, 2.5f * s));
  // Refraction shifts what lies behind by up to 3 % of the image height per scene size of liquid.
  composite_.set("u_refraction", 0.03f * float(height_) * s);
  // A 2D run's discs are one particle thick; its liquid is shown as a slab of a third of the
  // scene's size, as if the tank had that depth.
  composite_.set("u_thickness_scale", is_2d ? 0.33f * scene_size / (2.0f * radius) : 1.0f);
  const GLuint textures[4] = {scene_color, scene_depth, source, thickness_.id};
  for (int t = 0; t < 4; ++t) {
    glActiveTexture(GL_TEXTURE0 + t);
    glBindTexture(GL_TEXTURE_2D, textures[t]);
  }
  glDrawArrays(GL_TRIANGLES, 0, 3);
  for (int t = 3; t >= 0; --t) {
    glActiveTexture(GL_TEXTURE0 + t);
    glBindTexture(GL_TEXTURE_2D, 0);
  }
  glBindVertexArray(0);
  glDepthFunc(GL_LESS);
}

}  // namespace slosh::render
