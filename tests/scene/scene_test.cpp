#include "core/error.hpp"
#include "scene/build.hpp"
#include "scene/scene.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <filesystem>

using namespace slosh;

namespace {

const std::string kValid = R"(format = 1
dimension = 2
[simulation]
l0 = 0.02
end_time = 0.1
[fluid]
density = 1000.0
[fluid.region]
kind = "tank"
fill_height = 0.2
[[walls]]
name = "tank"
shape = "box"
min = [0.0, 0.0]
max = [0.4, 0.4]
[[probes]]
name = "bottom_centre"
position = [0.2, 0.0]
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("a valid scene loads with the paper's defaults", "[scene]") {
  const scene::Scene s = scene::load_scene(test::write_temp("valid.toml", kValid));
  CHECK(s.dimension == 2);
  CHECK(s.model.l0 == 0.02);
  CHECK(s.model.gamma == 0.01);
  CHECK(s.model.collision_b == 0.1);
  CHECK(s.model.av_alpha == 0.01);
  CHECK(s.model.courant == 0.2);
  CHECK(s.gravity.y() == -9.81);
  REQUIRE(s.probes.size() == 1);
  const scene::Setup<2> setup = scene::build_setup<2>(s);
  CHECK(setup.particles.size() == 20 * 10);  // 0.4 / 0.02 by 0.2 / 0.02
  CHECK(setup.particles.pressure[0] == Approx(1000 * 9.81 * (0.2 - 0.01)));
}

TEST_CASE("--set overrides any value, with TOML syntax or a bare word", "[scene]") {
  const std::string path = test::write_temp("override.toml", kValid);
  const scene::Scene s = scene::load_scene(path, {"simulation.l0=0.01", "model.gamma=0.03", "model.stamp=paper", "walls.0.max=[0.5, 0.4]"});
  CHECK(s.model.l0 == 0.01);
  CHECK(s.model.gamma == 0.03);
  CHECK(s.model.stamp == "paper");
  CHECK(s.walls[0].max.x() == 0.5);
  CHECK_THROWS_WITH(scene::load_scene(path, {"simulation.l0"}), Catch::Contains("KEY=VALUE"));
  CHECK_THROWS_WITH(scene::load_scene(path, {"model.bogus=1"}), Catch::Contains("unknown key 'model.bogus'"));
}

TEST_CASE("bad scenes are errors that name the file, the line and the key", "[scene]") {
  SECTION("malformed TOML") {
    const std::string p = test::write_temp("malformed.toml", replaced(kValid, "end_time = 0.1", "end_time = = 0.1"));
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("malformed.toml") && Catch::Contains("malformed TOML"));
  }
  SECTION("unknown key, with its line") {
    const std::string p = test::write_temp("unknown.toml", replaced(kValid, "end_time = 0.1", "end_time = 0.1\nendtime = 5"));
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("unknown.toml:6") && Catch::Contains("unknown key 'simulation.endtime'"));
  }
  SECTION("wrong type") {
    const std::string p = test::write_temp("type.toml", replaced(kValid, "l0 = 0.02", "l0 = \"fine\""));
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("type.toml:4") && Catch::Contains("simulation.l0 must be a number"));
  }
  SECTION("l0 <= 0, with its line") {
    for (const char* bad : {"l0 = 0.0", "l0 = -0.01"}) {
      const std::string p = test::write_temp("l0.toml", replaced(kValid, "l0 = 0.02", bad));
      CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("l0.toml:4") && Catch::Contains("simulation.l0") && Catch::Contains("positive"));
    }
  }
  SECTION("a value checked after parsing names the line, or the --set that gave it") {
    const std::string p = test::write_temp("density.toml", replaced(kValid, "density = 1000.0", "density = 0.0"));
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("density.toml:7") && Catch::Contains("fluid.density = 0 is not allowed"));
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"model.beta1=2"}),
                      Catch::StartsWith("--set model.beta1: model.beta1 = 2 is not allowed"));
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"simulation.wall_model=mirror"}),
                      Catch::Contains("--set simulation.wall_model") && Catch::Contains("is unknown"));
  }
  SECTION("missing required key") {
    const std::string p = test::write_temp("missing.toml", replaced(kValid, "end_time = 0.1\n", ""));
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("missing the required key 'end_time'"));
  }
  SECTION("missing scene file") {
    CHECK_THROWS_WITH(scene::load_scene("/nonexistent/scene.toml"), Catch::Contains("scene file not found"));
  }
  SECTION("a folder given as the scene") {
    const std::string folder = std::filesystem::path(test::write_temp("in-a-folder.toml", kValid)).parent_path().string();
    CHECK_THROWS_WITH(scene::load_scene(folder), Catch::Contains("is a folder, not a scene file"));
  }
  SECTION("empty scene file") {
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("empty.toml", "")), Catch::Contains("empty"));
  }
  SECTION("nonsense parameter") {
    const std::string p = test::write_temp("beta.toml", kValid + "[model]\nbeta1 = 1.5\n");
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("model.beta1"));
  }
  SECTION("a misspelt required key is named beside the one missing") {
    const std::string p = test::write_temp("typo.toml", replaced(kValid, "fill_height = 0.2", "fill_level = 0.2"));
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("missing the required key 'fill_height' (is 'fill_level' a misspelling of it?)"));
  }
  SECTION("a wall shape or rotation key of the other dimension names its counterpart") {
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"walls.0.shape=prism"}),
                      Catch::Contains("is a 3D wall; in 2D use \"polygon\""));
    const std::string rot = replaced(kValid, "max = [0.4, 0.4]\n",
                                     "max = [0.4, 0.4]\n[walls.motion]\nkind = \"sinusoidal_rotation\"\naxis = [0.0, 0.0, 1.0]\namplitude = 2.0\nperiod = 1.0\n");
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("rot2d.toml", rot)), Catch::Contains("a 2D rotation turns about z"));
  }
  SECTION("an unknown table given by --set is named by its --set") {
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"nosuch.key=1"}),
                      Catch::StartsWith("--set nosuch.key: unknown key 'nosuch'"));
  }
  SECTION("a number beyond a double's range is refused, not read as 1.8e308") {
    // toml11 reads 1e400 as the largest double: as an end time the run never ended.
    const std::string p = test::write_temp("huge.toml", replaced(kValid, "end_time = 0.1", "end_time = 1e400"));
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::StartsWith(p + ":5: simulation.end_time = 1e308 or more is not a finite number"));
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"fluid.density=1e400"}),
                      Catch::StartsWith("--set fluid.density: fluid.density = 1e308 or more"));
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"walls.0.max=[0.4, -1e999]"}), Catch::Contains("-1e308 or less"));
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"simulation.dt_max=nan"}), Catch::Contains("dt_max = nan is not a finite"));
  }
  SECTION("an output interval of 0, or below the shortest step, names its key and line, or its --set") {
    const std::string p = test::write_temp("interval.toml", kValid + "[output]\nframe_interval = 0.05\nprobe_interval = 0.0\n");
    CHECK_THROWS_WITH(scene::load_scene(p), Catch::StartsWith(p + ":21: output.probe_interval = 0 must be a time of at least 1e-06 s"));
    // The shortest interval itself is allowed, a hair below it is not.
    CHECK_NOTHROW(scene::load_scene(test::write_temp("ok.toml", kValid), {"output.probe_interval=1e-6"}));
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"output.probe_interval=0.99e-6"}),
                      Catch::Contains("output.probe_interval = 9.9e-07 must be a time of at least 1e-06 s"));
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("ok.toml", kValid), {"output.frame_interval=0"}),
                      Catch::StartsWith("--set output.frame_interval: output.frame_interval = 0"));
  }
}

