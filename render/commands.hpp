#pragma once
// What the command line calls: slosh render, slosh render-bench, and the per-frame hook of
// slosh run --render. Settings come from the run's scene.toml [render] table, then the command
// line (which wins), then the defaults (README "Rendering").
#include "render/render.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace slosh::render {

// Every field optional: unset ones fall through to the next source.
struct RenderSettings {
  std::optional<std::string> mode, field, walls, preset, ride_with;
  std::optional<std::array<double, 2>> range;
  std::optional<Vec3> position, target, up;
  std::optional<double> fov_deg;
  std::optional<int> width, height;
  std::optional<bool> draw_time, draw_colorbar;
};

// The [render] table of a scene file (and its dimension and simulation.l0, for runs whose
// frames.h5 predates those attributes). Unknown keys and wrong types are InputErrors with
// file:line. A file without [render] gives empty settings.
struct SceneRender {
  RenderSettings settings;
  int dimension = 0;
  double l0 = 0.0;
};
SceneRender read_scene_render(const std::string& scene_path);
// The same from a scene's text (name: what messages call it), e.g. a scene with --set applied.
SceneRender read_scene_render_text(const std::string& text, const std::string& name);

// scene first, then overrides on top; names checked (where says where each came from).
RenderOptions resolve(const RenderSettings& scene, const RenderSettings& command_line);

struct RenderCommand {
  std::string run_dir;
  std::string out_dir;          // default RUN/render (frames) or RUN/compare (footage)
  std::vector<double> times;    // s; empty = every frame
  int every = 1;                // every Nth frame (with times empty)
  RenderSettings settings;      // from the command line
  bool mp4 = false;             // also RUN/render/frames.mp4 through ffmpeg
  double fps = 0.0;             // 0 = real time (1 / frame interval)
  std::string footage_csv;      // compare with footage frames (file,time)
  std::string mask_rule = "dark:0.5";
  bool quiet = false;
};
// Returns the exit status (0); bad input throws InputError.
int render_command(const RenderCommand& command);

struct BenchCommand {
  std::vector<int> particles = {10000, 100000};
  int repeat = 5;
  int width = 1280, height = 720;
  std::string out_dir;  // when set, each case's last image is written there (bench-N-MODE.png)
};
int render_bench_command(const BenchCommand& command);

// Renders each frame a run writes, as it writes it, into RUN/render/frame-NNNNNN.png, with the
// scene's [render] settings. Walls, dimension and l0 come from the run's frames.h5 (or its
// scene.toml), read when the first frame arrives; the camera frames frame 0, and the colour
// range is the scene's or frame 0's.
class LiveRenderer {
 public:
  explicit LiveRenderer(const std::string& run_dir);
  ~LiveRenderer();
  LiveRenderer(const LiveRenderer&) = delete;
  LiveRenderer& operator=(const LiveRenderer&) = delete;
  // frame: the particles just written as frame index of RUN/frames.h5.
  void write(const output::Frame& frame, int index);

 private:
  std::string run_dir_, out_dir_;
  RenderOptions options_;
  std::unique_ptr<Renderer> renderer_;
};

}  // namespace slosh::render
