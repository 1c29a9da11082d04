// The renderer against what the camera says: particles cover the pixels they project to and
// nothing else, the colour bar shows a value in its colour, and the same input gives the same bytes.
#include "render/camera.hpp"
#include "render/colormap.hpp"
#include "render/render.hpp"
#include "render/run_fixture.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace slosh;
using namespace slosh::render;

namespace {

// Three 2D particles on a line at pressures 0, 50 and 100 Pa in a 1 x 0.5 m tank.
output::RunFrame three_particles() {
  output::RunFrame f;
  f.particles.time = 0.5;
  const double xs[3] = {0.25, 0.5, 0.75}, ps[3] = {0.0, 50.0, 100.0};
  for (int i = 0; i < 3; ++i) {
    f.particles.position.insert(f.particles.position.end(), {xs[i], 0.25, 0.0});
    f.particles.velocity.insert(f.particles.velocity.end(), {0.0, 0.0, 0.0});
    f.particles.pressure.push_back(ps[i]);
    f.particles.type.push_back(0);
    f.particles.free_surface.push_back(0);
  }
  return f;
}

RunGeometry tank_2d(double l0) {
  RunGeometry g;
  g.dimension = 2;
  g.l0 = l0;
  g.bounds_min = {0.0, 0.0, 0.0};
  g.bounds_max = {1.0, 0.5, 0.0};
  return g;
}

bool is_background(const std::uint8_t* p) { return p[0] == kBackgroundColor[0] && p[1] == kBackgroundColor[1] && p[2] == kBackgroundColor[2]; }

// A 3D box tank with a block of fluid, walls translucent, moved by a pose.
struct Scene3d {
  RunGeometry geometry;
  output::RunFrame frame;
};
Scene3d block_3d() {
  Scene3d s;
  s.geometry.dimension = 3;
  s.geometry.l0 = 0.05;
  s.geometry.walls = {test::box_wall(0, 0, 0, 1.0, 0.4, 0.6)};
  s.geometry.bounds_min = {0, 0, 0};
  s.geometry.bounds_max = {1.0, 0.4, 0.6};
  for (double z = 0.025; z < 0.3; z += 0.05)
    for (double y = 0.025; y < 0.4; y += 0.05)
      for (double x = 0.025; x < 1.0; x += 0.05) {
        s.frame.particles.position.insert(s.frame.particles.position.end(), {x, y, z});
        s.frame.particles.velocity.insert(s.frame.particles.velocity.end(), {x, 0.0, -z});
        s.frame.particles.pressure.push_back(9810.0 * (0.3 - z));
        s.frame.particles.type.push_back(0);
        s.frame.particles.free_surface.push_back(z > 0.25);
      }
  s.frame.particles.time = 0.25;
  const double c = std::cos(0.1), sn = std::sin(0.1);
  s.frame.wall_pose = {c, 0, sn, 0, 1, 0, -sn, 0, c, 0.02, 0, 0};
  return s;
}

}  // namespace

TEST_CASE("A point on the camera axis lands on the image centre, an off-axis one where the pinhole puts it", "[render]") {
  Camera cam;
  cam.position = {0, 0, 5};
  cam.target = {0, 0, 0};
  cam.up = {0, 1, 0};
  cam.fov_deg = 90.0;
  cam.width = 200;
  cam.height = 100;
  cam.near_m = 0.1;
  cam.far_m = 100;
  const auto centre = cam.project({0, 0, 0});
  REQUIRE(centre);
  CHECK(centre->x() == Approx(100.0));
  CHECK(centre->y() == Approx(50.0));
  // Eye space (1, 0.5, -1): x_ndc = (1 / aspect) * 1 / 1 = 0.5, y_ndc = 0.5 -> (150, 25).
  const auto off = cam.project({1.0, 0.5, 4.0});
  REQUIRE(off);
  CHECK(off->x() == Approx(150.0));
  CHECK(off->y() == Approx(25.0));
  CHECK_FALSE(cam.project({0, 0, 6}));  // behind the camera
}

TEST_CASE("A preset frames the bounds: every corner projects inside the image", "[render]") {
  const Scene3d s = block_3d();
  for (const char* preset : {"front", "side", "top", "iso"}) {
    CameraOptions o;
    o.preset = preset;
    const Camera cam = make_camera(o, s.geometry, 320, 180, nullptr);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c(k & 1 ? 1.0 : 0.0, k & 2 ? 0.4 : 0.0, k & 4 ? 0.6 : 0.0);
      const auto p = cam.project(c);
      INFO(preset << " corner " << k);
      REQUIRE(p);
      CHECK(p->x() >= 0.0);
      CHECK(p->x() <= 320.0);
      CHECK(p->y() >= 0.0);
      CHECK(p->y() <= 180.0);
    }
  }
}

TEST_CASE("A camera that cannot be built says which of its vectors is wrong", "[render][bad-input]") {
  const Scene3d s = block_3d();
  CameraOptions o;
  o.up = Vec3{0.0, 0.0, 0.0};
  CHECK_THROWS_WITH(make_camera(o, s.geometry, 320, 180, nullptr), Catch::Contains("camera up is the zero vector"));
  o.preset = "front";  // looks along +y
  o.up = Vec3{0.0, 2.0, 0.0};
  CHECK_THROWS_WITH(make_camera(o, s.geometry, 320, 180, nullptr), Catch::Contains("parallel to the view direction"));
  o.up.reset();
  o.position = Vec3{1.0, 1.0, 1.0};
  o.target = Vec3{1.0, 1.0, 1.0};
  CHECK_THROWS_WITH(make_camera(o, s.geometry, 320, 180, nullptr), Catch::Contains("position and target coincide"));
}

