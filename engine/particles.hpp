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

  std::size_t size() const { return position.size(); }
  void resize(std::size_t n) {
    position.resize(n, Vec<D>::Zero());
    velocity.resize(n, Vec<D>::Zero());
    pressure.resize(n, 0.0);
    type.resize(n, static_cast<std::uint8_t>(ParticleType::fluid));
    is_surface.resize(n, 0);
    number_density.resize(n, 0.0);
  }
};

}  // namespace slosh::engine
