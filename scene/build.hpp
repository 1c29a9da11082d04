#pragma once
// Turns a Scene into engine objects: walls, seeded particles, the compiled model.
#include "engine/simulation.hpp"
#include "scene/scene.hpp"

namespace slosh::scene {

// The shortest step cap a scene may give (model.courant's C l0 / sqrt(2 g H), simulation.dt_max, an
// output interval), as a fraction of the crossing time l0 / sqrt(2 g H): build_setup refuses
// shorter ones (build.cpp says why). 0.05 is a quarter of the default Courant step (C = 0.2).
inline constexpr double kShortestStepOfCrossing = 0.05;

// A wall's sinusoidal motion caps the step at its period over this many steps, so a fast shaker is
// followed rather than sampled a few times a period (a 1 ms period at steps of 3 ms ran to the end,
// exit 0, on a motion it never saw). 20 steps a period keep a second-order integrator's phase error,
// (2 pi / 20)^2 / 24, under half a percent a period. A cap this gives below the shortest step
// (kShortestStepOfCrossing) is refused, naming the motion.
inline constexpr double kStepsPerMotionPeriod = 20.0;

// The largest gravity a scene may give, m/s^2 (about 1,000 g). Centrifuge tests of tanks run at up
// to a few hundred g; beyond that the number is a typing slip, and at 1e300 the direction's
// normalisation overflowed (|g|^2 = inf), so the messages that quote heights along gravity read 0 m.
inline constexpr double kLargestGravity = 1e4;

// A wall's polygons in its body frame, kept for the run folder (rendering) and the force probes.
struct WallMesh {
  std::string name;
  bool closed = true;
  int face_size = 3;             // 3: triangles (3D); 2: segments (2D)
  std::vector<double> vertices;  // m, V x 3 (z = 0 in 2D)
  std::vector<int> faces;        // F x face_size vertex indices
};

template <int D>
struct Setup {
  engine::Model<D> model;
  engine::WallSet<D> walls;
  engine::ParticleSet<D> particles;
  double free_surface_level = 0;  // m, along -gravity
  std::vector<std::string> warnings;  // mesh-check warnings on the walls, one line each
  std::vector<WallMesh> meshes;       // one per wall, in scene order
  bool any_moving = false;
  geometry::Aabb swept;               // m, the box the moving walls sweep over [0, end_time]
};

// Throws InputError naming the wall or region at fault.
template <int D>
Setup<D> build_setup(const Scene& scene);

}  // namespace slosh::scene
