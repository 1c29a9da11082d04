#pragma once
// Kernel sums at sample points around one particle, the two loops that evaluate the kernel at
// points other than particles: G-StoP's sums at its mirror points (engine/walls.cpp) and the
// lattice divergence's Shepard sums at r_i +- l0 e_a (eq. 24-25, engine/operators.hpp). For every
// neighbour j and every point x_p, w = w(|r_j - x_p|) is added to the point's support and w u_j
// (or one component of it) to its velocity sum. Internal to the engine; the tests
// (tests/engine/walls_test.cpp, operators_test.cpp) compare the two code paths below bit for bit.
//
// The points are taken four at a time (a GCC vector type of 32 bytes). The program is built for
// baseline x86-64, where GCC splits each 4-lane operation into two 2-lane SSE2 ones; on a CPU with
// AVX2 (checked once, at the first call) a copy of the same loop compiled for AVX2 runs it in
// 4-lane registers. Both paths do the same IEEE operations in the same order on every lane (no
// fused multiply-add: the AVX2 copy is not compiled with FMA), so they give the same bits, and a
// run's results do not depend on the CPU it ran on.
#include <cstddef>

namespace slosh::engine::detail {

// Four sample points. The arrays are plain doubles, loaded and stored without an alignment
// assumption: GCC gives a 32-byte vector type the alignment of the widest register of the target
// it compiles for (16 on baseline x86-64, 32 on the AVX2 path), and std::vector drops a stated one.
typedef double Lanes __attribute__((vector_size(32)));
constexpr int kLanes = 4;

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

// G-StoP's mirror sums, with w = max(0, 1 - r^2 / re^2)^3 formed with 1/re^2 and without a branch
// (the form the model was built with: at most a 1e-48 weight where r^2 rounds just below re^2).
// add_mirror_sums runs the path this CPU has (AVX2 where it can); the others are each path on its
// own, for the test (the AVX2 one only where cpu_has_avx2()).
template <int D>
void add_mirror_sums(const MirrorSumArgs& args);
template <int D>
void add_mirror_sums_baseline(const MirrorSumArgs& args);
template <int D>
void add_mirror_sums_avx2(const MirrorSumArgs& args);

// The lattice divergence's sums at its 2D points x_p = r_i + l0 e_a (p = 2a) and r_i - l0 e_a
// (p = 2a + 1), which add w u_j[a] to point p's velocity sum. The weight is kernel_weight_squared's
// to the bit (zero from r^2 >= re^2 on, else (1 - r^2 / re^2)^3 with the division), so the loop
// gives what the scalar loop it replaced gave. Eight points: 2D uses the first four, 3D six; the
// rest are padding far from everything.
constexpr int kLatticeSlots = 8;
struct LatticeSumArgs {
  const double* positions;      // D coordinates per particle (m)
  const double* velocities;     // D components per particle (m/s)
  const int* neighbours;        // the particle's neighbour indices
  int count;                    // how many
  const double* x[3];           // kLatticeSlots coordinates per axis (m; x[2] unused in 2D)
  double* support;              // kLatticeSlots kernel sums, added to
  double* u;                    // kLatticeSlots velocity sums (point p: component p / 2), added to
  double re2;                   // re^2 (m^2)
  const double* scale = nullptr;  // per entry of neighbours[], a factor on its weight (the virtual
                                  // points' presence, G-StoP's support fade); null: 1 for all
};
template <int D>
void add_lattice_sums(const LatticeSumArgs& args);
template <int D>
void add_lattice_sums_baseline(const LatticeSumArgs& args);
template <int D>
void add_lattice_sums_avx2(const LatticeSumArgs& args);

bool cpu_has_avx2();

}  // namespace slosh::engine::detail
