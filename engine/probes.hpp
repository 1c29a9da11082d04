#pragma once
// Probes sampled during a run. A pressure probe reports the pressure at a point as a
// kernel-weighted moving-least-squares fit, linear in position, over the fluid particles within
// its radius: exact for a linear (hydrostatic) field, and unbiased at a wall, where a plain
// kernel average would report the pressure of the particle layer's mean depth instead.
#include "engine/particles.hpp"

#include <string>

namespace slosh::engine {

struct ProbeDefinition {
  std::string name;
  std::string kind = "pressure";
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m (z ignored in 2D)
  double radius = 0.0;  // m, sensing radius; 0 = re
};

// NaN when no fluid particle lies within the radius.
template <int D>
double sample_pressure(const ParticleSet<D>& particles, const Vec<D>& point, double radius);

}  // namespace slosh::engine