TEST_CASE("frame times after the end time are named in a warning", "[scene]") {
  const scene::Scene sc = scene::load_scene(test::write_temp("late.toml", kValid + "[output]\nframe_times = [0.05, 5.0]\n"));
  const scene::Setup<2> setup = scene::build_setup<2>(sc);
  REQUIRE(setup.warnings.size() == 1);
  CHECK_THAT(setup.warnings[0], Catch::Contains("late.toml:20: output.frame_times after end_time = 0.1 s get no frame: 5 s"));
}

TEST_CASE("walls and fluid that cannot work are errors naming the item", "[scene]") {
  SECTION("missing mesh file") {
    std::string text = replaced(replaced(kValid, "dimension = 2", "dimension = 3"), "shape = \"box\"\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]",
                                "shape = \"mesh\"\nfile = \"no-such-tank.stl\"");
    text = replaced(text, "position = [0.2, 0.0]", "position = [0.2, 0.0, 0.0]");
    const scene::Scene s = scene::load_scene(test::write_temp("mesh.toml", text));
    CHECK_THROWS_WITH(scene::build_setup<3>(s), Catch::Contains("wall 'tank'") && Catch::Contains("not found"));
  }
  SECTION("empty mesh file") {
    test::write_temp("empty.stl", "");
    std::string text = replaced(replaced(kValid, "dimension = 2", "dimension = 3"), "shape = \"box\"\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]",
                                "shape = \"mesh\"\nfile = \"empty.stl\"");
    text = replaced(text, "position = [0.2, 0.0]", "position = [0.2, 0.0, 0.0]");
    const scene::Scene s = scene::load_scene(test::write_temp("mesh-empty.toml", text));
    CHECK_THROWS_WITH(scene::build_setup<3>(s), Catch::Contains("empty"));
  }
  SECTION("an open mesh as a closed tank is refused with check-mesh's reason") {
    test::write_temp("open-box.obj", "v 0 0 0\nv 0.4 0 0\nv 0 0.4 0\nv 0.4 0.4 0\nv 0 0 0.4\nv 0.4 0 0.4\nv 0 0.4 0.4\nv 0.4 0.4 0.4\n"
                                      "f 1 3 4\nf 1 4 2\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n");
    std::string text = replaced(replaced(kValid, "dimension = 2", "dimension = 3"), "shape = \"box\"\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]",
                                "shape = \"mesh\"\nfile = \"open-box.obj\"");
    text = replaced(text, "position = [0.2, 0.0]", "position = [0.2, 0.2, 0.0]");
    const scene::Scene s = scene::load_scene(test::write_temp("open-mesh.toml", text));
    CHECK_THROWS_WITH(scene::build_setup<3>(s), Catch::Contains("wall 'tank'") && Catch::Contains("not watertight") && Catch::Contains("check-mesh"));
  }
  SECTION("fluid box outside the tank") {
    const std::string text = replaced(kValid, "kind = \"tank\"\nfill_height = 0.2", "kind = \"box\"\nmin = [0.3, 0.0]\nmax = [0.6, 0.2]");
    const scene::Scene s = scene::load_scene(test::write_temp("outside.toml", text));
    CHECK_THROWS_WITH(scene::build_setup<2>(s), Catch::Contains("reaches outside the tank"));
  }
  SECTION("a closed tank filled to its lid (no free surface)") {
    for (const char* fill : {"fill_height = 0.4", "fill_height = 1.4"}) {
      const std::string text = replaced(kValid, "fill_height = 0.2", fill);
      const scene::Scene s = scene::load_scene(test::write_temp("lid.toml", text));
      CHECK_THROWS_WITH(scene::build_setup<2>(s), Catch::Contains("lid.toml") && Catch::Contains("fluid.region.fill_height") &&
                                                      Catch::Contains("top of the tank 'tank'"));
    }
    // Just below the lid there is a free surface: the scene builds.
    const scene::Scene s = scene::load_scene(test::write_temp("lid.toml", replaced(kValid, "fill_height = 0.2", "fill_height = 0.39")));
    CHECK(scene::build_setup<2>(s).particles.size() > 0);
  }
  SECTION("two walls of one name") {
    const std::string text = replaced(kValid, "[[probes]]", "[[walls]]\nname = \"tank\"\nshape = \"box\"\nmin = [0.1, 0.1]\nmax = [0.2, 0.15]\n[[probes]]");
    CHECK_THROWS_WITH(scene::load_scene(test::write_temp("names.toml", text)),
                      Catch::Contains("names.toml:16") && Catch::Contains("walls.1.name = \"tank\" is taken") && Catch::Contains("names.toml:11"));
  }
  SECTION("fill below the floor") {
    const std::string text = replaced(kValid, "fill_height = 0.2", "fill_height = -0.1");
    const scene::Scene s = scene::load_scene(test::write_temp("below.toml", text));
    CHECK_THROWS_WITH(scene::build_setup<2>(s), Catch::Contains("holds no particle"));
  }
}

