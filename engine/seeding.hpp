#pragma once
// Initial fluid particles on a lattice of volume l0^d per particle: simple cubic (spacing l0) or
// the close packing (hexagonal in 2D, face-centred cubic in 3D; ModelOptions::packing).
#include "engine/walls.hpp"

#include <vector>

namespace slosh::engine {

struct FluidRegion {
  // box: a given box inside the tank; tank: the inside of the closed walls up to fill_height;
  // vessel: the cavity of a solid vessel (a glass: the fluid lies outside its mesh), the points
  // outside the solid that it encloses from below and on every horizontal side, up to fill_height.
  enum class Kind { box, tank, vessel };
  Kind kind = Kind::tank;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // m, box corners (z ignored in 2D)
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  double fill_height = 0.0;  // m, tank fill: the height along -gravity (up . x) up to which it is filled
  // Tank fill only: an initially tilted surface, level(x) = fill_height + surface_slope (x - slope_origin)
  // along the first axis (a free-oscillation start; 0 = flat).
  double surface_slope = 0.0;   // m/m
  double slope_origin = 0.0;    // m, x where the tilted surface meets fill_height
  int vessel_wall = -1;         // vessel: the wall index
  double level_at(double x) const { return fill_height + surface_slope * (x - slope_origin); }
};

// Lattice points at min + (i + 1/2) l0: fills a box (every point must lie inside the tank) or the
// tank's interior below fill_height. Points closer than l0/2 to any wall (an inner baffle) are
// left out. Throws InputError when the box leaves the tank or nothing can be seeded.
// free_surface_level receives the height (up . x) of the free surface as seeded: for a flat fill,
// half a row spacing above the top row (the fill height rounded to whole rows); for a tilted
// fill, fill_height; for a box, its top.
template <int D>
std::vector<Vec<D>> seed_fluid(const WallSet<D>& walls, const FluidRegion& region, double l0, const Vec<D>& up,
                               Packing packing, double& free_surface_level);

}  // namespace slosh::engine
