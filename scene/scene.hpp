#pragma once
// A scene file (TOML, SI units) compiled into the engine's option structs. Every key is checked:
// an unknown key, a wrong type, a missing required key or a missing file is an InputError that
// names the file, the line and the key. See README.md for the format.
#include "engine/motion.hpp"
#include "engine/options.hpp"
#include "engine/probes.hpp"
#include "engine/seeding.hpp"

#include <string>
#include <vector>

namespace slosh::scene {

constexpr int kFormatVersion = 1;

struct WallSpec {
  std::string name;
  std::string shape;  // "box", "polygon", "prism", "mesh"
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();  // box, m
  std::vector<Eigen::Vector2d> vertices;  // polygon (xy) or prism section (xz), m
  bool is_closed = true;                  // polygon: closed loop enclosing fluid
  double y0 = 0.0, y1 = 0.0;              // prism extent along y, m
  std::string file;                       // mesh, resolved against the scene's folder
  double scale = 1.0;                     // mesh units -> m
  std::vector<engine::MotionSpec> motion;  // applied in order, the first to the body; empty = at rest
  std::string where;                      // "file:line" for messages
};

struct Scene {
  std::string path;
  std::string name;
  int dimension = 2;
  engine::ModelOptions model;
  engine::FluidOptions fluid;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, -9.81, 0.0);  // m/s^2 (z ignored in 2D)
  engine::FluidRegion region;
  engine::InitialPressure initial_pressure = engine::InitialPressure::hydrostatic;
  // The fluid starts moving rigidly with the tank that holds it (what an impulsive start leaves
  // behind, and exact for a tank in uniform motion); false: at rest.
  bool initial_velocity_from_tank = true;
  bool region_slope_origin_set = false;  // else the slope pivots about the walls' centre
  std::string region_vessel, region_where;  // vessel region: the wall's name and where it was given
  double end_time = 1.0;        // s
  double frame_interval = 0.1;  // s between HDF5 frames
  std::vector<double> frame_times;  // s, extra frames at these times (the first step at or past each), sorted
  double probe_interval = 0.01;  // s between probe rows
  // Where simulation.dt_max, fluid.region.fill_height and output.frame_times were given (file:line
  // or --set; empty when not), for the warnings made after parsing.
  std::string dt_max_where, gravity_where, fill_height_where, frame_times_where, frame_interval_where, probe_interval_where, courant_where;
  std::vector<WallSpec> walls;
  std::vector<engine::ProbeDefinition> probes;
  std::vector<std::string> overrides;  // the --set arguments applied, in order
  std::string source_text;             // the scene file as read
  // The scene as run, in TOML that `slosh run` and `slosh render` read back as is: the overrides
  // applied, file paths made absolute (the run folder is elsewhere), then the file as written, as
  // comments. The run folder's scene.toml.
  std::string as_run_text;
};

// overrides: "dotted.key=value" with a TOML value (numbers, strings in quotes, arrays).
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace slosh::scene
