// slosh render, slosh render-bench and the per-frame hook of slosh run --render.
#include "render/commands.hpp"

#include "core/error.hpp"
#include "core/timer.hpp"
#include "render/camera.hpp"
#include "render/compare.hpp"
#include "render/image_io.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

extern char** environ;

namespace slosh::render {
namespace fs = std::filesystem;
namespace {

std::string frame_file(int k) { return fmt::format("frame-{:06d}.png", k); }

// Bounds of what frame 0 shows: walls at their first pose and the fluid, padded by l0.
void set_bounds(RunGeometry& g, const output::RunFrame& first) {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  auto add = [&](double x, double y, double z) {
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  };
  for (std::size_t w = 0; w < g.walls.size(); ++w) {
    const auto& v = g.walls[w].vertices;
    const double* pose = first.wall_pose.size() >= 12 * (w + 1) ? &first.wall_pose[12 * w] : nullptr;
    for (std::size_t i = 0; i + 2 < v.size(); i += 3) {
      if (!pose) { add(v[i], v[i + 1], v[i + 2]); continue; }
      double x[3];
      for (int r = 0; r < 3; ++r) x[r] = pose[3 * r] * v[i] + pose[3 * r + 1] * v[i + 1] + pose[3 * r + 2] * v[i + 2] + pose[9 + r];
      add(x[0], x[1], x[2]);
    }
  }
  const auto& f = first.particles;
  for (std::size_t i = 0; i < f.type.size(); ++i)
    if (f.type[i] == 0) add(f.position[3 * i], f.position[3 * i + 1], f.position[3 * i + 2]);
  if (lo[0] > hi[0]) lo = {0, 0, 0}, hi = {1, 1, g.dimension == 2 ? 0.0 : 1.0};
  for (int a = 0; a < 3; ++a) {
    if (g.dimension == 2 && a == 2) continue;
    lo[a] -= g.l0, hi[a] += g.l0;
  }
  g.bounds_min = lo;
  g.bounds_max = hi;
}

RunGeometry run_geometry(const output::RunReader& reader, const SceneRender& scene, const output::RunFrame& first, bool quiet) {
  RunGeometry g;
  const auto& f = first.particles;
  g.dimension = reader.dimension() ? reader.dimension() : scene.dimension;
  if (g.dimension == 0) {
    bool flat = true;
    for (std::size_t i = 0; i < f.type.size(); ++i) flat = flat && f.position[3 * i + 2] == 0.0;
    g.dimension = flat ? 2 : 3;
  }
  g.l0 = reader.l0() > 0.0 ? reader.l0() : scene.l0;
  if (!(g.l0 > 0.0))
    throw InputError(fmt::format("{}: neither frames.h5 nor scene.toml gives l0 (simulation.l0); the particles cannot be sized", reader.path()));
  g.walls = reader.walls();
  if (g.walls.empty() && !quiet)
    std::fprintf(stderr, "slosh render: %s has no wall geometry (written before walls were stored): drawing the particles only\n",
                 reader.path().c_str());
  set_bounds(g, first);
  return g;
}

// Nearest frame to each time; an InputError when a time lies outside the run's frames (beyond
// half the first or last frame gap from either end). Inside the run every time has a nearest
// frame: frames are not evenly spaced (each is the first step past its interval, frame_times add
// their own, a stopped run ends on its last state), so a tolerance of half the mean gap refused
// times that lie between two frames.
// Refuses a time beyond half the first or last frame gap from the run's ends (what: how the
// message names the time's source).
void check_within_run(const std::vector<double>& run_times, double t, const std::string& what) {
  constexpr double kTimeSlack = 1e-9;  // s, a time printed to the frame's digits
  const std::size_t n = run_times.size();
  const double before = n > 1 ? 0.5 * (run_times[1] - run_times[0]) : 0.0;
  const double after = n > 1 ? 0.5 * (run_times[n - 1] - run_times[n - 2]) : 0.0;
  if (n == 0 || t < run_times.front() - before - kTimeSlack || t > run_times.back() + after + kTimeSlack)
    throw InputError(fmt::format("{}: no frame near t = {} s (the run has {} frames, t = {:.4g} .. {:.4g} s)", what, t, n,
                                 n ? run_times.front() : 0.0, n ? run_times.back() : 0.0));
}

std::vector<int> select_frames(const std::vector<double>& run_times, const std::vector<double>& times, int every) {
  std::vector<int> frames;
  const int n = static_cast<int>(run_times.size());
  if (times.empty()) {
    for (int k = 0; k < n; k += every) frames.push_back(k);
    return frames;
  }
  for (double t : times) {
    check_within_run(run_times, t, "--times");
    int best = 0;
    for (int k = 1; k < n; ++k)
      if (std::abs(run_times[k] - t) < std::abs(run_times[best] - t)) best = k;
    if (std::find(frames.begin(), frames.end(), best) == frames.end()) frames.push_back(best);
  }
  return frames;
}

std::array<double, 2> data_range(const output::RunReader& reader, const std::vector<int>& frames, Field field) {
  if (field == Field::free_surface || field == Field::none) return {0.0, 1.0};
  std::array<double, 2> range{1e300, -1e300};
  for (int k : frames) {
    const auto r = quantile_range(field_values(field, reader.read_frame(k).particles));
    range[0] = std::min(range[0], r[0]);
    range[1] = std::max(range[1], r[1]);
  }
  return range;
}

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, end - start)) / program;
    if (end > start && access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return {};
}

