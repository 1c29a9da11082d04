#pragma once
// The sizes of every benchmark family, full or smoke (SLOSH_BENCH_SMOKE=1), and the registration
// function of each benchmark file. Sizes are particle counts; a water block of N particles has
// round(N^(1/D))^D of them (bench_support.hpp).
#include <cstddef>
#include <vector>

namespace slosh::bench {

struct Sizes {
  std::vector<std::size_t> neighbours_3d;
  std::vector<std::size_t> neighbours_2d;
  std::size_t brute_force = 0;  // the one size where the O(N^2) search is timed beside the cell list
  std::vector<std::size_t> operators_3d;
  std::vector<std::size_t> operators_2d;
  std::vector<std::size_t> ppe_2d;  // assembly and every solver + preconditioner
  std::vector<std::size_t> ppe_3d;
  std::size_t frame_particles = 0;
};

Sizes full_sizes();
Sizes smoke_sizes();

void register_neighbour_benchmarks(const Sizes& sizes);
void register_operator_benchmarks(const Sizes& sizes);
void register_ppe_benchmarks(const Sizes& sizes);
void register_wall_benchmarks(const Sizes& sizes);
void register_frame_writer_benchmarks(const Sizes& sizes);
void register_step_benchmarks(const Sizes& sizes);

}  // namespace slosh::bench
