// The Renderer: frame data in, image out. Order of passes:
//   spheres: background, opaque walls (near side cut away), shaded spheres, translucent walls or
//            edges; then the colour bar and time stamp on the CPU.
//   surface: background and opaque walls into a scene target; sphere depth and thickness;
//            smoothing; composite over the scene; translucent walls or edges; the time stamp.
#include "render/camera.hpp"
#include "render/colormap.hpp"
#include "render/font.hpp"
#include "render/gl_context.hpp"
#include "render/passes.hpp"
#include "render/render.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace slosh::render {

Image::Image(int w, int h, std::array<std::uint8_t, 4> fill) : width(w), height(h) {
  rgba.resize(static_cast<std::size_t>(w) * h * 4);
  for (std::size_t i = 0; i < rgba.size(); i += 4) std::copy(fill.begin(), fill.end(), rgba.begin() + i);
}

Mode parse_mode(const std::string& name, const std::string& where) {
  if (name == "spheres") return Mode::spheres;
  if (name == "surface") return Mode::surface;
  throw InputError(fmt::format("{}: mode '{}' is unknown (choose spheres or surface)", where, name));
}

Field parse_field(const std::string& name, const std::string& where) {
  if (name == "pressure") return Field::pressure;
  if (name == "speed") return Field::speed;
  if (name == "free_surface") return Field::free_surface;
  if (name == "none") return Field::none;
  throw InputError(fmt::format("{}: field '{}' is unknown (choose pressure, speed, free_surface or none)", where, name));
}

WallStyle parse_walls(const std::string& name, const std::string& where) {
  if (name == "opaque") return WallStyle::opaque;
  if (name == "translucent") return WallStyle::translucent;
  if (name == "edges") return WallStyle::edges;
  if (name == "none") return WallStyle::none;
  throw InputError(fmt::format("{}: walls '{}' is unknown (choose opaque, translucent, edges or none)", where, name));
}

const char* field_title(Field field) {
  switch (field) {
    case Field::pressure: return "pressure [Pa]";
    case Field::speed: return "speed [m/s]";
    case Field::free_surface: return "free surface";
    default: return "";
  }
}

std::vector<double> field_values(Field field, const output::Frame& f) {
  std::vector<double> values;
  const std::size_t n = f.type.size();
  values.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (f.type[i] != 0) continue;
    switch (field) {
      case Field::pressure: values.push_back(f.pressure[i]); break;
      case Field::speed:
        values.push_back(std::sqrt(f.velocity[3 * i] * f.velocity[3 * i] + f.velocity[3 * i + 1] * f.velocity[3 * i + 1] +
                                   f.velocity[3 * i + 2] * f.velocity[3 * i + 2]));
        break;
      case Field::free_surface: values.push_back(f.free_surface[i]); break;
      case Field::none: values.push_back(0.0); break;
    }
  }
  return values;
}

std::array<double, 2> quantile_range(std::vector<double> values) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  if (values.empty()) return {0.0, 1.0};
  auto quantile = [&](double q) {
    const std::size_t k = static_cast<std::size_t>(q * double(values.size() - 1) + 0.5);
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return values[k];
  };
  double lo = quantile(0.005), hi = quantile(0.995);
  if (!(hi > lo)) {
    if (lo == 0.0) return {0.0, 1.0};  // a fluid at rest: speed 0 everywhere
    const double pad = std::abs(lo) * 0.05;
    lo -= pad, hi += pad;
  }
  return {lo, hi};
}