// frames.mp4 from the listed PNGs, through ffmpeg's concat demuxer (so that exactly these
// frames, in order, each shown for 1 / fps, make the film).
void write_mp4(const std::string& ffmpeg, const std::string& out_dir, const std::vector<std::string>& files, double fps, bool quiet) {
  const fs::path list = fs::path(out_dir) / "frames.ffconcat";
  {
    std::ofstream l(list);
    l << "ffconcat version 1.0\n";
    for (const auto& f : files) l << "file '" << f << "'\nduration " << fmt::format("{:.9g}", 1.0 / fps) << "\n";
    if (!files.empty()) l << "file '" << files.back() << "'\n";
  }
  const std::string out = (fs::path(out_dir) / "frames.mp4").string(), tmp = (fs::path(out_dir) / "frames.tmp.mp4").string();
  const std::string rate = fmt::format("{:.9g}", fps);
  std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-y", "-f", "concat", "-safe", "0", "-i", list.string(),
                                   "-vf", "fps=" + rate + ",pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p", tmp};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  int status = 0;
  const int spawned = posix_spawn(&pid, ffmpeg.c_str(), nullptr, nullptr, argv.data(), environ);
  if (spawned == 0) waitpid(pid, &status, 0);
  std::error_code ec;
  fs::remove(list, ec);
  if (spawned != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove(tmp, ec);
    throw std::runtime_error(fmt::format("{} failed (exit {}) making {}; the PNG frames are in {}", ffmpeg,
                                         spawned != 0 ? -1 : WEXITSTATUS(status), out, out_dir));
  }
  fs::rename(tmp, out, ec);
  if (ec) throw InputError(fmt::format("{}: cannot be written: {}", out, ec.message()));
  if (!quiet) std::fprintf(stderr, "slosh render: %s (%zu frames at %s fps)\n", out.c_str(), files.size(), rate.c_str());
}

int nearest_frame(const std::vector<double>& times, double t) {
  int best = 0;
  for (int k = 1; k < static_cast<int>(times.size()); ++k)
    if (std::abs(times[k] - t) < std::abs(times[best] - t)) best = k;
  return best;
}

