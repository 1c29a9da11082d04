#pragma once
// The immutable Model (STYLE.md, point 1): constants compiled once from the options.
#include "engine/options.hpp"
#include "engine/types.hpp"

namespace slosh::engine {

template <int D>
struct Model {
  ModelOptions options;
  FluidOptions fluid;
  Vec<D> gravity;        // m/s^2
  double l0 = 0;         // m
  double re = 0;         // m, effective radius
  double list_radius = 0;  // m, neighbour-list radius re + skin
  double n0 = 0;         // particle number density of a full lattice (eq. 5), of the reference packing
  double seed_n0 = 0;    // the same of the packing the fluid is seeded on
  // The number density the PPE's source (eq. 12) holds the fluid at this step: it moves from
  // seed_n0 to n0 over options.reference_ramp_time (Simulation::step), so that a seed denser than
  // the reference is not squeezed out in one step.
  double source_n0 = 0;
  double count0 = 0;     // N0, neighbour count of a full lattice (eq. 20)
  double lambda = 0;     // m^2, eq. 9 on the full lattice
  double surface_asymmetry0 = 0;  // m, |sum r_ij w_ij| of a particle on a flat free surface of the lattice
  double laplacian_scale = 0;  // 2d / (lambda n0), 1/m^2
  double surface_density = 0;  // number density at a flat lattice surface, l0/2 above the top row (lateral mean)
  double dt_max = 0;     // s
  // s, C l0 / sqrt(2 g H): the step of the fastest speed a tank's gravity wave reaches, whatever
  // the scene's own dt_max. The collapsed-step test (kCollapsedDtRatio) is measured against it.
  double dt_gravity_wave = 0;
  double av_sound_speed = 0;  // m/s
  double fluid_height = 0;    // m, initial fluid height along gravity (for the default bounds)
};

// Lattice constants n0, N0, lambda of a simple-cubic lattice of spacing l0 around one point.
template <int D>
void lattice_constants(double l0, double re, double& n0, double& count0, double& lambda);

// The same constants for the close packing (hexagonal in 2D, fcc in 3D) of volume l0^d per particle.
template <int D>
void close_packed_constants(double l0, double re, double& n0, double& count0, double& lambda);

// Number density at the edge of a half-space lattice (l0/2 above its top row), averaged over the
// lateral position within one cell: where a wave gauge reads the surface.
template <int D>
double flat_surface_density(double l0, double re);

// |sum r_j w_j| over the lattice half-space below a particle on a flat free surface (m).
template <int D>
double flat_surface_asymmetry(double l0, double re);

template <int D>
Model<D> compile_model(const ModelOptions& options, const FluidOptions& fluid, const Vec<D>& gravity, double fluid_height);

}  // namespace slosh::engine
