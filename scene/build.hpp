#pragma once
// Turns a Scene into engine objects: walls, seeded particles, the compiled model.
#include "engine/simulation.hpp"
#include "scene/scene.hpp"

namespace slosh::scene {

template <int D>
struct Setup {
  engine::Model<D> model;
  engine::WallSet<D> walls;
  engine::ParticleSet<D> particles;
  double free_surface_level = 0;  // m, along -gravity
  std::vector<std::string> warnings;  // mesh-check warnings on the walls, one line each
};

// Throws InputError naming the wall or region at fault.
template <int D>
Setup<D> build_setup(const Scene& scene);

}  // namespace slosh::scene
