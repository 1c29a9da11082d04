#pragma once
// Shared fixtures: lattices, perturbations, temporary files.
#include "core/parallel.hpp"
#include "engine/model.hpp"
#include "engine/neighbours.hpp"
#include "geometry/mesh.hpp"

#include <omp.h>

#include <random>
#include <string>
#include <vector>

namespace slosh::test {

// Sets the OpenMP thread count for one scope, restored however the scope ends (a failed REQUIRE too).
struct Threads {
  int saved = slosh::thread_count();
  explicit Threads(int n) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(saved); }
  Threads(const Threads&) = delete;
  Threads& operator=(const Threads&) = delete;
};

// A cells^D lattice of spacing l0 starting at the origin, each point moved by up to
// jitter * l0 along every axis (fixed seed, so every run tests the same cloud).
template <int D>
std::vector<engine::Vec<D>> lattice(int cells, double l0, double jitter, unsigned seed = 42) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * l0, jitter * l0);
  std::vector<engine::Vec<D>> pts;
  const int nz = D == 3 ? cells : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i) {
        engine::Vec<D> p;
        p[0] = (i + 0.5) * l0 + u(rng);
        p[1] = (j + 0.5) * l0 + u(rng);
        if constexpr (D == 3) p[2] = (k + 0.5) * l0 + u(rng);
        pts.push_back(p);
      }
  return pts;
}

template <int D>
engine::NeighbourList neighbours_of(const std::vector<engine::Vec<D>>& pts, double radius) {
  engine::Vec<D> lo = pts[0], hi = pts[0];
  for (const auto& p : pts) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  engine::CellGrid<D> grid;
  grid.setup(lo - engine::Vec<D>::Constant(radius), hi + engine::Vec<D>::Constant(radius), radius);
  grid.build(pts);
  engine::NeighbourList list;
  engine::build_neighbour_list(grid, pts, radius, list);
  return list;
}

// Writes text to a fresh file in a per-test temporary folder and returns its path.
// A UV sphere of radius r (m), seg segments around and rings bands from pole to pole; closed,
// normals outward.
geometry::TriangleMesh uv_sphere(double r, int seg, int rings);

std::string write_temp(const std::string& name, const std::string& text);
std::string temp_dir();

}  // namespace slosh::test