TEST_CASE("a fluid smaller than one particle's neighbourhood builds, with a warning", "[scene]") {
  // At l0 = 0.15 m the 0.4 x 0.2 m fill is 2 x 1 particles: fewer than N0 + 1 = 13. (Its one row
  // also rounds the 0.2 m fill to 0.15 m, which has its own warning.)
  const scene::Scene coarse = scene::load_scene(test::write_temp("coarse.toml", kValid), {"simulation.l0=0.15"});
  const scene::Setup<2> s = scene::build_setup<2>(coarse);
  REQUIRE(s.warnings.size() == 2);
  CHECK_THAT(s.warnings[0], Catch::Contains("seeded to 0.15 m"));
  CHECK_THAT(s.warnings[1], Catch::Contains("only 2 fluid particles") && Catch::Contains("lower simulation.l0"));
  CHECK(scene::build_setup<2>(scene::load_scene(test::write_temp("fine.toml", kValid))).warnings.empty());
}

TEST_CASE("a closed wall after the tank is a solid body in it: no fluid is seeded inside", "[scene]") {
  // The first closed wall is the tank (README.md, [[walls]]); a box standing in the water is an
  // obstacle, so its 5 x 5 cells of the lattice stay empty and the rest of the fill is as before.
  const scene::Scene plain = scene::load_scene(test::write_temp("plain.toml", kValid));
  const std::size_t full = scene::build_setup<2>(plain).particles.size();
  const std::string text = replaced(kValid, "[[probes]]", "[[walls]]\nname = \"block\"\nshape = \"box\"\nmin = [0.1, 0.04]\nmax = [0.2, 0.14]\n[[probes]]");
  const scene::Setup<2> s = scene::build_setup<2>(scene::load_scene(test::write_temp("block.toml", text)));
  std::size_t inside = 0;
  for (const auto& p : s.particles.position) inside += (p.x() > 0.1 && p.x() < 0.2 && p.y() > 0.04 && p.y() < 0.14) ? 1 : 0;
  CHECK(inside == 0);
  CHECK(s.particles.size() == full - 25);
}

