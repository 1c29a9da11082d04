#include "app/run.hpp"

#include "app/version.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/timer.hpp"
#include "engine/probes.hpp"
#include "engine/simulation.hpp"
#include "engine/tank_probes.hpp"
#include "output/frame_writer.hpp"
#include "render/commands.hpp"
#include "scene/build.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>

namespace slosh::app {
namespace {

// Two walls keep their relative pose when they follow the same motion (both none included).
bool same_motion(const std::vector<engine::MotionSpec>& a, const std::vector<engine::MotionSpec>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const engine::MotionSpec &x = a[i], &y = b[i];
    if (x.kind != y.kind || x.axis != y.axis || x.centre != y.centre || x.amplitude != y.amplitude || x.period != y.period ||
        x.phase_deg != y.phase_deg || x.speed != y.speed || x.acceleration != y.acceleration || x.ramp != y.ramp || x.start != y.start ||
        x.file != y.file)
      return false;
  }
  return true;
}

volatile std::sig_atomic_t g_stop_requested = 0;
void on_signal(int) { g_stop_requested = 1; }

// Times within this fraction of a step of an output time count as reaching it.
constexpr double kTimeSlack = 1e-9;  // s

template <int D>
output::Frame make_frame(const engine::Simulation<D>& sim) {
  const auto& p = sim.particles();
  output::Frame f;
  f.time = sim.time();
  const std::size_t n = p.size();
  f.position.assign(3 * n, 0.0);
  f.velocity.assign(3 * n, 0.0);
  // Rows in seed order (the particle's id): the engine's memory order changes when it sorts.
  f.pressure.assign(n, 0.0);
  f.type.assign(n, 0);
  f.free_surface.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t row = p.id[i];
    for (int a = 0; a < D; ++a) {
      f.position[3 * row + a] = p.position[i][a];
      f.velocity[3 * row + a] = p.velocity[i][a];
    }
    f.pressure[row] = p.pressure[i];
    f.type[row] = p.type[i];
    f.free_surface[row] = p.is_surface[i];
  }
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const engine::RigidState& st = sim.walls().state(w);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) f.wall_pose.push_back(st.R(r, c));
    for (int r = 0; r < 3; ++r) f.wall_pose.push_back(st.t[r]);
  }
  return f;
}

// Z-Y-X angles (roll, pitch, yaw; degrees) of R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d zyx_degrees(const Eigen::Matrix3d& R) {
  constexpr double deg = 180.0 / 3.14159265358979323846;
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0))) * deg;
}

// One probes.csv sampler per probe: its columns and how to fill them from the simulation.
template <int D>
struct ProbeSampler {
  std::vector<std::string> columns;
  std::function<void(const engine::Simulation<D>&, std::vector<double>&)> sample;
};

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    out += c;
  }
  return out + "\"";
}

std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : "null"; }

