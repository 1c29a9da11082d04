#pragma once
// Probes sampled during a run. A pressure probe reports the pressure at a point as a
// kernel-weighted moving-least-squares fit, linear in position, over the fluid particles within
// its radius: exact for a linear (hydrostatic) field, and unbiased at a wall, where a plain
// kernel average would report the pressure of the particle layer's mean depth instead. The fit
// may move the kernel average by at most twice the spread of the pressures it fits (probes.cpp,
// kProbeFitReachOfSpread): a few sparse particles at a front's first contact otherwise
// extrapolate to MPa.
#include "engine/particles.hpp"
#include "engine/walls.hpp"

#include <string>

namespace slosh::engine {

// One probe of the scene (README.md, "Probes"). Positions are in the frame of `frame`: the world
// (empty) or a wall's body frame (its pose at rest), in which case the probe rides with that wall.
struct ProbeDefinition {
  std::string name;
  std::string kind = "pressure";  // "pressure", "wave_gauge", "force"
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, pressure: the sensor (z ignored in 2D)
  Eigen::Vector3d start = Eigen::Vector3d::Zero();     // m, wave gauge: the line's lower end
  Eigen::Vector3d end = Eigen::Vector3d::Zero();       // m, wave gauge: the line's upper end
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    // m, force: moments about this point
  std::string frame;  // "" (world) or a wall name
  std::string wall;   // force: the wall whose load is reported
  double radius = 0.0;  // m, pressure: sensing radius; 0 = re
  std::string where;    // "file:line" of its [[probes]] table, for messages
};

// A probe on a wall reads only the fluid it can see: a particle whose line to the probe crosses a
// wall face is behind that wall (the far side of a baffle) or round a convex edge (on a box's top,
// the water banked against its face), and is left out, unless the face is the probe's own: one
// parallel to the probe's nearest face within this fraction of l0, whose plane lies that near
// (WallSet::blocked). A sensor given on a CAD surface may sit up to l0/4 inside it. Without the
// test a probe 2 cm behind a box's edge read the face's impact pressure (docs/decisions.md,
// "Probes").
constexpr double kProbeOwnWallTolerance = 0.25;

// NaN when no fluid particle lies within the radius. walls: when given, the fluid behind a wall
// (seen from the point, beyond near_to m of it) is left out.
// both_sides: when given, set to whether the fluid read lies on both sides of the probe's own face
// (the nearest face within near_to), each side farther than near_to from its plane. A probe on
// a zero-thickness baffle, or on a plate thinner than near_to, sees through its own face and
// mixes the two sides' pressures. So can a probe on a bend of its wall sharper than its reach (a
// rod of a few l0, a crease of less than 30 degrees, within l0/4 of a box's edge): fluid round
// the bend is read from behind the face's plane. A flat or concave wetted surface reads no fluid
// there.
template <int D>
double sample_pressure(const ParticleSet<D>& particles, const Vec<D>& point, double radius,
                       const WallSet<D>* walls = nullptr, double near_to = 0.0, bool* both_sides = nullptr);

}  // namespace slosh::engine