TEST_CASE("seeding fills a sloped tank to its volume: the 30- and 45-degree tanks' particles cover their water", "[scene]") {
  // Water 0.4 m deep in an isosceles triangle (floor F, apex height H): a trapezoid of area
  // (F + w) / 2 * 0.4 with w = F (1 - 0.4 / H) at the water line. Each particle stands for l0^2.
  // Along the slopes a lattice point is kept when most of its cell is inside, which balances on
  // average; a kept point within the guard band (l0/4) moves out to it instead of being dropped,
  // and of the points lying on a slope (every 45-degree slope through the lattice's sites) every
  // other one is kept. What may stay missing is a few cells where the fluid region's corners are
  // (the two acute tips, where a moved point would land in the other wall's band, and the two
  // water-line corners): kSeedCornerCells cells at each of the four (the 30-degree tank misses 0.7
  // cells in all at l0 = 0.01 m, the 45-degree one none). (Dropping the guard band's
  // points, the previous rule, left 1.07 % of the 30-degree tank unseeded, 0.25 l0 along its 1.6 m
  // of wet slope; dropping every point within l0/2, the rule before, 2.2 %. Leaving the on-slope
  // points to round-off kept 27 of the 45-degree tank's 80: 0.54 % unseeded.)
  constexpr double kSeedCornerCells = 2.0;
  const double l0 = 0.01;  // m
  struct Tank {
    double floor, apex;  // m
  };
  for (const Tank tank : {Tank{1.6, 0.46188}, Tank{1.0, 0.5}}) {
    const std::string text = fmt::format(R"(format = 1
dimension = 2
[simulation]
l0 = {:.6f}
end_time = 0.1
[fluid]
[fluid.region]
kind = "tank"
fill_height = 0.4
[[walls]]
shape = "polygon"
vertices = [[0.0, 0.0], [{:.6f}, 0.0], [{:.6f}, {:.6f}]]
)",
                                         l0, tank.floor, 0.5 * tank.floor, tank.apex);
    const scene::Scene s = scene::load_scene(test::write_temp("slope.toml", text));
    const scene::Setup<2> setup = scene::build_setup<2>(s);
    const double w = tank.floor * (1.0 - 0.4 / tank.apex);
    const double area = 0.5 * (tank.floor + w) * 0.4;
    const double seeded = static_cast<double>(setup.particles.size()) * l0 * l0;
    const double tolerance = 4.0 * kSeedCornerCells * l0 * l0 / area;
    INFO("floor " << tank.floor << " m: seeded " << seeded << " m^2 of " << area << " m^2");
    CHECK(std::abs(seeded - area) / area < tolerance);
  }
}