TEST_CASE("Particles cover the pixels they project to, in their field colour, and the background elsewhere is untouched", "[render]") {
  const double l0 = 0.04;
  RenderOptions o;
  o.width = 320;
  o.height = 180;
  o.walls = WallStyle::none;
  o.draw_time = false;
  o.draw_colorbar = false;
  o.range = std::array<double, 2>{0.0, 100.0};
  Renderer renderer(tank_2d(l0), o);
  const output::RunFrame frame = three_particles();
  const Image image = renderer.render(frame);
  const Camera cam = make_camera(o.camera, renderer.geometry(), o.width, o.height, nullptr);
  // The disc radius in pixels: project a point one radius to the side of the centre.
  std::vector<Eigen::Vector2d> centres;
  double radius_px = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d c(frame.particles.position.data() + 3 * i);
    centres.push_back(*cam.project(c));
    radius_px = (*cam.project(c + Eigen::Vector3d(0.5 * l0, 0, 0)) - centres.back()).norm();
  }
  REQUIRE(radius_px > 4.0);
  int covered = 0, background = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const Eigen::Vector2d px(x + 0.5, y + 0.5);
      double nearest = 1e9;
      int which = 0;
      for (int i = 0; i < 3; ++i)
        if ((px - centres[i]).norm() < nearest) nearest = (px - centres[i]).norm(), which = i;
      const std::uint8_t* p = image.pixel(x, y);
      if (nearest < radius_px - 1.0) {
        const Rgb want = viridis(frame.particles.pressure[which] / 100.0);
        INFO("pixel " << x << "," << y << " particle " << which);
        REQUIRE(int(p[0]) == Approx(want[0]).margin(1));
        REQUIRE(int(p[1]) == Approx(want[1]).margin(1));
        REQUIRE(int(p[2]) == Approx(want[2]).margin(1));
        ++covered;
      } else if (nearest > radius_px + 1.0) {
        INFO("pixel " << x << "," << y);
        REQUIRE(is_background(p));
        ++background;
      }
    }
  CHECK(covered > int(3 * 2.5 * (radius_px - 1.0) * (radius_px - 1.0)));  // three discs of area pi (r - 1)^2
  CHECK(background > o.width * o.height / 2);
}

TEST_CASE("The colour bar shows a known value in the colour the particles get for it", "[render]") {
  RenderOptions o;
  o.width = 640;
  o.height = 360;
  o.walls = WallStyle::none;
  o.range = std::array<double, 2>{0.0, 100.0};
  Renderer renderer(tank_2d(0.04), o);
  const Image image = renderer.render(three_particles());
  const ColorbarLayout bar = colorbar_layout(o.width, o.height);
  for (double value : {0.0, 25.0, 50.0, 100.0}) {
    const Rgb want = field_color(Field::pressure, value, {0.0, 100.0});
    const std::uint8_t* p = image.pixel((bar.x0 + bar.x1) / 2, bar.row_of(value / 100.0));
    INFO("value " << value);
    CHECK(int(p[0]) == Approx(want[0]).margin(2));
    CHECK(int(p[1]) == Approx(want[1]).margin(2));
    CHECK(int(p[2]) == Approx(want[2]).margin(2));
  }
  CHECK(field_color(Field::pressure, 25.0, {0.0, 100.0}) == viridis(0.25));
  CHECK(viridis(0.0) == Rgb{68, 1, 84});
  CHECK(viridis(1.0) == Rgb{253, 231, 37});
}

TEST_CASE("The same frame renders to the same bytes twice, in both modes, with moving walls", "[render]") {
  const Scene3d s = block_3d();
  for (Mode mode : {Mode::spheres, Mode::surface}) {
    RenderOptions o;
    o.mode = mode;
    o.width = 320;
    o.height = 180;
    o.field = Field::speed;
    Renderer renderer(s.geometry, o);
    const Image a = renderer.render(s.frame);
    const Image b = renderer.render(s.frame);
    CHECK(a.rgba == b.rgba);
    // The fluid shows: a good share of the pixels differ from the background.
    std::size_t drawn = 0;
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) drawn += !is_background(a.pixel(x, y));
    CHECK(drawn > std::size_t(a.width * a.height / 20));
  }
}

TEST_CASE("The fluid mask is the pixels the spheres cover", "[render]") {
  RenderOptions o;
  o.width = 320;
  o.height = 180;
  Renderer renderer(tank_2d(0.04), o);
  const output::RunFrame frame = three_particles();
  const auto mask = renderer.fluid_mask(frame);
  const Camera cam = make_camera(o.camera, renderer.geometry(), o.width, o.height, nullptr);
  for (int i = 0; i < 3; ++i) {
    const auto c = *cam.project(Eigen::Vector3d(frame.particles.position.data() + 3 * i));
    CHECK(mask[static_cast<std::size_t>(c.y()) * o.width + static_cast<std::size_t>(c.x())] == 1);
  }
  CHECK(mask[0] == 0);
  CHECK(mask[static_cast<std::size_t>(o.height / 2) * o.width + 5] == 0);
}

TEST_CASE("Colour ranges come from the quantiles and survive a fluid at rest", "[render]") {
  std::vector<double> v(1000);
  for (int i = 0; i < 1000; ++i) v[i] = i;
  v[999] = 1e9;  // one spike
  const auto r = quantile_range(v);
  CHECK(r[0] == Approx(5.0).margin(1.0));
  CHECK(r[1] == Approx(994.0).margin(1.0));
  CHECK(quantile_range(std::vector<double>(10, 0.0)) == std::array<double, 2>{0.0, 1.0});
  CHECK_THROWS_WITH(parse_field("bogus", "--field"), Catch::Contains("field 'bogus' is unknown"));
}