int compare_command(const RenderCommand& cmd, const output::RunReader& reader, const RunGeometry& geometry, RenderOptions options,
                    const std::vector<FootageFrame>& footage, const MaskRule& rule) {
  const std::string out_dir = cmd.out_dir.empty() ? (fs::path(cmd.run_dir) / "compare").string() : cmd.out_dir;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the output folder: {}", out_dir, ec.message()));
  std::vector<int> frames;
  for (const auto& f : footage) frames.push_back(nearest_frame(reader.times(), f.time));
  if (!options.range) options.range = data_range(reader, frames, options.field);
  const double interval = reader.frame_count() > 1 ? (reader.times().back() - reader.times().front()) / (reader.frame_count() - 1) : 0.0;

  std::unique_ptr<Renderer> renderer;
  std::string csv = "footage,time,frame,frame_time,render_pixels,footage_pixels,intersection,union,iou\n";
  double iou_sum = 0.0;
  for (std::size_t i = 0; i < footage.size(); ++i) {
    const Image shot = read_image(footage[i].file);
    // The render matches the footage pixel for pixel, so that the masks can be compared.
    if (!renderer || renderer->options().width != shot.width || renderer->options().height != shot.height) {
      renderer.reset();
      options.width = shot.width;
      options.height = shot.height;
      renderer = std::make_unique<Renderer>(geometry, options);
    }
    const int k = frames[i];
    const output::RunFrame frame = reader.read_frame(k);
    if (std::abs(frame.particles.time - footage[i].time) > 0.5 * interval + 1e-9 && !cmd.quiet)
      std::fprintf(stderr, "slosh render: warning: footage %s at t = %g s is %g s from the nearest frame\n", footage[i].file.c_str(),
                   footage[i].time, std::abs(frame.particles.time - footage[i].time));
    const Image image = renderer->render(frame);
    const Mask ours = renderer->fluid_mask(frame), theirs = footage_mask(shot, rule);
    const Overlap o = overlap(ours, theirs);
    iou_sum += o.iou;
    const std::string name = fs::path(footage[i].file).filename().string();
    write_png((fs::path(out_dir) / fmt::format("side-{:04d}.png", i)).string(),
              side_by_side(image, shot, fmt::format("slosh  frame {}  t = {:.3f} s", k, frame.particles.time),
                           fmt::format("footage  {}  t = {:.3f} s", name, footage[i].time)));
    write_png((fs::path(out_dir) / fmt::format("overlay-{:04d}.png", i)).string(),
              overlay(image, shot, ours, theirs,
                      fmt::format("t = {:.3f} s  IoU {:.3f}  magenta: slosh  green: footage ({})", footage[i].time, o.iou, describe(rule))));
    csv += fmt::format("{},{:.9g},{},{:.9g},{},{},{},{},{:.6f}\n", name, footage[i].time, k, frame.particles.time, o.render, o.footage,
                       o.intersection, o.united, o.iou);
  }
  const std::string path = (fs::path(out_dir) / "iou.csv").string(), tmp = path + ".tmp";
  {
    std::ofstream c(tmp);
    c << csv;
    if (!c) throw InputError(fmt::format("{}: cannot be written", tmp));
  }
  fs::rename(tmp, path);
  if (!cmd.quiet)
    std::fprintf(stderr, "slosh render: %zu footage frames compared, mean IoU %.3f (mask rule %s) -> %s\n", footage.size(),
                 iou_sum / double(footage.size()), describe(rule).c_str(), out_dir.c_str());
  return 0;
}

}  // namespace