TEST_CASE("the seed lattice is centred across gravity: a tank at rest starts symmetric", "[scene]") {
  // 0.4 m is 13.3 cells at l0 = 0.03 m and 11.4 at 0.035 m: before centring the gaps were l0/2
  // and 0.025 m, and l0/2 and 0.0325 m.
  for (const char* l0 : {"0.03", "0.035"}) {
    const scene::Scene sc = scene::load_scene(test::write_temp("centred.toml", kValid), {std::string("simulation.l0=") + l0});
    const scene::Setup<2> setup = scene::build_setup<2>(sc);
    double left = 1e300, right = -1e300, bottom = 1e300;
    for (const auto& p : setup.particles.position) {
      left = std::min(left, p.x());
      right = std::max(right, p.x());
      bottom = std::min(bottom, p.y());
    }
    const double spacing = std::stod(l0);
    INFO("l0 = " << l0 << ": gaps " << left << " m and " << 0.4 - right << " m");
    CHECK(std::abs(left - (0.4 - right)) < 1e-12);
    CHECK(left >= 0.5 * spacing - 1e-12);
    CHECK(left < spacing);
    CHECK(std::abs(bottom - 0.5 * spacing) < 1e-12);  // along gravity: l0/2 above the floor, as before
  }
}

TEST_CASE("probe and wall names that would make probes.csv ambiguous are refused", "[scene]") {
  const std::string p = test::write_temp("names.toml", kValid);
  // A dot splits a column into probe and quantity (tank.x, tank_load.fx); a slash would make a plot's file name a path.
  CHECK_THROWS_WITH(scene::load_scene(p, {"probes.0.name=\"tank.x\""}), Catch::Contains("probes.0.name = \"tank.x\": a probe name is made of letters"));
  CHECK_THROWS_WITH(scene::load_scene(p, {"probes.0.name=\"../escaped\""}), Catch::Contains("a probe name is made of letters"));
  CHECK_THROWS_WITH(scene::load_scene(p, {"probes.0.name=time"}), Catch::Contains("is probes.csv's first column"));
  CHECK_THROWS_WITH(scene::load_scene(p, {"probes.0.name=tank"}), Catch::Contains("is also a wall's name"));
  CHECK_THROWS_WITH(scene::load_scene(p, {"walls.0.name=\"my tank\""}), Catch::Contains("walls.0.name = \"my tank\": a wall name is made of"));
  CHECK_NOTHROW(scene::load_scene(p, {"probes.0.name=floor-2_a"}));
}