namespace {

constexpr float kRgb = 1.0f / 255.0f;

Eigen::Vector3f rgb(Rgb c) { return Eigen::Vector3f(c[0] * kRgb, c[1] * kRgb, c[2] * kRgb); }

View make_view(const Camera& cam, int dimension) {
  View v;
  v.view = cam.view().cast<float>();
  v.projection = cam.projection().cast<float>();
  v.eye_to_world = v.view.block<3, 3>(0, 0).transpose();
  v.light = Eigen::Vector3f(-0.4f, 0.6f, 0.7f).normalized();
  v.world_up = dimension == 2 ? Eigen::Vector3f::UnitY() : Eigen::Vector3f::UnitZ();
  v.width = cam.width;
  v.height = cam.height;
  v.tan_half_y = static_cast<float>(std::tan(0.5 * cam.fov_deg * 3.14159265358979323846 / 180.0));
  v.tan_half_x = v.tan_half_y * float(cam.width) / float(cam.height);
  v.pixels_per_metre = static_cast<float>(cam.pixels_per_metre_at_unit_depth());
  return v;
}

int overlay_scale(int height) { return std::max(1, height / 360); }

void draw_time(Image& image, double time) {
  const int s = overlay_scale(image.height), m = 4 * s;
  const std::string text = fmt::format("t = {:.3f} s", time);
  fill_rect(image, m, m, m + text_width(text, s) + 2 * s * 2, m + text_height(s) + 2 * s * 2, {255, 255, 255}, 0.8);
  draw_text(image, m + 2 * s, m + 2 * s, text, s, {20, 20, 20});
}

void draw_colorbar(Image& image, Field field, const std::array<double, 2>& range) {
  const ColorbarLayout b = colorbar_layout(image.width, image.height);
  const int s = overlay_scale(image.height), gap = 3 * s;
  const std::string hi = field == Field::free_surface ? "surface" : fmt::format("{:.4g}", range[1]);
  const std::string lo = field == Field::free_surface ? "interior" : fmt::format("{:.4g}", range[0]);
  const std::string title = field_title(field);
  const int label_w = std::max(text_width(hi, s), text_width(lo, s));
  const int th = text_height(s);
  const int left = std::min(b.x0 - gap - label_w, b.x1 - text_width(title, s)) - gap;
  fill_rect(image, left, b.y0 - th - 3 * gap, b.x1 + gap, b.y1 + th / 2 + gap, {255, 255, 255}, 0.75);
  for (int y = b.y0; y < b.y1; ++y) {
    const double f = b.fraction_at(y);
    const Rgb c = field == Field::free_surface ? (f >= 0.5 ? kSurfaceColor : kInteriorColor) : viridis(f);
    fill_rect(image, b.x0, y, b.x1, y + 1, c);
  }
  draw_text(image, b.x1 - text_width(title, s), b.y0 - th - 2 * gap, title, s, {20, 20, 20});
  draw_text(image, b.x0 - gap - text_width(hi, s), b.y0 - th / 2, hi, s, {20, 20, 20});
  draw_text(image, b.x0 - gap - text_width(lo, s), b.y1 - 1 - th / 2, lo, s, {20, 20, 20});
}

}  // namespace

struct Renderer::Impl {
  RunGeometry geometry;
  RenderOptions options;
  GlContext context;
  Texture scene_colour, scene_depth, final_colour, final_depth;
  Framebuffer scene_fbo, final_fbo;
  SpherePass spheres;
  WallPass walls;
  SurfacePass surface;
  float radius = 0.0f;
  float scene_size = 1.0f;

  Impl(RunGeometry g, RenderOptions o)
      : geometry(std::move(g)),
        options(std::move(o)),
        context(),
        scene_colour(options.width, options.height, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE),
        scene_depth(options.width, options.height, GL_DEPTH_COMPONENT24, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT),
        final_colour(options.width, options.height, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE),
        final_depth(options.width, options.height, GL_DEPTH_COMPONENT24, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT),
        scene_fbo(options.width, options.height, scene_colour.id, scene_depth.id, "scene"),
        final_fbo(options.width, options.height, final_colour.id, final_depth.id, "final"),
        spheres(),
        walls(geometry.walls),
        surface(options.width, options.height) {
    radius = static_cast<float>(0.5 * geometry.l0);
    double size = 0.0;
    for (int a = 0; a < 3; ++a) size = std::max(size, geometry.bounds_max[a] - geometry.bounds_min[a]);
    scene_size = static_cast<float>(std::max(size, 1e-6));
    check_gl("renderer setup");
  }

  Camera camera(const output::RunFrame& frame) const {
    const double* pose = options.camera.ride_with_tank && frame.wall_pose.size() >= 12 ? frame.wall_pose.data() : nullptr;
    return make_camera(options.camera, geometry, options.width, options.height, pose);
  }

