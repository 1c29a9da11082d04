// slosh: sloshing and tank-flow analysis with the enhanced PNU-MPS method and G-StoP walls.
#include "app/run.hpp"
#include "core/error.hpp"

#include <CLI/CLI.hpp>
#include <omp.h>

#include <cstdio>
#include <filesystem>

int main(int argc, char** argv) {
  CLI::App app{"slosh: MPS sloshing and tank-flow analysis with polygon (G-StoP) walls"};
  app.require_subcommand(1);

  std::string scene_path, out_dir;
  std::vector<std::string> overrides;
  int threads = 0;
  bool quiet = false, trace = false;
  CLI::App* run = app.add_subcommand("run", "Run a scene to its end time and write a run folder (frames.h5, frames.xdmf, probes.csv, summary.json)");
  run->add_option("SCENE", scene_path, "Scene file (TOML)")->required();
  run->add_option("--out,-o", out_dir, "Run folder (default: runs/<scene name>)");
  run->add_option("--set,-s", overrides, "Override a scene value, KEY=VALUE in TOML syntax (repeatable), e.g. --set simulation.l0=0.005");
  run->add_option("--threads,-j", threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")->check(CLI::PositiveNumber);
  run->add_flag("--quiet,-q", quiet, "No progress line");
  run->add_flag("--trace", trace, "One line per step on stderr (dt, free-surface count, PPE iterations, collisions, guard)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (threads > 0) omp_set_num_threads(threads);
    const slosh::scene::Scene scene = slosh::scene::load_scene(scene_path, overrides);
    slosh::app::RunFlags flags;
    flags.out_dir = out_dir.empty() ? (std::filesystem::path("runs") / scene.name).string() : out_dir;
    flags.quiet = quiet;
    flags.trace = trace;
    return slosh::app::run_scene(scene, flags);
  } catch (const slosh::InputError& e) {
    std::fprintf(stderr, "slosh: %s\n", e.what());
    return 2;
  } catch (const slosh::InvariantError& e) {
    std::fprintf(stderr, "slosh: internal error: %s\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slosh: error: %s\n", e.what());
    return 1;
  }
}
