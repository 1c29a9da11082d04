// The read side of the run folder: walls, poses, dimension and l0 when stored; particles only
// for older runs; clear errors for damaged files.
#include "render/commands.hpp"
#include "render/run_fixture.hpp"
#include "scene/scene.hpp"
#include "support.hpp"

#include "core/error.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

using namespace slosh;

namespace {
output::Frame small_frame(double t, int n) {
  output::Frame f;
  f.time = t;
  for (int i = 0; i < n; ++i) {
    f.position.insert(f.position.end(), {0.1 * i, 0.2, 0.3});
    f.velocity.insert(f.velocity.end(), {1.0, 0.0, 0.0});
    f.pressure.push_back(10.0 * i);
    f.type.push_back(0);
    f.free_surface.push_back(i == 0);
  }
  return f;
}
}  // namespace

TEST_CASE("A run folder gives back its walls, poses, dimension and l0", "[render]") {
  test::SyntheticRun run;
  run.frames = {small_frame(0.0, 4), small_frame(0.1, 4)};
  run.walls = {test::box_wall(0, 0, 0, 1, 1, 1)};
  run.wall_poses = {{1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5, 0, 0}};
  const std::string dir = test::write_run(test::temp_dir() + "/run-walls", run);
  const output::RunReader reader(dir + "/frames.h5");
  CHECK(reader.dimension() == 3);
  CHECK(reader.l0() == 0.02);
  REQUIRE(reader.walls().size() == 1);
  CHECK(reader.walls()[0].name == "tank");
  CHECK(reader.walls()[0].is_closed);
  CHECK(reader.walls()[0].faces.size() == 36);
  CHECK(reader.walls()[0].face_size == 3);
  REQUIRE(reader.frame_count() == 2);
  CHECK(reader.times()[1] == 0.1);
  const output::RunFrame f = reader.read_frame(1);
  CHECK(f.particles.pressure == std::vector<double>{0, 10, 20, 30});
  REQUIRE(f.wall_pose.size() == 12);
  CHECK(f.wall_pose[9] == 0.5);
}

TEST_CASE("A run from before walls were stored reads as particles only", "[render]") {
  test::SyntheticRun run;
  run.frames = {small_frame(0.0, 3)};
  run.write_attributes = false;
  const std::string dir = test::write_run(test::temp_dir() + "/run-old", run);
  const output::RunReader reader(dir + "/frames.h5");
  CHECK(reader.walls().empty());
  CHECK(reader.dimension() == 0);
  CHECK(reader.l0() == 0.0);
  CHECK(reader.read_frame(0).wall_pose.empty());
  const render::SceneRender scene = render::read_scene_render(dir + "/scene.toml");
  CHECK(scene.l0 == 0.02);
  CHECK(scene.dimension == 3);
}

TEST_CASE("A missing, truncated or incomplete frames.h5 is an input error naming the file", "[render]") {
  CHECK_THROWS_WITH(output::RunReader(test::temp_dir() + "/nowhere/frames.h5"), Catch::Contains("nowhere/frames.h5") && Catch::Contains("not found"));
  test::SyntheticRun run;
  run.frames = {small_frame(0.0, 50), small_frame(0.1, 50)};
  const std::string dir = test::write_run(test::temp_dir() + "/run-cut", run);
  const std::string h5 = dir + "/frames.h5";
  std::filesystem::resize_file(h5, std::filesystem::file_size(h5) / 2);
  CHECK_THROWS_WITH(output::RunReader(h5), Catch::Contains("frames.h5") && Catch::Contains("truncated"));
}