TEST_CASE("a gravity pointing up makes the lid check name the direction heights are taken along", "[scene]") {
  // Heights run along -gravity: with gravity up the 0.4 m box's top is at 0, and the 0.2 m fill is
  // above it. The message says so, without "-0 m", and points at simulation.gravity.
  const scene::Scene sc = scene::load_scene(test::write_temp("up.toml", kValid), {"simulation.gravity=[0.0, 9.81]"});
  CHECK_THROWS_WITH(scene::build_setup<2>(sc), Catch::Contains("top of the tank 'tank' (0 m) (heights along -gravity, (0, -1))") &&
                                                   Catch::Contains("check simulation.gravity") && !Catch::Contains("-0 m"));
}

TEST_CASE("a motion record that ends before the run is named in a warning", "[scene]") {
  const std::string record = test::write_temp("short-record.csv", "0 0 0 0 0 0 0\n0.05 0.001 0 0 0 0 0\n");
  const std::string scene = replaced(kValid, "max = [0.4, 0.4]\n", "max = [0.4, 0.4]\n[walls.motion]\nkind = \"tabulated\"\nfile = \"" + record + "\"\n");
  const scene::Setup<2> setup = scene::build_setup<2>(scene::load_scene(test::write_temp("short-motion.toml", scene)));
  REQUIRE(setup.warnings.size() == 1);
  CHECK_THAT(setup.warnings[0], Catch::Contains("ends at t = 0.05 s, before end_time = 0.1 s") && Catch::Contains("holds its last pose"));
  // A record that covers the run gets no word.
  const std::string longer = test::write_temp("long-record.csv", "0 0 0 0 0 0 0\n0.2 0.001 0 0 0 0 0\n");
  const std::string covered = replaced(kValid, "max = [0.4, 0.4]\n", "max = [0.4, 0.4]\n[walls.motion]\nkind = \"tabulated\"\nfile = \"" + longer + "\"\n");
  CHECK(scene::build_setup<2>(scene::load_scene(test::write_temp("long-motion.toml", covered))).warnings.empty());
}

TEST_CASE("a flat fill is seeded in whole rows, and the run starts from the level as seeded", "[scene]") {
  // l0 = 0.02 m, rows at 0.01, 0.03, ...: a fill of 0.21 m keeps the row at 0.21 (half its cells
  // below the fill), so the water stands at 0.22 m; the initial pressure and the reported level
  // use 0.22 m, and a warning says so. 0.205 m rounds to 0.20 m, within a quarter spacing: no word.
  const double rho_g = 1000.0 * 9.81;
  struct Case { const char* fill; double seeded; bool warned; };
  for (const Case c : {Case{"0.21", 0.22, true}, Case{"0.205", 0.20, false}, Case{"0.2", 0.20, false}}) {
    const scene::Scene sc = scene::load_scene(test::write_temp("rows.toml", kValid), {std::string("fluid.region.fill_height=") + c.fill});
    const scene::Setup<2> setup = scene::build_setup<2>(sc);
    INFO("fill " << c.fill);
    CHECK(setup.free_surface_level == Approx(c.seeded).margin(1e-12));
    CHECK(setup.warnings.size() == (c.warned ? 1u : 0u));
    if (c.warned)
      CHECK_THAT(setup.warnings[0], Catch::StartsWith("--set fluid.region.fill_height: fluid.region.fill_height = 0.21 m is not a whole number") &&
                                        Catch::Contains("seeded to 0.22 m"));
    double top = -1.0;
    for (std::size_t i = 0; i < setup.particles.size(); ++i) {
      const double y = setup.particles.position[i].y();
      top = std::max(top, y);
      CHECK(setup.particles.pressure[i] == Approx(rho_g * (c.seeded - y)).margin(1e-9));
    }
    CHECK(top + 0.01 == Approx(c.seeded).margin(1e-12));
  }
}

TEST_CASE("under a tilted gravity the rows are not level: the fill height stands, without a rounding warning", "[scene]") {
  const scene::Scene sc = scene::load_scene(test::write_temp("tilted.toml", kValid), {"simulation.gravity=[-1.7, -9.66]"});
  const scene::Setup<2> setup = scene::build_setup<2>(sc);
  CHECK(setup.free_surface_level == 0.2);
  for (const auto& w : setup.warnings) CHECK_THAT(w, !Catch::Contains("whole number of particle rows"));
}

