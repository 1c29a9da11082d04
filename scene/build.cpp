#include "scene/build.hpp"

#include "core/error.hpp"
#include "geometry/mesh.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/wall_index.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

namespace slosh::scene {

template <int D>
Setup<D> build_setup(const Scene& scene) {
  using engine::Vec;
  // Where a message points: the place a key was given (file:line or --set KEY), else the scene file.
  auto place = [&](const std::string& where) -> const std::string& { return where.empty() ? scene.path : where; };
  Setup<D> setup;
  for (const WallSpec& w : scene.walls) {
    try {
      if constexpr (D == 2) {
        geometry::Polyline2D lines = w.shape == "box" ? geometry::make_rectangle(w.min.head<2>(), w.max.head<2>())
                                                      : geometry::make_polygon(w.vertices, w.is_closed);
        const bool closed = lines.is_closed;
        WallMesh mesh{w.name, closed, 2, {}, {}};
        for (const auto& v : lines.vertices) mesh.vertices.insert(mesh.vertices.end(), {v.x(), v.y(), 0.0});
        for (const auto& sgm : lines.segments) mesh.faces.insert(mesh.faces.end(), {sgm[0], sgm[1]});
        setup.meshes.push_back(std::move(mesh));
        setup.walls.add(w.name, geometry::make_segment_index(std::move(lines)), closed);
      } else {
        geometry::TriangleMesh mesh = w.shape == "box"     ? geometry::make_box(w.min, w.max)
                                      : w.shape == "prism" ? geometry::make_prism(w.vertices, w.y0, w.y1)
                                                           : geometry::load_mesh(w.file, w.scale);
        if (w.shape == "mesh") {
          // The same checks as `slosh check-mesh`: a tank that cannot hold fluid is refused.
          geometry::MeshCheckOptions checks;
          checks.open_wall = !w.is_closed;  // a baffle's rim is no hole (and its warning would say to declare it open)
          const geometry::MeshReport report = geometry::check_mesh(mesh, checks, false);
          for (const auto& f : report.findings) {
            if (f.severity == geometry::Verdict::unusable && w.is_closed)
              throw InputError(fmt::format("{} ({}); {}. Run slosh check-mesh {} for the full report", f.what, w.file, f.action, w.file));
            if (f.severity != geometry::Verdict::usable && f.what.find("extent") == std::string::npos)
              setup.warnings.push_back(fmt::format("wall '{}': {}; {}", w.name, f.what, f.action));
          }
        }
        WallMesh kept{w.name, w.is_closed, 3, {}, {}};
        for (const auto& v : mesh.vertices) kept.vertices.insert(kept.vertices.end(), {v.x(), v.y(), v.z()});
        for (const auto& t : mesh.triangles) kept.faces.insert(kept.faces.end(), {t[0], t[1], t[2]});
        setup.meshes.push_back(std::move(kept));
        setup.walls.add(w.name, geometry::make_triangle_index(std::move(mesh)), w.is_closed);
      }
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: wall '{}': {}", w.where, w.name, e.what()));
    }
  }
  // One tank: the first closed wall. Later closed walls are solid bodies in it (no fluid inside,
  // engine/walls.cpp is_inside_tank); one beside the tank, or through its walls, is almost
  // always a modelling mistake (a second tank gets no fluid), so it is named. Judged on the walls'
  // boxes at rest in their body frames, as given.
  {
    int tank = -1;
    for (std::size_t k = 0; k < scene.walls.size(); ++k) {
      if (!scene.walls[k].is_closed) continue;
      if (tank < 0) { tank = static_cast<int>(k); continue; }
      const geometry::Aabb t = setup.walls.index(static_cast<std::size_t>(tank)).bounds(), b = setup.walls.index(k).bounds();
      bool inside = true, apart = false;
      for (int a = 0; a < D; ++a) {
        inside = inside && b.min[a] >= t.min[a] && b.max[a] <= t.max[a];
        apart = apart || b.min[a] >= t.max[a] || b.max[a] <= t.min[a];
      }
      if (!inside)
        setup.warnings.push_back(fmt::format("{}: wall '{}' is closed and {} the tank '{}' (the first closed wall): a scene has one tank, "
                                             "and a later closed wall is a solid body inside it, which holds no fluid{}",
                                             scene.walls[k].where, scene.walls[k].name, apart ? "lies beside" : "reaches through the walls of",
                                             scene.walls[tank].name, apart ? "; run the second tank as its own scene" : ""));
    }
  }
  // Motions: the walls take their pose at t = 0 before the fluid is seeded in it.
  // Out of a 2D scene's plane beyond round-off (m, and the z axis's turn in radians).
  constexpr double kPlaneTolerance = 1e-12;
  for (std::size_t k = 0; k < scene.walls.size(); ++k) {
    const WallSpec& w = scene.walls[k];
    if (w.motion.empty()) continue;
    setup.walls.set_motion(k, engine::make_motion_chain(w.motion));
    setup.any_moving = true;
  }
  // A record shorter than the run holds its last pose from its end on: the tank stops dead,
  // which a user reading the probes would not expect without a word.
  for (const WallSpec& w : scene.walls)
    for (const engine::MotionSpec& m : w.motion) {
      if (m.kind != "tabulated") continue;
      const engine::MotionTable table = engine::read_motion_table(m.file);
      const double ends = m.start + table.time.back();
      if (ends < scene.end_time)
        setup.warnings.push_back(fmt::format("{}: wall '{}': the motion record {} ends at t = {:.4g} s, before end_time = {:.4g} s; from "
                                             "then on the wall holds its last pose (and stops at once)",
                                             m.where, w.name, m.file, ends, scene.end_time));
    }
  if (setup.any_moving) {
    // The swept box: every wall's bounds at kSweepSamples times over the run, widened by the
    // largest move between two samples.
    constexpr int kSweepSamples = 2000;
    std::vector<engine::RigidState> last(scene.walls.size());
    double step_move = 0.0;
    for (int s = 0; s <= kSweepSamples; ++s) {
      const double t = scene.end_time * s / kSweepSamples;
      for (std::size_t k = 0; k < scene.walls.size(); ++k) {
        if (scene.walls[k].motion.empty()) continue;
        const engine::RigidState st = engine::make_motion_chain(scene.walls[k].motion)->state(t);
        // A 2D scene lives in the xy plane: its motions move in x and y and turn about z. A roll,
        // pitch or z column of a record (or an axis off z) would move the walls out of the plane
        // the particles stay in, and the run blows up.
        if (D == 2 && (std::abs(st.t.z()) > kPlaneTolerance || (st.R.col(2) - Eigen::Vector3d::UnitZ()).norm() > kPlaneTolerance))
          throw InputError(fmt::format("{}: wall '{}': its motion leaves the xy plane of a 2D scene at t = {:.4g} s (z {:.3g} m, z axis "
                                       "turned by {:.3g} degrees); in 2D a motion moves in x and y and turns about z (a record's z, "
                                       "roll and pitch columns must be 0)",
                                       scene.walls[k].where, scene.walls[k].name, t, st.t.z(),
                                       std::acos(std::clamp(st.R(2, 2), -1.0, 1.0)) * 180.0 / M_PI));
        const geometry::Aabb b = setup.walls.index(k).bounds();
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3d x = b.corner(c);
          setup.swept.extend(st.to_world(x));
          if (s > 0) step_move = std::max(step_move, (st.to_world(x) - last[k].to_world(x)).norm());
        }
        last[k] = st;
      }
    }
    setup.swept.extend(setup.swept.min - Eigen::Vector3d::Constant(step_move));
    setup.swept.extend(setup.swept.max + Eigen::Vector3d::Constant(step_move));
  }
  const Vec<D> gravity = engine::from3<D>(scene.gravity);
  if (!(gravity.norm() > 0.0))
    throw InputError(fmt::format("{}: simulation.gravity must not be zero (it sets the hydrostatic reference)",
                                 place(scene.gravity_where)));
  if (!(gravity.stableNorm() <= kLargestGravity))
    throw InputError(fmt::format("{}: simulation.gravity has magnitude {:.3g} m/s^2, more than {:.0f} m/s^2 (about 1,000 g): give it in "
                                 "m/s^2 (Earth's is [0, -9.81] in 2D, [0, 0, -9.81] in 3D)",
                                 place(scene.gravity_where), gravity.stableNorm(), kLargestGravity));
  const Vec<D> up = -gravity.normalized();
  std::vector<Vec<D>> points;
  engine::FluidRegion region = scene.region;
  if (!scene.region_slope_origin_set) {
    const geometry::Aabb b = setup.walls.bounds();
    region.slope_origin = 0.5 * (b.min.x() + b.max.x());
  }
  try {
    points = engine::seed_fluid<D>(setup.walls, region, scene.model.l0, up, scene.model.seed_packing, setup.free_surface_level);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", scene.path, e.what()));
  }
  // A flat fill is seeded in whole rows: its level as seeded sets the initial pressure and the
  // reports (engine/seeding.cpp). A rounding of more than a quarter spacing is said: the fluid's
  // mass differs from the asked fill's by that layer (0.15 m at l0 = 0.02 m: 0.16 m, 6.7 % more).
  constexpr double kLevelRoundingWarning = 0.25;  // of l0
  if (region.kind != engine::FluidRegion::Kind::box && region.surface_slope == 0.0) {
    if (std::abs(setup.free_surface_level - region.fill_height) > kLevelRoundingWarning * scene.model.l0)
      setup.warnings.push_back(fmt::format("{}: fluid.region.fill_height = {} m is not a whole number of particle rows at l0 = {} m: the "
                                           "fluid is seeded to {:.4g} m, and the run starts from that level (give a fill height that is, "
                                           "or a finer l0)",
                                           place(scene.fill_height_where), region.fill_height, scene.model.l0, setup.free_surface_level));
    region.fill_height = setup.free_surface_level;
  }
  double lowest = 1e300;
  for (const Vec<D>& p : points) lowest = std::min(lowest, up.dot(p));
  const double height = setup.free_surface_level - (lowest - 0.5 * scene.model.l0);
  setup.model = engine::compile_model<D>(scene.model, scene.fluid, gravity, height);
  // A dt_max above the gravity-wave step cannot raise the step (engine/model.cpp says why): say so,
  // rather than let the scene seem to run with the step it asked for.
  if (scene.model.dt_max > setup.model.dt_gravity_wave)
    setup.warnings.push_back(fmt::format("{}: simulation.dt_max = {} s is above the stable step C l0 / sqrt(2 g H) = {:.3g} s (l0 = {} m, "
                                         "fluid height {:.3g} m); the step stays at or below that bound (model.courant scales it)",
                                         place(scene.dt_max_where), scene.model.dt_max,
                                         setup.model.dt_gravity_wave, scene.model.l0, height));
  // A sinusoidal wall motion caps the step at period / kStepsPerMotionPeriod (build.hpp says why);
  // the cap is refused below if it is too short.
  struct MotionCap {
    std::string where, kind;
    double period;
    double cap() const { return period / kStepsPerMotionPeriod; }
  };
  std::vector<MotionCap> motion_caps;
  for (const auto& w : scene.walls)
    for (const engine::MotionSpec& m : w.motion)
      // One that never moves the tank (no amplitude, or starting after the run ends) caps nothing.
      if (m.kind.rfind("sinusoidal", 0) == 0 && m.period > 0.0 && m.amplitude != 0.0 && m.start < scene.end_time) {
        motion_caps.push_back({m.period_where.empty() ? m.where : m.period_where, m.kind, m.period});
        setup.model.dt_max = std::min(setup.model.dt_max, motion_caps.back().cap());
      }
  {
    // The step is capped by C l0 / sqrt(2 g H), by dt_max, by a wall's sinusoid and by the output intervals (every
    // interval gets its row and frame). Far below the crossing time l0 / sqrt(2 g H) the pressure
    // equation goes wrong: its sources scale as 1/dt and 1/dt^2, and a 2D tank at rest (l0 = 0.01 m,
    // crossing time 3.6e-3 s, C = 0.2) was sound with the step at 0.05 of it over 0.5 s, read 0 Pa on
    // its floor once at 0.029, blew up (every pressure 0, the fluid at metres a second) at 0.014 and
    // below, with either reference packing, and a 0.3 s reference ramp did not save it; so did
    // model.courant = 0.01 (docs/validation.md, session 21). Such a cap is refused.
    // Measured against the crossing time l0 / sqrt(2 g H), not against the Courant step, so that
    // model.courant cannot move the bound: it is a cap of its own (C times the crossing time).
    const double crossing = setup.model.dt_gravity_wave / scene.model.courant;
    const double shortest = kShortestStepOfCrossing * crossing;
    // Refuses the cap `what` = `value`, `fraction` of the crossing time; `remedy` says what to give.
    auto refuse = [&](const std::string& where, const std::string& what, const std::string& value, double fraction,
                      const std::string& remedy) {
      throw InputError(fmt::format("{}: {} = {} caps the time step at {:.2g} of the time l0 / sqrt(2 g H) = {:.3g} s a particle at "
                                   "the free-fall speed takes to cross a spacing (l0 = {} m, fluid height {:.3g} m): below {} of it "
                                   "the pressure solve blows a resting tank up. Give {}",
                                   place(where), what, value, fraction, crossing, scene.model.l0, height,
                                   kShortestStepOfCrossing, remedy));
    };
    const std::string finer = fmt::format("a cap of at least {:.3g} s, or a finer l0 (the crossing time shrinks with it)", shortest);
    auto refuse_time = [&](const std::string& where, const char* key, double cap) {
      if (cap < shortest) refuse(where, key, fmt::format("{:.3g} s", cap), cap / crossing, finer);
    };
    // The Courant number is compared as itself: C times the crossing time, divided back, could land
    // an ulp under the bound and refuse C = kShortestStepOfCrossing itself.
    if (scene.model.courant < kShortestStepOfCrossing)
      refuse(scene.courant_where, "model.courant", fmt::format("{:.3g}", scene.model.courant), scene.model.courant,
             fmt::format("a Courant number of at least {}", kShortestStepOfCrossing));
    // The explicit viscous term caps the step at viscous_dt_ratio l0^2 / nu: a short step however it
    // comes (a very viscous fluid at a fine l0, or a small ratio).
    if (scene.model.viscosity && scene.fluid.kinematic_viscosity > 0.0) {
      const double viscous = scene.model.viscous_dt_ratio * scene.model.l0 * scene.model.l0 / scene.fluid.kinematic_viscosity;
      if (viscous < shortest)
        refuse(scene.path, "the viscous step model.viscous_dt_ratio l0^2 / fluid.viscosity",
               fmt::format("{} x ({} m)^2 / {} m^2/s = {:.3g} s", scene.model.viscous_dt_ratio, scene.model.l0,
                           scene.fluid.kinematic_viscosity, viscous),
               viscous / crossing,
               "a larger model.viscous_dt_ratio (0.125 is the explicit diffusion limit) or l0, or a smaller viscosity");
    }
    if (scene.model.dt_max > 0.0) refuse_time(scene.dt_max_where, "simulation.dt_max", scene.model.dt_max);
    for (const MotionCap& m : motion_caps)
      if (m.cap() < shortest)
        refuse(m.where, fmt::format("motion '{}': its period / {:.0f} steps", m.kind, kStepsPerMotionPeriod),
               fmt::format("{:.3g} s / {:.0f} = {:.3g} s", m.period, kStepsPerMotionPeriod, m.cap()), m.cap() / crossing,
               fmt::format("a period of at least {:.3g} s, or a finer l0 (the crossing time shrinks with it)",
                           kStepsPerMotionPeriod * shortest));
    refuse_time(scene.probe_interval_where, "output.probe_interval", scene.probe_interval);
    refuse_time(scene.frame_interval_where, "output.frame_interval", scene.frame_interval);
  }
  {
    // The run ends at its first step past end_time, at most one step (dt_max) beyond it: a frame
    // time later than that gets no frame.
    std::vector<double> late;
    for (double t : scene.frame_times)
      if (t > scene.end_time + setup.model.dt_max) late.push_back(t);
    if (!late.empty())
      setup.warnings.push_back(fmt::format("{}: output.frame_times after end_time = {} s get no frame: {} s",
                                           place(scene.frame_times_where), scene.end_time,
                                           fmt::join(late, ", ")));
  }
  // Fewer particles than one full kernel neighbourhood (N0 + 1: 13 in 2D, 33 in 3D at re = 2.1
  // l0) is no continuum: no particle has its full support, so the pressures and loads say
  // little. Such a run is allowed (a smoke test), with a word.
  if (static_cast<double>(points.size()) < setup.model.count0 + 1.0)
    setup.warnings.push_back(fmt::format("{}: only {} fluid particles at l0 = {} m, fewer than one particle's neighbourhood ({:.0f}): "
                                         "too coarse for its pressures and loads to mean much; lower simulation.l0",
                                         scene.path, points.size(), scene.model.l0, setup.model.count0 + 1.0));
  setup.particles.resize(points.size());
  const double rho_g = scene.fluid.density * gravity.norm();
  for (std::size_t i = 0; i < points.size(); ++i) {
    setup.particles.position[i] = points[i];
    const double level = region.kind != engine::FluidRegion::Kind::box ? region.level_at(points[i][0]) : setup.free_surface_level;
    setup.particles.pressure[i] = scene.initial_pressure == engine::InitialPressure::hydrostatic
                                      ? std::max(0.0, rho_g * (level - up.dot(points[i])))
                                      : 0.0;
  }
  // Initial velocity: rigidly with the tank that holds the fluid: the closed wall containing the
  // particle, else (an open vessel such as a glass) the only moving wall.
  if (scene.initial_velocity_from_tank && setup.any_moving) {
    int only_moving = -1, moving = 0;
    for (std::size_t w = 0; w < scene.walls.size(); ++w)
      if (!scene.walls[w].motion.empty()) { only_moving = static_cast<int>(w); ++moving; }
    for (std::size_t i = 0; i < points.size(); ++i) {
      int holder = moving == 1 ? only_moving : -1;
      for (std::size_t w = 0; w < scene.walls.size(); ++w)
        if (setup.walls.is_closed(w) && setup.walls.index(w).contains(setup.walls.state(w).to_body(engine::to3<D>(points[i])))) {
          holder = static_cast<int>(w);
          break;
        }
      if (holder >= 0) setup.particles.velocity[i] = setup.walls.velocity(static_cast<std::size_t>(holder), points[i]);
    }
  }
  return setup;
}

template Setup<2> build_setup<2>(const Scene&);
template Setup<3> build_setup<3>(const Scene&);

}  // namespace slosh::scene
