#pragma once
// G-StoP's kernel sums at one particle's mirror points (engine/walls.cpp): for every neighbour j
// of the particle and every mirror point x_p, w = (1 - |r_j - x_p|^2 / re^2)^3 (zero beyond re) is
// added to the point's support and w u_j to its velocity sum. Internal to the engine; the test
// (tests/engine/walls_test.cpp) compares the two code paths below bit for bit.
//
// The points are taken four at a time (a GCC vector type of 32 bytes). The program is built for
// baseline x86-64, where GCC splits each 4-lane operation into two 2-lane SSE2 ones; on a CPU with
// AVX2 (checked once, at the first call) a copy of the same loop compiled for AVX2 runs it in
// 4-lane registers. Both paths do the same IEEE operations in the same order on every lane (no
// fused multiply-add: the AVX2 copy is not compiled with FMA), so they give the same bits, and a
// run's results do not depend on the CPU it ran on.
#include <cstddef>

namespace slosh::engine::detail {

// Four mirror points. The arrays are plain doubles, loaded and stored without an alignment
// assumption: GCC gives a 32-byte vector type the alignment of the widest register of the target
// it compiles for (16 on baseline x86-64, 32 on the AVX2 path), and std::vector drops a stated one.
typedef double MirrorLanes __attribute__((vector_size(32)));
constexpr int kMirrorLanes = 4;

struct MirrorSumArgs {
  const double* positions;   // D coordinates per particle, particle after particle (m)
  const double* velocities;  // D components per particle (m/s)
  const int* neighbours;     // the particle's neighbour indices
  int count;                 // how many
  int groups;                // groups of four mirror points: each array below holds 4 * groups values
  const double* x[3];        // mirror point coordinates, one array per axis (m; x[2] unused in 2D)
  double* support;           // kernel sums, added to
  double* u[3];              // kernel-weighted velocity sums, added to (u[2] unused in 2D)
  double inv_re2;            // 1 / re^2 (1/m^2)
};

// The sums on the path this CPU runs (AVX2 where it has it).
template <int D>
void add_mirror_sums(const MirrorSumArgs& args);
// Each path on its own, for the test. The AVX2 one only where cpu_has_avx2().
template <int D>
void add_mirror_sums_baseline(const MirrorSumArgs& args);
template <int D>
void add_mirror_sums_avx2(const MirrorSumArgs& args);
bool cpu_has_avx2();

}  // namespace slosh::engine::detail