int render_command(const RenderCommand& cmd) {
  if (!fs::is_directory(cmd.run_dir))
    throw InputError(fmt::format("{}: no such run folder (give the folder slosh run wrote, with frames.h5 and scene.toml)", cmd.run_dir));
  if (cmd.every < 1) throw InputError(fmt::format("--every {}: must be at least 1", cmd.every));
  const output::RunReader reader((fs::path(cmd.run_dir) / "frames.h5").string());
  const SceneRender scene = read_scene_render((fs::path(cmd.run_dir) / "scene.toml").string());
  RenderOptions options = resolve(scene.settings, cmd.settings);
  // Everything that can fail on input fails here, before anything is written.
  std::vector<FootageFrame> footage;
  MaskRule rule;
  std::vector<int> frames;
  if (!cmd.footage_csv.empty()) {
    rule = parse_mask_rule(cmd.mask_rule);
    footage = read_footage_csv(cmd.footage_csv);
    for (const auto& f : footage) {
      read_image(f.file);  // each footage frame is read once up front
      // A shot after the run (or before it) has no frame to compare with: as --times refuses it.
      check_within_run(reader.times(), f.time, fmt::format("{}: footage {}", cmd.footage_csv, f.file));
    }
  } else {
    frames = select_frames(reader.times(), cmd.times, cmd.every);
  }
  std::string ffmpeg;
  if (cmd.mp4) {
    ffmpeg = find_on_path("ffmpeg");
    if (ffmpeg.empty())
      throw InputError("--mp4: ffmpeg is not on PATH: install it (apt-get install ffmpeg) or leave --mp4 out and join the PNG frames later");
  }
  const RunGeometry geometry = run_geometry(reader, scene, reader.read_frame(0), cmd.quiet);
  // The camera too (a preset the run's dimension cannot use, a zero up vector, a position on the
  // target): each frame builds its own, so one built here fails before anything is written.
  make_camera(options.camera, geometry, options.width, options.height, nullptr);
  if (!cmd.footage_csv.empty()) return compare_command(cmd, reader, geometry, options, footage, rule);

  if (!options.range) options.range = data_range(reader, frames, options.field);
  const std::string out_dir = cmd.out_dir.empty() ? (fs::path(cmd.run_dir) / "render").string() : cmd.out_dir;
  Renderer renderer(geometry, options);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the output folder: {}", out_dir, ec.message()));
  if (!cmd.quiet) {
    // The surface mode draws the liquid in one colour: no field, no range to name.
    const std::string colouring = options.mode == Mode::surface ? std::string("surface")
                                  : options.field == Field::none
                                      ? std::string("spheres, field none")
                                      : fmt::format("spheres, {} {:.4g} .. {:.4g}", field_title(options.field), (*options.range)[0], (*options.range)[1]);
    std::fprintf(stderr, "slosh render: %zu frames, %s, %d x %d, %dD -> %s\n", frames.size(), colouring.c_str(), options.width,
                 options.height, geometry.dimension, out_dir.c_str());
  }
  Stopwatch clock;
  std::vector<std::string> files;
  for (int k : frames) {
    const Image image = renderer.render(reader.read_frame(k));
    write_png((fs::path(out_dir) / frame_file(k)).string(), image);
    files.push_back(frame_file(k));
  }
  if (!cmd.quiet)
    std::fprintf(stderr, "slosh render: %zu frames in %.2f s (%.3f s per frame)\n", frames.size(), clock.seconds(),
                 clock.seconds() / double(std::max<std::size_t>(frames.size(), 1)));
  if (cmd.mp4) {
    const double interval = reader.frame_count() > 1 ? (reader.times().back() - reader.times().front()) / (reader.frame_count() - 1) : 1.0;
    const double fps = cmd.fps > 0.0 ? cmd.fps : 1.0 / (interval * cmd.every);
    write_mp4(ffmpeg, out_dir, files, fps, cmd.quiet);
  }
  return 0;
}

namespace {

output::RunWall box_wall(const Vec3& lo, const Vec3& hi) {
  output::RunWall w;
  w.name = "tank";
  w.is_closed = true;
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a) w.vertices.push_back((k >> a) & 1 ? hi[a] : lo[a]);
  // Outward-wound quads (vertex k has bit a set where it lies at hi along axis a).
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) w.faces.insert(w.faces.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  w.face_size = 3;
  return w;
}

// A box tank 1.0 x 0.4 x 0.6 m with the liquid surface tilted as in a slosh, filled with about
// n particles on a lattice; hydrostatic pressure and a rotating velocity for the colours.
output::RunFrame synthetic_frame(int n, double& l0) {
  const double g = 9.81, rho = 1000.0;
  auto height = [](double x) { return 0.25 + 0.12 * (x - 0.5); };
  l0 = std::cbrt(1.0 * 0.4 * 0.25 / n);
  output::RunFrame f;
  for (double z = 0.5 * l0; z < 0.6; z += l0)
    for (double y = 0.5 * l0; y < 0.4; y += l0)
      for (double x = 0.5 * l0; x < 1.0; x += l0) {
        if (z > height(x)) continue;
        f.particles.position.insert(f.particles.position.end(), {x, y, z});
        f.particles.velocity.insert(f.particles.velocity.end(), {0.5 * (z - 0.15), 0.0, -0.5 * (x - 0.5)});
        f.particles.pressure.push_back(rho * g * (height(x) - z));
        f.particles.type.push_back(0);
        f.particles.free_surface.push_back(z + l0 > height(x));
      }
  f.particles.time = 1.234;
  f.wall_pose = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  return f;
}

}  // namespace

