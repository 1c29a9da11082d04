#pragma once
// Probes that ride with a tank: wave gauges (free-surface elevation along a line fixed to a wall)
// and the pressure force and moment of the fluid on a wall mesh.
//
// Wave gauge: the number density of the fluid particles, n(s) = sum_j w(|r_j - x(s)|), sampled
// along the gauge line x(s) = start + s (end - start)/|end - start|; the surface is the highest s
// where n(s) falls through Model::surface_density, the density at the edge of a flat lattice half a
// spacing above its top row (0.69 n0 in 2D at re = 2.1 l0: the kernel is peaked, so not 0.5). The
// gauge so reads the physical surface, not the particle centres.
//
// Wall force: quadrature points cover the wall (spacing l0/2, in the body frame). The pressure at
// a quadrature point q on each side of the wall is the kernel-weighted mean of the near fluid
// particles' pressure carried to q with the wall's Neumann condition (eq. 33, the G-StoP wall
// pressure): P(q) = sum_i w_i (P_i + rho (g - a_wall(q)).(q - r_i)) / sum_i w_i, exact for a
// hydrostatic field. The force on the wall is sum_q area_q (P_-(q) - P_+(q)) n_q, n_q the face
// normal pointing to the + side; a thin baffle with fluid on both sides gets both. The viscous
// shear is not included (it is orders of magnitude smaller in sloshing).
// A side does not read the fluid behind the wall's next surface along its normal
// (limit_to_open_side): a solid wall thinner than re (the wine glass's 3 mm at re = 4.2 mm) would
// otherwise read the fluid beyond it, through the solid, on its dry face as well as on its wet one,
// and report the load twice. "Behind" is judged against that surface's own plane, not as a depth
// along the normal: in an acute corner the normal meets the other wall of the same tank, and the
// fluid beside that line, in front of the other wall, is read.
#include "engine/model.hpp"
#include "engine/motion.hpp"
#include "engine/neighbours.hpp"
#include "engine/particles.hpp"
#include "engine/walls.hpp"
#include "geometry/wall_index.hpp"

#include <array>
#include <cstdint>

#include <vector>

namespace slosh::engine {

constexpr double kGaugeSampleSpacing = 0.25;   // gauge samples per l0: 4, so the crossing is interpolated within l0/4
constexpr double kForceQuadratureSpacing = 0.5;  // quadrature point spacing on walls, in l0

// Elevation (m) of the free surface along the gauge, measured from start towards end; NaN when
// the fluid does not reach the gauge at all; the full length when the gauge is submerged.
template <int D>
double wave_elevation(const ParticleSet<D>& particles, const Model<D>& model, const Vec<D>& start, const Vec<D>& end,
                      std::vector<double>& scratch);

template <int D>
struct WallQuadrature {
  std::vector<Vec<D>> point;   // m, body frame
  std::vector<Vec<D>> normal;  // unit face normal, body frame (either orientation; the + side)
  std::vector<double> area;    // m^2 in 3D, m in 2D
  // For each side (0: along normal, 1: against it), the wall's own next surface along that side's
  // normal within re, as a plane: a point on it (m) and its unit normal facing the quadrature
  // point (zero: no surface within re). A particle on that side behind the plane is not read.
  // Empty until limit_to_open_side sets it.
  struct Backstop {
    Vec<D> point = Vec<D>::Zero();
    Vec<D> normal = Vec<D>::Zero();
  };
  std::vector<std::array<Backstop, 2>> backstop;
  // For each side, 1 where the space just off it lies outside the fluid domain (outside the tank,
  // or inside a solid body in it): that side reads no particle. Empty until mark_covered_sides.
  std::vector<std::array<std::uint8_t, 2>> covered;
};

// Points on every triangle (3D, faces F x 3) or segment (2D, faces F x 2) of a wall, about spacing
// apart, with their share of the area. vertices: V x 3, body frame.
template <int D>
WallQuadrature<D> make_wall_quadrature(const std::vector<double>& vertices, const std::vector<int>& faces, double spacing);

// Sets quadrature.backstop from the wall's own surfaces (its index, in the same body frame as
// the points): a segment from each point along each side's normal, out to reach (re is enough: no
// particle farther is read), and the plane of its first crossing.
template <int D>
void limit_to_open_side(WallQuadrature<D>& quadrature, const geometry::WallIndex& wall, double reach);

// Offset (in l0) of the point whose place decides whether a side is covered: clear of the
// inside test's round-off at the surface, and well inside any gap that fluid can enter (l0/2).
constexpr double kCoveredSideOffset = 0.01;

// Sets quadrature.covered: a side is covered when the point offset off it (m) along that side's
// normal lies outside the fluid domain, WallSet::is_inside_tank at the walls' current poses, with
// this wall at pose. The floor under an obstacle standing on it is covered, and read the fluid
// beside the obstacle before (the loads on a tank and its obstacle summed to 8 % over the
// weight at l0 = 0.02 m). Valid while every closed wall keeps its pose relative to this wall:
// the runner calls it only then.
template <int D>
void mark_covered_sides(WallQuadrature<D>& quadrature, const WallSet<D>& walls, const RigidState& pose, double offset);

struct WallLoad {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N (3D) or N/m (2D), on the wall, world frame
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // N m (3D) or N (2D, z only), about the centre
  double wetted_area = 0.0;                          // m^2 (3D) or m (2D) with fluid within re
};

// Force and moment of the fluid pressure on one wall at its current pose. grid is scratch.
template <int D>
WallLoad wall_load(const ParticleSet<D>& particles, const Model<D>& model, const WallQuadrature<D>& quadrature,
                   const RigidState& pose, const Eigen::Vector3d& moment_centre, CellGrid<D>& grid);

}  // namespace slosh::engine
