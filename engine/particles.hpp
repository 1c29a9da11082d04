#pragma once
// The mutable state (STYLE.md, point 1): one array per field.
#include "engine/types.hpp"

#include <cstdint>
#include <vector>

namespace slosh::engine {

enum class ParticleType : std::uint8_t { fluid = 0 };

template <int D>
struct ParticleSet {
  std::vector<Vec<D>> position;        // m, N x D
  std::vector<Vec<D>> velocity;        // m/s, N x D
  std::vector<double> pressure;        // Pa, N
  std::vector<std::uint8_t> type;      // ParticleType, N
  std::vector<std::uint8_t> is_surface;  // 1 where eq. 19-20 flagged the free surface in the last step
  std::vector<double> number_density;  // n_i of the last step (eq. 5, walls included)
  // The particle's index when it was seeded, N. The engine reorders particles along a
  // space-filling curve; output and reports use this id, so a particle keeps its name.
  std::vector<std::uint32_t> id;

  std::size_t size() const { return position.size(); }
  void resize(std::size_t n) {
    const std::size_t old = id.size();
    id.resize(n);
    for (std::size_t i = old; i < n; ++i) id[i] = static_cast<std::uint32_t>(i);
    position.resize(n, Vec<D>::Zero());
    velocity.resize(n, Vec<D>::Zero());
    pressure.resize(n, 0.0);
    type.resize(n, static_cast<std::uint8_t>(ParticleType::fluid));
    is_surface.resize(n, 0);
    number_density.resize(n, 0.0);
  }
};

}  // namespace slosh::engine
