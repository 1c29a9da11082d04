#include "app/render.hpp"

#include "app/cli_checks.hpp"
#include "render/commands.hpp"

#include <memory>

namespace slosh::app {

std::function<int()> add_render_commands(CLI::App& app) {
  struct State {
    render::RenderCommand cmd;
    render::BenchCommand bench;
    std::vector<double> range, position, target, up;
    std::string mode, field, walls, preset, ride_with;
    double fov = 0.0;
    int width = 0, height = 0;
    bool no_time = false, no_colorbar = false;
  };
  auto s = std::make_shared<State>();
  CLI::App* r = app.add_subcommand("render", "Render a run's frames to PNG (RUN/render/frame-NNNNNN.png) with OSMesa, no display needed; "
                                             "with --footage, compare with camera frames (side-by-side, overlay, IoU)");
  r->add_option("RUN", s->cmd.run_dir, "Run folder (written by slosh run; may still be running)")->required();
  r->add_option("--out,-o", s->cmd.out_dir, "Output folder (default RUN/render, or RUN/compare with --footage)");
  r->add_option("--times", s->cmd.times, "Only the frames nearest these times (s), e.g. --times 0.73,0.94")->delimiter(',')->check(slosh::app::finite());
  r->add_option("--every", s->cmd.every, "Every Nth frame")->check(slosh::app::positive());
  r->add_option("--mode", s->mode, "spheres (shaded particles) or surface (smoothed liquid surface)");
  r->add_option("--field", s->field, "Particle colour: pressure, speed, free_surface or none");
  r->add_option("--range", s->range, "Colour range MIN,MAX in the field's unit (default: 0.5 % .. 99.5 % quantiles of the frames)")
      ->delimiter(',')->expected(2)->check(slosh::app::finite());
  r->add_option("--walls", s->walls, "opaque (near side cut away), translucent, edges or none");
  r->add_option("--camera", s->preset, "Camera preset: front, side, top or iso (2D: front)");
  r->add_option("--position", s->position, "Camera position X,Y,Z (m)")->delimiter(',')->expected(3)->check(slosh::app::finite());
  r->add_option("--target", s->target, "Camera target X,Y,Z (m)")->delimiter(',')->expected(3)->check(slosh::app::finite());
  r->add_option("--up", s->up, "Camera up X,Y,Z")->delimiter(',')->expected(3)->check(slosh::app::finite());
  r->add_option("--fov", s->fov, "Vertical field of view (degrees)")->check(slosh::app::finite() & CLI::Range(0.1, 179.0));
  r->add_option("--ride-with", s->ride_with, "world (fixed camera) or tank (moves with wall 0)");
  r->add_option("--width", s->width, "Image width (px)")->check(CLI::Range(1, 8192));
  r->add_option("--height", s->height, "Image height (px)")->check(CLI::Range(1, 8192));
  r->add_flag("--no-time", s->no_time, "No time stamp");
  r->add_flag("--no-colorbar", s->no_colorbar, "No colour bar");
  r->add_flag("--mp4", s->cmd.mp4, "Also join the frames into RUN/render/frames.mp4 (needs ffmpeg on PATH)");
  r->add_option("--fps", s->cmd.fps, "Frames per second of the MP4 (default: real time)")->check(slosh::app::positive());
  r->add_option("--footage", s->cmd.footage_csv, "CSV (header file,time) of footage frames, PNG or JPEG, to compare with");
  r->add_option("--mask-rule", s->cmd.mask_rule, "Which footage pixels are liquid: dark:T, bright:T (luma threshold 0..1) or key:RRGGBB:D")
      ->capture_default_str();
  r->add_flag("--quiet,-q", s->cmd.quiet, "No progress lines");

  CLI::App* b = app.add_subcommand("render-bench", "Time synthetic frames (box tank, tilted surface) in both modes: seconds per frame");
  b->add_option("--particles", s->bench.particles, "Particle counts")->delimiter(',')->capture_default_str();
  b->add_option("--repeat", s->bench.repeat, "Timed frames per case (median reported)")->check(slosh::app::positive())->capture_default_str();
  b->add_option("--width", s->bench.width, "Image width (px)")->check(CLI::Range(1, 8192))->capture_default_str();
  b->add_option("--height", s->bench.height, "Image height (px)")->check(CLI::Range(1, 8192))->capture_default_str();
  b->add_option("--out,-o", s->bench.out_dir, "Also write each case's image into this folder");

  return [s, r, b]() -> int {
    if (b->parsed()) return render::render_bench_command(s->bench);
    if (!r->parsed()) return -1;
    render::RenderSettings& o = s->cmd.settings;
    auto vec3 = [](const std::vector<double>& v) { return render::Vec3{v[0], v[1], v[2]}; };
    if (!s->mode.empty()) o.mode = s->mode;
    if (!s->field.empty()) o.field = s->field;
    if (!s->walls.empty()) o.walls = s->walls;
    if (!s->preset.empty()) o.preset = s->preset;
    if (!s->ride_with.empty()) o.ride_with = s->ride_with;
    if (s->range.size() == 2) o.range = std::array<double, 2>{s->range[0], s->range[1]};
    if (s->position.size() == 3) o.position = vec3(s->position);
    if (s->target.size() == 3) o.target = vec3(s->target);
    if (s->up.size() == 3) o.up = vec3(s->up);
    if (s->fov > 0.0) o.fov_deg = s->fov;
    if (s->width > 0) o.width = s->width;
    if (s->height > 0) o.height = s->height;
    if (s->no_time) o.draw_time = false;
    if (s->no_colorbar) o.draw_colorbar = false;
    return render::render_command(s->cmd);
  };
}

}  // namespace slosh::app