  // Uploads the fluid particles with their field colours.
  void upload(const output::Frame& f, const std::array<double, 2>& range) {
    std::vector<float> centres, colours;
    const std::size_t n = f.type.size();
    centres.reserve(3 * n);
    colours.reserve(3 * n);
    const std::vector<double> values = field_values(options.field, f);
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (f.type[i] != 0) continue;
      for (int a = 0; a < 3; ++a) centres.push_back(static_cast<float>(f.position[3 * i + a]));
      const Rgb c = field_color(options.field, values[k++], range);
      for (int a = 0; a < 3; ++a) colours.push_back(c[a] * kRgb);
    }
    spheres.upload(centres, colours);
  }

  void clear(const Framebuffer& fbo) {
    fbo.bind();
    const Eigen::Vector3f bg = rgb(kBackgroundColor);
    glClearColor(bg.x(), bg.y(), bg.z(), 1.0f);
    glClearDepth(1.0);
    glDepthMask(GL_TRUE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_BLEND);
  }

  void opaque_walls(const View& view, const std::vector<double>& pose) {
    if (geometry.dimension == 3 && options.walls == WallStyle::opaque)
      walls.draw_surfaces(view, pose, Eigen::Vector3f(0.70f, 0.72f, 0.76f), 1.0f, true);
  }

  // Translucent walls and edges go over everything opaque, tested against its depth.
  void overlay_walls(const View& view, const std::vector<double>& pose) {
    const float line = 1.5f * float(overlay_scale(options.height));
    if (geometry.dimension == 2) {
      if (options.walls == WallStyle::none) return;
      glDisable(GL_DEPTH_TEST);
      walls.draw_edges(view, pose, Eigen::Vector3f(0.15f, 0.16f, 0.18f), 2.0f * line);
      glEnable(GL_DEPTH_TEST);
      return;
    }
    if (options.walls == WallStyle::translucent) {
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
      walls.draw_surfaces(view, pose, Eigen::Vector3f(0.78f, 0.84f, 0.92f), 0.18f, false);
      glDepthMask(GL_TRUE);
      glDisable(GL_BLEND);
    }
    if (options.walls == WallStyle::translucent || options.walls == WallStyle::edges)
      walls.draw_edges(view, pose, Eigen::Vector3f(0.25f, 0.28f, 0.32f), line);
  }

  Image read_back() {
    Image image(options.width, options.height);
    std::vector<std::uint8_t> rows(image.rgba.size());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, final_fbo.id);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, options.width, options.height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    // GL's row 0 is the bottom one.
    const std::size_t stride = static_cast<std::size_t>(options.width) * 4;
    for (int y = 0; y < options.height; ++y)
      std::copy_n(rows.data() + stride * (options.height - 1 - y), stride, image.rgba.data() + stride * y);
    for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
    return image;
  }
};

Renderer::Renderer(RunGeometry geometry, RenderOptions options) {
  if (!(geometry.l0 > 0.0)) throw InputError(fmt::format("particle spacing l0 = {}: must be positive to size the particles", geometry.l0));
  if (options.width < 1 || options.height < 1 || options.width > 8192 || options.height > 8192)
    throw InputError(fmt::format("image size {} x {}: each side must lie in 1..8192 px", options.width, options.height));
  impl_ = std::make_unique<Impl>(std::move(geometry), std::move(options));
}

Renderer::~Renderer() = default;

const RenderOptions& Renderer::options() const { return impl_->options; }
const RunGeometry& Renderer::geometry() const { return impl_->geometry; }
std::string Renderer::gl_description() const { return impl_->context.description(); }

Image Renderer::render(const output::RunFrame& frame) {
  Impl& r = *impl_;
  r.context.make_current();
  const std::array<double, 2> range = r.options.range ? *r.options.range : quantile_range(field_values(r.options.field, frame.particles));
  const Camera cam = r.camera(frame);
  const View view = make_view(cam, r.geometry.dimension);
  r.upload(frame.particles, range);
  const bool is_flat = r.geometry.dimension == 2;
  if (r.options.mode == Mode::spheres) {
    r.clear(r.final_fbo);
    r.opaque_walls(view, frame.wall_pose);
    r.spheres.draw_shaded(view, r.radius, is_flat);
    r.overlay_walls(view, frame.wall_pose);
  } else {
    r.clear(r.scene_fbo);
    r.opaque_walls(view, frame.wall_pose);
    // In 2D the discs are drawn 1.6 times wider so that neighbours (l0 apart) overlap into one sheet.
    const float radius = is_flat ? 1.6f * r.radius : r.radius;
    r.surface.run(view, r.spheres, radius, r.scene_colour.id, r.scene_depth.id, r.final_fbo, r.scene_size, is_flat);
    r.final_fbo.bind();
    r.overlay_walls(view, frame.wall_pose);
  }
  check_gl("render");
  Image image = r.read_back();
  if (r.options.draw_time) draw_time(image, frame.particles.time);
  if (r.options.draw_colorbar && r.options.mode == Mode::spheres && r.options.field != Field::none)
    draw_colorbar(image, r.options.field, range);
  return image;
}

std::vector<std::uint8_t> Renderer::fluid_mask(const output::RunFrame& frame) {
  Impl& r = *impl_;
  r.context.make_current();
  const View view = make_view(r.camera(frame), r.geometry.dimension);
  r.upload(frame.particles, {0.0, 1.0});
  r.surface.render_fluid_depth(view, r.spheres, r.radius);
  const int w = r.options.width, h = r.options.height;
  std::vector<float> depth(static_cast<std::size_t>(w) * h);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, r.surface.fluid_framebuffer().id);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, depth.data());
  check_gl("fluid mask");
  std::vector<std::uint8_t> mask(depth.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) mask[static_cast<std::size_t>(y) * w + x] = depth[static_cast<std::size_t>(h - 1 - y) * w + x] > 0.0f;
  return mask;
}

}  // namespace slosh::render
