// slosh: sloshing and tank-flow analysis with the enhanced PNU-MPS method and G-StoP walls.
#include "app/check_mesh.hpp"
#include "app/render.hpp"
#include "app/cli_checks.hpp"
#include "app/run.hpp"
#include "app/version.hpp"
#include "render/commands.hpp"
#include "core/error.hpp"

#include <CLI/CLI.hpp>
#include <omp.h>

#include <cstdio>
#include <filesystem>
#include <limits>

int main(int argc, char** argv) {
  CLI::App app{"slosh: MPS sloshing and tank-flow analysis with polygon (G-StoP) walls"};
  app.require_subcommand(1);
  app.set_version_flag("--version,-V", std::string("slosh ") + slosh::app::version());

  std::string scene_path, out_dir;
  std::vector<std::string> overrides;
  int threads = 0;
  bool quiet = false, trace = false;
  CLI::App* run = app.add_subcommand("run", "Run a scene to its end time and write a run folder (frames.h5, frames.xdmf, probes.csv, summary.json)");
  run->add_option("SCENE", scene_path, "Scene file (TOML)")->required();
  CLI::Option* out_option = run->add_option("--out,-o", out_dir, "Run folder (default: runs/<scene name>)");
  run->add_option("--set,-s", overrides, "Override a scene value, KEY=VALUE in TOML syntax (repeatable), e.g. --set simulation.l0=0.005");
  run->add_option("--threads,-j", threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")->check(slosh::app::positive());
  run->add_flag("--quiet,-q", quiet, "No progress line");
  bool render_frames = false;
  run->add_flag("--render", render_frames, "Also render each frame to RUN/render/frame-NNNNNN.png (the scene's [render] settings)");
  run->add_flag("--trace", trace, "One line per step on stderr (dt, free-surface count, PPE iterations, collisions, guard)");

  slosh::app::CheckMeshFlags check;
  double fill_ratio = -1.0, fill_height = std::numeric_limits<double>::quiet_NaN();  // none given
  CLI::App* cm = app.add_subcommand("check-mesh", "Check a CAD tank mesh: topology, orientation, volume, units, fill, hard spots at l0. "
                                                  "Exit 0 usable, 1 usable with warnings, 2 not usable");
  cm->add_option("FILE", check.file, "Mesh file (any format assimp reads: STL, OBJ, PLY, OFF, glTF, ...)")->required();
  cm->add_option("--l0", check.options.l0, "Particle spacing (m) for the hard-spot checks and the particle count")->check(slosh::app::positive());
  cm->add_option("--scale", check.scale, "Multiply coordinates by this (0.001 for millimetres)")->check(slosh::app::positive());
  auto* fr = cm->add_option("--fill-ratio", fill_ratio, "Fill to this fraction of the mesh's height (z)")->check(slosh::app::finite() & CLI::Range(0.0, 1.0));
  auto* fh = cm->add_option("--fill-height", fill_height, "Fill to this height z (m, after scaling)")->check(slosh::app::finite())->excludes(fr);
  cm->add_flag("--open", check.options.open_wall, "The mesh is an open wall (a baffle or plate, closed = false in a scene): its rim's "
               "boundary edges and its orientation are expected")->excludes(fr)->excludes(fh);
  cm->add_flag("--json", check.json, "Machine-readable report");
  cm->add_option("--preview", check.preview_out, "Write a PNG of the mesh with problem edges marked: boundary red, non-manifold magenta, "
                 "inconsistent orientation orange, degenerate triangles yellow")->check(slosh::app::non_empty());
  cm->add_option("--repair", check.repair_out, "Write a repaired mesh (weld, drop degenerate, orient consistently and outward) as binary STL")
      ->check(slosh::app::non_empty());

  const auto render_commands = slosh::app::add_render_commands(app);

  // A command line CLI11 cannot take is bad input like a bad scene: exit 2 (README.md), not
  // CLI11's own codes (105 and up); --help and --version still exit 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == static_cast<int>(CLI::ExitCodes::Success) ? 0 : 2;
  }
  try {
    if (const int status = render_commands(); status >= 0) return status;
    if (cm->parsed()) {
      check.options.fill_ratio = fill_ratio;
      check.options.fill_height = fill_height;
      return slosh::app::check_mesh_command(check);
    }
    if (out_option->count() > 0 && out_dir.empty())
      throw slosh::InputError("--out: the folder is an empty path; give one, or leave --out out for runs/<scene name>");
    if (threads > 0) omp_set_num_threads(threads);
    const slosh::scene::Scene scene = slosh::scene::load_scene(scene_path, overrides);
    // A bad [render] table fails now, not after the run: the file as written (its lines), then
    // with the --set values applied (render.* overrides reach the renderer through the run
    // folder's scene.toml).
    slosh::render::read_scene_render(scene_path);
    if (!overrides.empty()) slosh::render::read_scene_render_text(scene.as_run_text, scene_path + " with --set");
    slosh::app::RunFlags flags;
    flags.out_dir = out_dir.empty() ? (std::filesystem::path("runs") / scene.name).string() : out_dir;
    flags.quiet = quiet;
    flags.trace = trace;
    flags.render = render_frames;
    return slosh::app::run_scene(scene, flags);
  } catch (const slosh::InputError& e) {
    std::fprintf(stderr, "slosh: %s\n", e.what());
    return 2;
  } catch (const slosh::OutputError& e) {  // the run folder could not be written before the run began
    std::fprintf(stderr, "slosh: %s\n", e.what());
    return 3;
  } catch (const slosh::InvariantError& e) {
    std::fprintf(stderr, "slosh: internal error: %s\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slosh: error: %s\n", e.what());
    return 1;
  }
}