template <int D>
int run_dimension(const scene::Scene& scene, const RunFlags& flags) {
  namespace fs = std::filesystem;
  // Everything that can fail on input fails here, before the run folder exists.
  scene::Setup<D> setup = scene::build_setup<D>(scene);
  for (const auto& w : setup.warnings) std::fprintf(stderr, "slosh: warning: %s\n", w.c_str());
  const std::size_t n = setup.particles.size();
  const double free_surface_level = setup.free_surface_level;
  const std::vector<scene::WallMesh> meshes = setup.meshes;
  auto wall_index = [&](const std::string& name) {
    for (std::size_t w = 0; w < scene.walls.size(); ++w)
      if (scene.walls[w].name == name) return static_cast<int>(w);
    return -1;
  };
  // Probes (README.md, "Probes"): positions in a wall's frame follow that wall's pose.
  std::vector<ProbeSampler<D>> samplers;
  // Pressure probes whose reading mixed the fluid of both sides of their own face (a probe on a
  // zero-thickness baffle: engine/probes.hpp), with the time of the first such row (s).
  auto both_sides_log = std::make_shared<std::vector<std::pair<std::string, double>>>();
  // A warning during the run starts on a line of its own where the progress line (\r) is shown.
  const bool progress_line = !flags.quiet && isatty(fileno(stderr));
  const double re = setup.model.re, l0 = setup.model.l0;
  auto to_world = [](const engine::Simulation<D>& s, int frame, const Eigen::Vector3d& x) {
    return frame < 0 ? x : s.walls().state(static_cast<std::size_t>(frame)).to_world(x);
  };
  // A pressure probe or wave gauge that no fluid can reach would write NaN in every row: refused
  // before the run, like fluid outside the tank. Reach: the walls' box (with moving walls, the box
  // they sweep over the run: a tank may travel to a world-fixed gauge), widened by the probe's
  // sensing radius.
  const geometry::Aabb walls_box = setup.any_moving ? setup.swept : setup.walls.bounds();
  auto initial_world = [&](int frame, const Eigen::Vector3d& x) {
    return frame < 0 ? x : setup.walls.state(static_cast<std::size_t>(frame)).to_world(x);
  };
  // Whether the segment a-b meets walls_box widened by r (a slab test; 2D ignores z).
  auto segment_meets = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
    geometry::Aabb reach = walls_box;
    reach.min.array() -= r;
    reach.max.array() += r;
    if (D == 2) reach.min.z() = -1.0, reach.max.z() = 1.0;
    double t0 = 0.0, t1 = 1.0;
    for (int ax = 0; ax < 3; ++ax) {
      const double d = b[ax] - a[ax];
      if (d == 0.0) {
        if (a[ax] < reach.min[ax] || a[ax] > reach.max[ax]) return false;
        continue;
      }
      double lo = (reach.min[ax] - a[ax]) / d, hi = (reach.max[ax] - a[ax]) / d;
      if (lo > hi) std::swap(lo, hi);
      t0 = std::max(t0, lo);
      t1 = std::min(t1, hi);
    }
    return t0 <= t1;
  };
  // Whether every closed wall moves as `carrier` does (all at rest for an empty one) and the fluid is
  // a tank's: where a test made at t = 0 about what lies inside a solid holds for the whole run (a
  // vessel's fluid lies outside its solid, where the tank rule would call it covered).
  auto closed_walls_move_with = [&](const std::vector<engine::MotionSpec>& carrier) {
    if (scene.region.kind == engine::FluidRegion::Kind::vessel) return false;
    for (std::size_t k = 0; k < scene.walls.size(); ++k)
      if (setup.walls.is_closed(k) && !same_motion(scene.walls[k].motion, carrier)) return false;
    return true;
  };
  for (const auto& pd : scene.probes) {
    ProbeSampler<D> ps;
    const int frame = pd.frame.empty() ? -1 : wall_index(pd.frame);
    if (pd.kind == "pressure" || pd.kind == "wave_gauge") {
      const double sensing = pd.kind == "pressure" && pd.radius > 0.0 ? pd.radius : re;
      const Eigen::Vector3d a = initial_world(frame, pd.kind == "pressure" ? pd.position : pd.start);
      const Eigen::Vector3d b = initial_world(frame, pd.kind == "pressure" ? pd.position : pd.end);
      // The nearest fluid lies l0/2 inside the walls' box: a probe farther out than its sensing
      // radius less that reads no particle, ever (5 cm past a wall at re = 5.25 cm had passed).
      if (!segment_meets(a, b, sensing - 0.5 * scene.model.l0))
        throw InputError(fmt::format("{}: probe '{}' lies outside the walls, which span ({:.4g}, {:.4g}{}) to ({:.4g}, {:.4g}{}) m: no "
                                     "fluid comes within its sensing radius, so it would read NaN in every row; place it in the tank",
                                     pd.where, pd.name, walls_box.min.x(), walls_box.min.y(), D == 3 ? fmt::format(", {:.4g}", walls_box.min.z()) : "",
                                     walls_box.max.x(), walls_box.max.y(), D == 3 ? fmt::format(", {:.4g}", walls_box.max.z()) : ""));
    }
    if (pd.kind == "pressure") {
      const double radius = pd.radius > 0.0 ? pd.radius : re;
      // A pressure probe sees only the fluid on its side of the walls (engine/probes.hpp): one
      // inside a solid, or outside the tank, deeper than the own-wall tolerance reads NaN in every
      // row. Refused where that holds for the whole run: every closed wall rides with the probe's
      // frame (all at rest for a world probe).
      const bool fixed_relative = closed_walls_move_with(frame < 0 ? std::vector<engine::MotionSpec>{} : scene.walls[static_cast<std::size_t>(frame)].motion);
      const double tolerance = engine::kProbeOwnWallTolerance * l0;
      const Eigen::Vector3d at = initial_world(frame, pd.position);
      if (fixed_relative && !setup.walls.is_inside_tank(engine::from3<D>(at))) {
        std::array<geometry::WallCandidate, 1> near;
        bool on_a_wall = false;
        for (std::size_t k = 0; k < setup.walls.size() && !on_a_wall; ++k) on_a_wall = setup.walls.query_within(k, at, tolerance, near) > 0;
        if (!on_a_wall)
          throw InputError(fmt::format("{}: probe '{}' at ({:.4g}, {:.4g}{}) m lies inside a solid wall or outside the tank, more than "
                                       "{:.3g} m (l0 x {:g}) from any wall's surface: it sees none of the fluid and would read NaN in "
                                       "every row; place it on the wetted surface (within {:.3g} m of it) or in the fluid",
                                       pd.where, pd.name, at.x(), at.y(), D == 3 ? fmt::format(", {:.4g}", at.z()) : "", tolerance,
                                       engine::kProbeOwnWallTolerance, tolerance));
      }
      ps.columns = {pd.name};
      ps.sample = [=, flagged = false](const engine::Simulation<D>& s, std::vector<double>& out) mutable {
        const double near_to = engine::kProbeOwnWallTolerance * s.model().l0;
        bool both_sides = false;
        out.push_back(engine::sample_pressure<D>(s.particles(), engine::from3<D>(to_world(s, frame, pd.position)), radius, &s.walls(),
                                                 near_to, &both_sides));
        if (both_sides && !flagged) {
          flagged = true;
          both_sides_log->emplace_back(pd.name, s.time());
          std::fprintf(stderr, "%sslosh: warning: %s: probe '%s' reads fluid on both sides of the wall face it lies on, from t = %.4g s, so its "
                       "reading mixes the pressure in front of the face with the pressure behind it: the face is a zero-thickness wall "
                       "(a baffle), a wall thinner than %.3g m, or a bend of the wall sharper than the probe's reach; to read one side, "
                       "place the probe on that side, more than %.3g m (l0 x %g) off the face, or give it a smaller radius "
                       "(summary.json: probes_reading_both_sides)\n",
                       progress_line ? "\n" : "", pd.where.c_str(), pd.name.c_str(), s.time(), near_to, near_to,
                       engine::kProbeOwnWallTolerance);
        }
      };
    } else if (pd.kind == "wave_gauge") {
      ps.columns = {pd.name};
      auto scratch = std::make_shared<std::vector<double>>();
      ps.sample = [=](const engine::Simulation<D>& s, std::vector<double>& out) {
        out.push_back(engine::wave_elevation<D>(s.particles(), s.model(), engine::from3<D>(to_world(s, frame, pd.start)),
                                                engine::from3<D>(to_world(s, frame, pd.end)), *scratch));
      };
    } else {
      const int w = wall_index(pd.wall);
      const scene::WallMesh& mesh = meshes[static_cast<std::size_t>(w)];
      auto quad = std::make_shared<engine::WallQuadrature<D>>(
          engine::make_wall_quadrature<D>(mesh.vertices, mesh.faces, engine::kForceQuadratureSpacing * l0));
      engine::limit_to_open_side<D>(*quad, setup.walls.index(static_cast<std::size_t>(w)), re);
      // Sides covered by a solid (the floor under an obstacle) read nothing. The test is made once,
      // at t = 0, so only where every closed wall moves as this wall does (all at rest, say).
      if (closed_walls_move_with(scene.walls[static_cast<std::size_t>(w)].motion))
        engine::mark_covered_sides<D>(*quad, setup.walls, setup.walls.state(static_cast<std::size_t>(w)), engine::kCoveredSideOffset * l0);
      auto grid = std::make_shared<engine::CellGrid<D>>();
      for (const char* c : D == 2 ? std::vector<const char*>{"fx", "fy", "mz"} : std::vector<const char*>{"fx", "fy", "fz", "mx", "my", "mz"})
        ps.columns.push_back(pd.name + "." + c);
      ps.sample = [=](const engine::Simulation<D>& s, std::vector<double>& out) {
        const engine::RigidState& st = s.walls().state(static_cast<std::size_t>(w));
        const engine::WallLoad load = engine::wall_load<D>(s.particles(), s.model(), *quad, st, st.to_world(pd.centre), *grid);
        for (int a = 0; a < D; ++a) out.push_back(load.force[a]);
        if constexpr (D == 2) out.push_back(load.moment.z());
        else for (int a = 0; a < 3; ++a) out.push_back(load.moment[a]);
      };
    }
    samplers.push_back(std::move(ps));
  }
  // The motion of every moving wall: the displacement of its bounding-box centre and its angles.
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    if (scene.walls[w].motion.empty()) continue;
    const geometry::Aabb b = setup.walls.index(w).bounds();
    const Eigen::Vector3d centre = 0.5 * (b.min + b.max);
    ProbeSampler<D> ps;
    const std::string& name = scene.walls[w].name;
    ps.columns = D == 2 ? std::vector<std::string>{name + ".x", name + ".y", name + ".angle_deg"}
                        : std::vector<std::string>{name + ".x", name + ".y", name + ".z", name + ".roll_deg", name + ".pitch_deg", name + ".yaw_deg"};
    ps.sample = [=](const engine::Simulation<D>& s, std::vector<double>& out) {
      const engine::RigidState& st = s.walls().state(w);
      const Eigen::Vector3d d = st.to_world(centre) - centre;
      for (int a = 0; a < D; ++a) out.push_back(d[a]);
      const Eigen::Vector3d ang = zyx_degrees(st.R);
      if constexpr (D == 2) out.push_back(ang.z());
      else for (int a = 0; a < 3; ++a) out.push_back(ang[a]);
    };
    samplers.push_back(std::move(ps));
  }
  const bool any_moving = setup.any_moving;
  const geometry::Aabb swept = setup.swept;
  engine::Simulation<D> sim(std::move(setup.model), std::move(setup.walls), std::move(setup.particles), any_moving ? &swept : nullptr);
  // A pressure probe reads only the fluid it can see (engine/probes.hpp): one buried in a solid
  // sees none of the fluid in its reach and would read NaN, however deep the water over it.
  for (const auto& pd : scene.probes) {
    if (pd.kind != "pressure") continue;
    const int frame = pd.frame.empty() ? -1 : wall_index(pd.frame);
    const engine::Vec<D> at = engine::from3<D>(to_world(sim, frame, pd.position));
    const double radius = pd.radius > 0.0 ? pd.radius : re;
    if (std::isfinite(engine::sample_pressure<D>(sim.particles(), at, radius)) &&
        !std::isfinite(engine::sample_pressure<D>(sim.particles(), at, radius, &sim.walls(), engine::kProbeOwnWallTolerance * l0)))
      std::fprintf(stderr, "slosh: warning: %s: probe '%s' sees none of the fluid within its reach at t = 0: every particle there "
                   "lies behind a wall face more than %.3g m (l0 x %g) from it, so it reads NaN until fluid reaches its side; if it "
                   "should be on a wall, place it on the wetted surface\n",
                   pd.where.c_str(), pd.name.c_str(), engine::kProbeOwnWallTolerance * l0, engine::kProbeOwnWallTolerance);
  }

  std::error_code ec;
  // A run into the folder that holds its scene file (slosh run RUN/scene.toml without --out)
  // would delete that run's outputs and overwrite the scene it is reading.
  if (fs::exists(flags.out_dir, ec) && fs::equivalent(fs::path(scene.path).parent_path().empty() ? "." : fs::path(scene.path).parent_path(),
                                                       flags.out_dir, ec))
    throw InputError(fmt::format("{}: the run folder {} is the scene's own folder; give another with --out", scene.path, flags.out_dir));
  fs::create_directories(flags.out_dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the output folder: {}", flags.out_dir, ec.message()));
  for (const char* stale : {"summary.json", "probes.csv", "frames.h5", "frames.xdmf"}) fs::remove(fs::path(flags.out_dir) / stale, ec);
  // So are the frames rendered from an earlier run here (slosh render and --render write them as
  // render/frame-NNNNNN.png, and frames.mp4): a shorter run would leave the old run's later frames
  // beside its own.
  if (const fs::path rendered = fs::path(flags.out_dir) / "render"; fs::is_directory(rendered, ec))
    for (const auto& entry : fs::directory_iterator(rendered, ec)) {
      const std::string file = entry.path().filename().string();
      if ((file.rfind("frame-", 0) == 0 && entry.path().extension() == ".png") || file == "frames.mp4") fs::remove(entry.path(), ec);
    }
  {
    std::ofstream s(fs::path(flags.out_dir) / "scene.toml");
    s << scene.as_run_text;
  }
  output::FrameWriter frames(flags.out_dir);
  {
    std::vector<output::WallGeometry> geometry;
    for (const auto& m : meshes) geometry.push_back({m.name, m.closed, m.face_size, m.vertices, m.faces});
    frames.write_header(D, l0, geometry);
  }
  std::unique_ptr<render::LiveRenderer> live = flags.render ? std::make_unique<render::LiveRenderer>(flags.out_dir) : nullptr;
  double last_frame_time = -1.0;  // s
  auto write_frame = [&] {
    const output::Frame f = make_frame(sim);
    last_frame_time = sim.time();
    frames.write(f);
    if (live) live->write(f, frames.frames_written() - 1);
  };
  std::vector<std::string> columns;
  for (const auto& ps : samplers) columns.insert(columns.end(), ps.columns.begin(), ps.columns.end());
  output::ProbeWriter probes((fs::path(flags.out_dir) / "probes.csv").string(), columns);

  std::vector<double> values;
  auto sample = [&] {
    values.clear();
    for (const auto& ps : samplers) ps.sample(sim, values);
    probes.write(sim.time(), values);
  };

  g_stop_requested = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  sim.clear_phase_times();  // summary.json's phases sum to at most wall_time_s
  Stopwatch wall;
  double output_seconds = 0.0;
  std::string stop_reason;
  bool output_failed = false;  // a frame or probe row could not be written: the run stops (exit 3)
  try {
    ScopedTimer t(output_seconds);
    write_frame();
    sample();
  } catch (const OutputError& e) {
    stop_reason = e.what();
    output_failed = true;
  }
  double next_frame = scene.frame_interval, next_probe = scene.probe_interval;
  std::size_t next_extra = 0;  // into scene.frame_times
  while (next_extra < scene.frame_times.size() && scene.frame_times[next_extra] <= kTimeSlack) ++next_extra;
  long long ppe_iter_sum = 0;
  int ppe_iter_max = 0, ppe_failures = 0;
  double ppe_residual_max = 0.0, ppe_residual_sum = 0.0, dt_min = 1e300, dt_max_seen = 0.0;
  std::size_t lost = 0, nonfinite = 0, fallbacks_max = 0, rebuilds = 0, ppe_retries = 0;
  engine::GuardStats guard;
  std::size_t bound_count[4] = {0, 0, 0, 0};
  double last_progress = 0.0;
  const bool tty = isatty(fileno(stderr));

  // A step no longer than the probe and frame intervals: each interval gets its sample and frame.
  const double output_step = std::min(scene.probe_interval, scene.frame_interval);
  while (!output_failed && sim.time() < scene.end_time - kTimeSlack) {
    if (g_stop_requested) { stop_reason = "interrupted by a signal"; break; }
    const engine::StepReport r = sim.step(output_step);
    if (r.collapsed) {  // the step was refused: nothing of it goes into the statistics
      stop_reason = r.problem;
      break;
    }
    if (flags.trace) std::fprintf(stderr, "TRACE t=%.6f dt=%.3g surf=%zu it=%d coll=%zu fb=%zu guard=%zu/%zu\n", sim.time(), r.dt, r.surface_particles, r.ppe.iterations, r.collisions, r.gradient_fallbacks, r.guard.crossings_stopped, r.guard.pushed_out);
    ppe_iter_sum += r.ppe.iterations;
    ppe_iter_max = std::max(ppe_iter_max, r.ppe.iterations);
    ppe_residual_max = std::max(ppe_residual_max, r.ppe.residual);
    ppe_residual_sum += r.ppe.residual;
    if (!r.ppe.converged) ++ppe_failures;
    dt_min = std::min(dt_min, r.dt);
    dt_max_seen = std::max(dt_max_seen, r.dt);
    ++bound_count[static_cast<int>(r.bound)];
    guard.crossings_stopped += r.guard.crossings_stopped;
    guard.pushed_out += r.guard.pushed_out;
    guard.reverted += r.guard.reverted;
    fallbacks_max = std::max(fallbacks_max, r.gradient_fallbacks);
    rebuilds += r.list_rebuilt ? 1 : 0;
    ppe_retries += r.ppe.retried ? 1 : 0;
    if (r.lost > 0 || r.nonfinite > 0) {
      lost = r.lost;
      nonfinite = r.nonfinite;
      stop_reason = r.problem;
      break;
    }
    try {
      ScopedTimer t(output_seconds);
      if (sim.time() >= next_probe - kTimeSlack) {
        sample();
        while (next_probe <= sim.time() + kTimeSlack) next_probe += scene.probe_interval;
      }
      const bool extra = next_extra < scene.frame_times.size() && sim.time() >= scene.frame_times[next_extra] - kTimeSlack;
      if (sim.time() >= next_frame - kTimeSlack || extra) {
        write_frame();
        while (next_frame <= sim.time() + kTimeSlack) next_frame += scene.frame_interval;
        while (next_extra < scene.frame_times.size() && scene.frame_times[next_extra] <= sim.time() + kTimeSlack) ++next_extra;
      }
    } catch (const OutputError& e) {
      stop_reason = e.what();
      output_failed = true;
      break;
    }
    const double elapsed = wall.seconds();
    if (!flags.quiet && elapsed - last_progress >= (tty ? 0.5 : 10.0)) {
      last_progress = elapsed;
      const double rate = sim.steps() / elapsed;
      const double eta = elapsed * (scene.end_time - sim.time()) / std::max(sim.time(), 1e-12);
      std::fprintf(stderr, "%st = %.4f / %.4f s  step %zu  %.1f steps/s  %.3g particle-steps/s  PPE %d it  ETA %.0f s%s",
                   tty ? "\r" : "", sim.time(), scene.end_time, sim.steps(), rate, rate * double(n), r.ppe.iterations, eta,
                   tty ? "   " : "\n");
    }
  }
  bool completed = stop_reason.empty() && sim.time() >= scene.end_time - kTimeSlack;
  // An output failure at the end is added after the reason the run stopped for (a signal, a
  // collapse), which stays first.
  auto add_reason = [&](const char* why) { stop_reason = stop_reason.empty() ? std::string(why) : stop_reason + "; then " + why; };
  // The last state is always a frame: a stopped run's for inspection, and a completed run's whose
  // end time falls between two frame times (its end state would otherwise be missing).
  if (!output_failed && frames.frames_written() > 0 && (!completed || last_frame_time < sim.time() - kTimeSlack)) {
    try {
      ScopedTimer t(output_seconds);
      write_frame();
    } catch (const OutputError& e) {
      add_reason(e.what());
      completed = false;
    }
  }
  // Every complete frame into frames.xdmf (the writer spaces its rewrites out), after a failed
  // frame too: the frames before it are complete.
  try {
    ScopedTimer t(output_seconds);
    frames.finish();
  } catch (const OutputError& e) {
    add_reason(e.what());
    completed = false;
  }
  const double wall_time = wall.seconds();
  if (!flags.quiet && tty) std::fprintf(stderr, "\n");

  const engine::PhaseTimes& pt = sim.phase_times();
  const double steps = static_cast<double>(std::max<std::size_t>(sim.steps(), 1));
  std::ofstream js(fs::path(flags.out_dir) / "summary.json");
  js << "{\n";
  auto field = [&](const char* key, const std::string& value, bool last = false) {
    js << "  " << json_string(key) << ": " << value << (last ? "\n" : ",\n");
  };
  field("scene", json_string(scene.name));
  field("slosh_version", json_string(version()));  // the build that made the run: version and commit
  field("dimension", std::to_string(D));
  field("wall_model", json_string(scene.model.wall_model));
  field("moving_walls", any_moving ? "true" : "false");
  field("stamp", json_string(scene.model.stamp));
  field("l0", json_number(scene.model.l0));
  field("particles", std::to_string(n));
  field("steps", std::to_string(sim.steps()));
  field("simulated_time_s", json_number(sim.time()));
  field("end_time_s", json_number(scene.end_time));
  field("wall_time_s", json_number(wall_time));
  field("us_per_particle_step", json_number(1e6 * wall_time / (steps * double(std::max<std::size_t>(n, 1)))));
  field("threads", std::to_string(thread_count()));
  field("particles_lost", std::to_string(lost));
  field("nonfinite_particles", std::to_string(nonfinite));
  field("ppe_iterations_mean", json_number(double(ppe_iter_sum) / steps));
  field("ppe_iterations_max", std::to_string(ppe_iter_max));
  field("ppe_residual_mean", json_number(ppe_residual_sum / steps));
  field("ppe_residual_max", json_number(ppe_residual_max));
  field("ppe_not_converged_steps", std::to_string(ppe_failures));
  field("ppe_retried_steps", std::to_string(ppe_retries));
  field("dt_min_s", json_number(sim.steps() ? dt_min : 0.0));
  field("dt_max_s", json_number(dt_max_seen));
  field("dt_bound_steps", fmt::format("{{\"courant\": {}, \"maximum\": {}, \"viscous\": {}, \"output\": {}}}", bound_count[0], bound_count[1], bound_count[2], bound_count[3]));
  field("initial_pressure", json_string(scene.initial_pressure == engine::InitialPressure::hydrostatic ? "hydrostatic" : "zero"));
  field("free_surface_level_m", json_number(free_surface_level));
  field("guard", fmt::format("{{\"crossings_stopped\": {}, \"pushed_out\": {}, \"reverted\": {}}}", guard.crossings_stopped, guard.pushed_out, guard.reverted));
  field("gradient_fallbacks_max", std::to_string(fallbacks_max));
  field("neighbour_list_rebuilds", std::to_string(rebuilds));
  field("wall_queries", std::to_string(sim.wall_query_totals().queries));
  field("wall_queries_skipped", std::to_string(sim.wall_query_totals().skipped));
  field("wall_queries_reused", std::to_string(sim.wall_query_totals().reused));
  field("phase_seconds", fmt::format("{{\"reorder\": {}, \"neighbours\": {}, \"wall_queries\": {}, \"wall_terms\": {}, \"explicit\": {}, \"collision\": {}, "
                                     "\"operators\": {}, \"ppe_assembly\": {}, \"ppe_setup\": {}, \"ppe_solve\": {}, \"correction\": {}, \"guard\": {}, "
                                     "\"checks\": {}, \"output\": {}}}",
                                     json_number(pt.reorder), json_number(pt.neighbours), json_number(pt.wall_queries), json_number(pt.wall_terms),
                                     json_number(pt.explicit_terms), json_number(pt.collision), json_number(pt.operators),
                                     json_number(pt.ppe_assembly), json_number(pt.ppe_setup), json_number(pt.ppe_solve), json_number(pt.correction),
                                     json_number(pt.guard), json_number(pt.checks), json_number(output_seconds)));
  {
    std::string log = "{";
    for (std::size_t k = 0; k < both_sides_log->size(); ++k)
      log += fmt::format("{}{}: {}", k ? ", " : "", json_string((*both_sides_log)[k].first), json_number((*both_sides_log)[k].second));
    field("probes_reading_both_sides", log + "}");
  }
  field("frames", std::to_string(frames.frames_written()));
  field("stop_reason", json_string(stop_reason));
  field("completed", completed ? "true" : "false", true);
  js << "}\n";
  js.close();
  if (!js) {
    std::fprintf(stderr, "slosh: %s/summary.json could not be written (is the disk full?)\n", flags.out_dir.c_str());
    if (completed) return 3;
  }

  if (!flags.quiet)
    std::fprintf(stderr, "%s: %zu particles, %zu steps, %.1f s wall, %.3g us/particle-step, PPE %.1f it mean, %zu lost -> %s\n",
                 completed ? "completed" : "stopped", n, sim.steps(), wall_time, 1e6 * wall_time / (steps * double(n)),
                 double(ppe_iter_sum) / steps, lost, flags.out_dir.c_str());
  // Steps whose pressure solve stopped short of its tolerance carry pressures that are not the
  // method's: said even with --quiet (a warning, as the scene's own), with the worst residual.
  if (ppe_failures > 0)
    std::fprintf(stderr, "slosh: warning: the pressure solve did not reach its tolerance (model.ppe_tolerance = %g) in %d of %zu steps "
                 "(largest residual %.3g): those steps' pressures are approximate; raise model.ppe_max_iterations (now %d), or look "
                 "for a blown-up state\n",
                 scene.model.ppe_tolerance, ppe_failures, sim.steps(), ppe_residual_max, scene.model.ppe_max_iterations);
  if (!completed) {
    std::fprintf(stderr, "slosh: run stopped early: %s\n", stop_reason.c_str());
    return 3;
  }
  return 0;
}

}  // namespace

int run_scene(const scene::Scene& scene, const RunFlags& flags) {
  return scene.dimension == 2 ? run_dimension<2>(scene, flags) : run_dimension<3>(scene, flags);
}

}  // namespace slosh::app