TEST_CASE("The scene's [render] table is read strictly and the command line wins", "[render]") {
  const std::string path = test::write_temp("render-scene.toml", R"(dimension = 3
[simulation]
l0 = 0.01
[render]
mode = "surface"
field = "speed"
range = [0.0, 2.0]
walls = "edges"
width = 640
height = 480
[render.camera]
preset = "side"
position = [1.0, 2.0, 3.0]
fov_deg = 30.0
ride_with = "tank"
)");
  const render::SceneRender scene = render::read_scene_render(path);
  render::RenderSettings cli;
  cli.field = "pressure";
  cli.width = 800;
  const render::RenderOptions o = render::resolve(scene.settings, cli);
  CHECK(o.mode == render::Mode::surface);
  CHECK(o.field == render::Field::pressure);
  CHECK(o.walls == render::WallStyle::edges);
  CHECK(o.width == 800);
  CHECK(o.height == 480);
  CHECK(o.camera.preset == "side");
  CHECK(o.camera.position == render::Vec3{1.0, 2.0, 3.0});
  CHECK(o.camera.fov_deg == 30.0);
  CHECK(o.camera.ride_with_tank);
  // The scene's range is in its field's unit (speed): another field on the command line drops it,
  // the same field keeps it, and a range given with the field is taken.
  CHECK_FALSE(o.range.has_value());
  cli.field = "speed";
  CHECK(render::resolve(scene.settings, cli).range == std::array<double, 2>{0.0, 2.0});
  cli.field = "pressure";
  cli.range = std::array<double, 2>{0.0, 500.0};
  CHECK(render::resolve(scene.settings, cli).range == std::array<double, 2>{0.0, 500.0});
  // A scene that leaves the field at its default (pressure) keeps its range for --field pressure.
  const std::string ranged = test::write_temp("render-ranged.toml", "[render]\nrange = [0.0, 900.0]\n");
  render::RenderSettings same;
  same.field = "pressure";
  CHECK(render::resolve(render::read_scene_render(ranged).settings, same).range == std::array<double, 2>{0.0, 900.0});
  const std::string huge = test::write_temp("render-huge.toml", "[render]\nrange = [0.0, 1e400]\n");
  CHECK_THROWS_WITH(render::read_scene_render(huge), Catch::Contains("render-huge.toml:2") && Catch::Contains("not a finite number"));
  const std::string bad = test::write_temp("render-bad.toml", "[render]\nmode = \"spheres\"\nzoom = 2\n");
  CHECK_THROWS_WITH(render::read_scene_render(bad), Catch::Contains("render-bad.toml:3") && Catch::Contains("render.zoom"));
  const std::string bad_field = test::write_temp("render-field.toml", "[render]\nfield = \"vorticity\"\n");
  CHECK_THROWS_WITH(render::read_scene_render(bad_field), Catch::Contains("render-field.toml:2") && Catch::Contains("vorticity"));
}

TEST_CASE("--set render.* reaches the renderer through the scene as run, and bad values are refused", "[render]") {
  // The renderer reads the run folder's scene.toml (Scene::as_run_text), so an override of the
  // [render] table must be in that text, and checked as strictly as the file's own values.
  const std::string path = test::write_temp("render-set.toml", R"(format = 1
dimension = 2
[simulation]
l0 = 0.02
end_time = 0.1
[fluid.region]
kind = "tank"
fill_height = 0.2
[[walls]]
name = "tank"
shape = "box"
min = [0.0, 0.0]
max = [0.4, 0.4]
[render]
mode = "spheres"
)");
  const scene::Scene s = scene::load_scene(path, {"render.mode=surface", "render.field=speed"});
  const render::SceneRender as_run = render::read_scene_render_text(s.as_run_text, path + " with --set");
  const render::RenderOptions o = render::resolve(as_run.settings, {});
  CHECK(o.mode == render::Mode::surface);
  CHECK(o.field == render::Field::speed);
  CHECK(as_run.l0 == 0.02);
  const scene::Scene bad = scene::load_scene(path, {"render.mode=surfce"});
  CHECK_THROWS_WITH(render::read_scene_render_text(bad.as_run_text, path + " with --set"),
                    Catch::Contains("with --set") && Catch::Contains("surfce"));
}

TEST_CASE("a camera preset the scene cannot use is refused as the scene is read", "[render]") {
  // slosh run --render reads the [render] table before it runs: a 2D scene seen from the side,
  // or an unknown preset, must fail there, naming the line, not after the first frame.
  const std::string side = test::write_temp("side-2d.toml", "dimension = 2\n[render.camera]\npreset = \"side\"\n");
  CHECK_THROWS_WITH(render::read_scene_render(side), Catch::Contains("side-2d.toml:3") && Catch::Contains("front only"));
  const std::string odd = test::write_temp("odd-3d.toml", "dimension = 3\n[render.camera]\npreset = \"above\"\n");
  CHECK_THROWS_WITH(render::read_scene_render(odd), Catch::Contains("odd-3d.toml:3") && Catch::Contains("unknown"));
  const std::string ok = test::write_temp("side-3d.toml", "dimension = 3\n[render.camera]\npreset = \"side\"\n");
  CHECK(*render::read_scene_render(ok).settings.preset == "side");
}

namespace {
// The frames frames.xdmf lists now, by their times.
std::vector<double> listed_times(const std::string& dir) {
  std::ifstream in(dir + "/frames.xdmf");
  const std::string xdmf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<double> times;
  const std::string tag = "<Time Value=\"";
  for (std::size_t at = xdmf.find(tag); at != std::string::npos; at = xdmf.find(tag, at + 1))
    times.push_back(std::stod(xdmf.substr(at + tag.size())));
  return times;
}
}  // namespace