int render_bench_command(const BenchCommand& cmd) {
  if (cmd.repeat < 1) throw InputError("--repeat must be at least 1");
  std::printf("slosh render-bench: %d x %d, median of %d frames after one warm-up; seconds per frame (GL draw + read-back + overlays)\n",
              cmd.width, cmd.height, cmd.repeat);
  std::printf("%10s  %-8s  %9s  %9s  %9s  %8s\n", "particles", "mode", "median_s", "min_s", "max_s", "png_s");
  for (int n : cmd.particles) {
    if (n < 1) throw InputError(fmt::format("--particles {}: must be positive", n));
    double l0 = 0.0;
    const output::RunFrame frame = synthetic_frame(n, l0);
    RunGeometry g;
    g.dimension = 3;
    g.l0 = l0;
    g.walls = {box_wall({0, 0, 0}, {1.0, 0.4, 0.6})};
    g.bounds_min = {-l0, -l0, -l0};
    g.bounds_max = {1.0 + l0, 0.4 + l0, 0.6 + l0};
    for (Mode mode : {Mode::spheres, Mode::surface}) {
      RenderOptions o;
      o.mode = mode;
      o.width = cmd.width;
      o.height = cmd.height;
      o.range = std::array<double, 2>{0.0, 3000.0};
      Renderer renderer(g, o);
      Image image = renderer.render(frame);
      std::vector<double> seconds;
      for (int r = 0; r < cmd.repeat; ++r) {
        Stopwatch clock;
        image = renderer.render(frame);
        seconds.push_back(clock.seconds());
      }
      Stopwatch png_clock;
      const std::string png = (fs::temp_directory_path() / fmt::format("slosh-render-bench-{}.png", getpid())).string();
      write_png(png, image);
      const double png_seconds = png_clock.seconds();
      std::error_code ec;
      fs::remove(png, ec);
      if (!cmd.out_dir.empty()) {
        fs::create_directories(cmd.out_dir, ec);
        write_png((fs::path(cmd.out_dir) / fmt::format("bench-{}-{}.png", n, mode == Mode::spheres ? "spheres" : "surface")).string(), image);
      }
      std::vector<double> sorted = seconds;
      std::sort(sorted.begin(), sorted.end());
      std::printf("%10zu  %-8s  %9.3f  %9.3f  %9.3f  %8.3f\n", frame.particles.type.size(), mode == Mode::spheres ? "spheres" : "surface",
                  sorted[sorted.size() / 2], sorted.front(), sorted.back(), png_seconds);
      std::fflush(stdout);
    }
  }
  return 0;
}

LiveRenderer::LiveRenderer(const std::string& run_dir)
    : run_dir_(run_dir), out_dir_((fs::path(run_dir) / "render").string()) {
  options_ = resolve(read_scene_render((fs::path(run_dir) / "scene.toml").string()).settings, {});
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the output folder: {}", out_dir_, ec.message()));
}

LiveRenderer::~LiveRenderer() = default;

void LiveRenderer::write(const output::Frame& particles, int index) {
  const std::string h5 = (fs::path(run_dir_) / "frames.h5").string();
  output::RunFrame frame{particles, particles.wall_pose.empty() ? output::RunReader::wall_pose(h5, index) : particles.wall_pose};
  if (!renderer_) {
    const output::RunReader reader(h5);
    const SceneRender scene = read_scene_render((fs::path(run_dir_) / "scene.toml").string());
    const RunGeometry geometry = run_geometry(reader, scene, frame, true);
    if (!options_.range) options_.range = quantile_range(field_values(options_.field, particles));
    renderer_ = std::make_unique<Renderer>(geometry, options_);
  }
  write_png((fs::path(out_dir_) / frame_file(index)).string(), renderer_->render(frame));
}

}  // namespace slosh::render