TEST_CASE("a box region is placed by its corners, not centred", "[scene]") {
  // A 0.19 m column against the left wall (9.5 cells at l0 = 0.02 m): its first column stays l0/2
  // from the wall, as a dam break's must.
  const std::string box = replaced(replaced(kValid, "kind = \"tank\"\n", "kind = \"box\"\nmin = [0.0, 0.0]\nmax = [0.19, 0.2]\n"),
                                   "fill_height = 0.2\n", "");
  const scene::Setup<2> setup = scene::build_setup<2>(scene::load_scene(test::write_temp("box-column.toml", box)));
  double left = 1e300;
  for (const auto& p : setup.particles.position) left = std::min(left, p.x());
  CHECK(left == Approx(0.01).margin(1e-12));
}

TEST_CASE("a mesh tank scaled into kilometres is refused at once, with the scale named", "[scene]") {
  // scale = 1000 makes the 0.3 m box 300 km across: 2.6e21 lattice points at l0 = 0.02 m, which
  // overflowed the 64-bit count past its limit and seeded for hours.
  const std::string scene = std::string(SLOSH_SOURCE_DIR) + "/scenarios/hard-mesh-coarse-3d.toml";
  for (const char* scale : {"1000.0", "1.0e6"}) {
    const scene::Scene sc = scene::load_scene(scene, {std::string("walls.0.scale=") + scale, "fluid.region.fill_height=100.0"});
    CHECK_THROWS_WITH(scene::build_setup<3>(sc), Catch::Contains("lattice points") && Catch::Contains("give it scale = 0.001"));
  }
}

TEST_CASE("a closed wall beside the tank or through its walls is named: a scene has one tank", "[scene]") {
  auto with_wall = [](const std::string& min, const std::string& max) {
    return kValid + "[[walls]]\nname = \"second\"\nshape = \"box\"\nmin = " + min + "\nmax = " + max + "\n";
  };
  const auto beside = scene::build_setup<2>(scene::load_scene(test::write_temp("beside.toml", with_wall("[0.5, 0.0]", "[0.9, 0.4]"))));
  REQUIRE(beside.warnings.size() == 1);
  CHECK_THAT(beside.warnings[0], Catch::Contains("wall 'second' is closed and lies beside the tank 'tank'"));
  const auto through = scene::build_setup<2>(scene::load_scene(test::write_temp("through.toml", with_wall("[0.3, 0.25]", "[0.5, 0.3]"))));
  REQUIRE(through.warnings.size() == 1);
  CHECK_THAT(through.warnings[0], Catch::Contains("reaches through the walls of the tank 'tank'"));
  // A body inside the tank (an obstacle) is what later closed walls are for: no word.
  CHECK(scene::build_setup<2>(scene::load_scene(test::write_temp("inside.toml", with_wall("[0.1, 0.25]", "[0.2, 0.3]")))).warnings.empty());
}

TEST_CASE("a closed outline may repeat its first vertex at the end; one that crosses itself is refused", "[scene]") {
  const std::string head = "format = 1\ndimension = 2\n[simulation]\nl0 = 0.02\nend_time = 0.1\n[fluid]\n[fluid.region]\n"
                           "kind = \"tank\"\nfill_height = 0.1\n[[walls]]\nshape = \"polygon\"\n";
  const scene::Scene repeated = scene::load_scene(
      test::write_temp("repeat.toml", head + "vertices = [[0.0, 0.0], [0.3, 0.0], [0.3, 0.3], [0.0, 0.3], [0.0, 0.0]]\n"));
  REQUIRE(repeated.walls.size() == 1);
  CHECK(repeated.walls[0].vertices.size() == 4);
  const std::string p = test::write_temp("bowtie.toml", head + "vertices = [[0.0, 0.0], [0.3, 0.0], [0.0, 0.3], [0.3, 0.3]]\n");
  CHECK_THROWS_WITH(scene::load_scene(p), Catch::Contains("its outline crosses itself (the edge from vertex 1 and the edge from vertex 3 meet)"));
}