// frames.xdmf is rewritten whole, so its rewrites are spaced out (output::kIndexRewriteSpacing):
// between them it lists the frames up to its last rewrite, never a frame that is not complete, and
// finish() or the writer's end lists them all.
TEST_CASE("frames.xdmf trails the frames between its rewrites and lists them all at the end", "[output]") {
  const std::vector<double> all = {0.0, 0.1, 0.2, 0.3, 0.4};
  SECTION("rewritten after every frame with a spacing of 0") {
    const std::string dir = test::temp_dir() + "/xdmf-every";
    std::filesystem::create_directories(dir);
    output::FrameWriter w(dir, 0.0);
    w.write_header(3, 0.02, {});
    for (std::size_t k = 0; k < all.size(); ++k) {
      w.write(small_frame(all[k], 3));
      CHECK(listed_times(dir) == std::vector<double>(all.begin(), all.begin() + static_cast<long>(k) + 1));
    }
    CHECK(w.index_rewrites() == 5);
  }
  SECTION("spaced out: the first frame, then all of them once finished") {
    const std::string dir = test::temp_dir() + "/xdmf-spaced";
    std::filesystem::create_directories(dir);
    output::FrameWriter w(dir, 1e12);  // no rewrite is due again within this test
    w.write_header(3, 0.02, {});
    for (double t : all) w.write(small_frame(t, 3));
    CHECK(w.frames_written() == 5);
    CHECK(listed_times(dir) == std::vector<double>{0.0});
    CHECK(w.index_rewrites() == 1);
    w.finish();
    CHECK(listed_times(dir) == all);
    w.finish();  // nothing new: not written again
    CHECK(w.index_rewrites() == 2);
  }
  SECTION("an index that cannot be replaced stops the writer, and says what it lists") {
    const std::string dir = test::temp_dir() + "/xdmf-blocked";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir + "/frames.xdmf/kept");  // a folder in its place: the rename fails
    output::FrameWriter w(dir, 0.0);
    w.write_header(3, 0.02, {});
    CHECK_THROWS_WITH(w.write(small_frame(0.0, 3)), Catch::Contains("frames.xdmf could not be written") &&
                                                       Catch::Contains("lists the first 0 of the 1 complete frames"));
    CHECK(w.frames_written() == 1);  // stored in frames.h5 all the same
    CHECK(w.frames_indexed() == 0);
    CHECK_THROWS_WITH(w.write(small_frame(0.1, 3)), Catch::Contains("an earlier index could not be written"));
    CHECK_NOTHROW(w.finish());  // not tried again
    CHECK(w.index_rewrites() == 0);
    CHECK(output::read_frame_index(dir + "/frames.h5").times == std::vector<double>{0.0});
  }
  SECTION("a writer that ends without finish (a run unwinding) lists them all") {
    const std::string dir = test::temp_dir() + "/xdmf-unwound";
    std::filesystem::create_directories(dir);
    {
      output::FrameWriter w(dir, 1e12);
      w.write_header(3, 0.02, {});
      for (double t : all) w.write(small_frame(t, 3));
    }
    CHECK(listed_times(dir) == all);
    CHECK(output::read_frame_index(dir + "/frames.h5").times == all);
  }
}

TEST_CASE("frames.xdmf gives each frame vertex cells of its own count and its walls where they stood", "[render][output]") {
  test::SyntheticRun run;
  // A particle lost between the frames: the second frame needs an index of its own count.
  run.frames = {small_frame(0.0, 4), small_frame(0.1, 3), small_frame(0.2, 3)};
  run.walls = {test::box_wall(0, 0, 0, 1, 1, 1)};
  run.wall_poses = {{1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5, 0, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}};
  const std::string dir = test::write_run(test::temp_dir() + "/run-xdmf-index", run);
  std::ifstream in(dir + "/frames.xdmf");
  const std::string xdmf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Frame 0 uses the shared index, frames 1 and 2 (3 particles) their own.
  CHECK(xdmf.find("Dimensions=\"4\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">frames.h5:/point_index<") != std::string::npos);
  CHECK(xdmf.find("frames.h5:/frames/000001/point_index<") != std::string::npos);
  CHECK(xdmf.find("frames.h5:/frames/000002/point_index<") != std::string::npos);
  CHECK(output::read_frame_dataset(dir + "/frames.h5", 1, "point_index") == std::vector<double>{0, 1, 2});
  // The box at rest in frames 0 and 2 is the body-frame mesh; moved in frame 1, its own vertices.
  CHECK(xdmf.find("frames.h5:/frames/000001/wall_vertices/00<") != std::string::npos);
  CHECK(xdmf.find("frames.h5:/frames/000000/wall_vertices") == std::string::npos);
  CHECK(xdmf.find("frames.h5:/frames/000002/wall_vertices") == std::string::npos);
  const std::vector<double> moved = output::read_frame_dataset(dir + "/frames.h5", 1, "wall_vertices/00");
  REQUIRE(moved.size() == run.walls[0].vertices.size());
  for (std::size_t i = 0; i < moved.size(); ++i) CHECK(moved[i] == run.walls[0].vertices[i] + (i % 3 == 0 ? 0.5 : 0.0));
}
