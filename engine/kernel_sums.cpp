#include "engine/kernel_sums.hpp"

namespace slosh::engine::detail {
namespace {

namespace baseline {
#include "engine/kernel_sums_body.inc"
}  // namespace baseline

// "avx2" alone: GCC enables fused multiply-add only with "fma", so the products and sums round
// as on the baseline path. Only on x86; elsewhere the AVX2 entry points run the baseline copy and
// cpu_has_avx2() says false.
#if defined(__x86_64__) || defined(__i386__)
#define SLOSH_KERNEL_SUMS_AVX2 1
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
#include "engine/kernel_sums_body.inc"
}  // namespace avx2
#pragma GCC pop_options
#else
namespace avx2 = baseline;
#endif

}  // namespace

template <int D>
void add_mirror_sums_baseline(const MirrorSumArgs& args) {
  baseline::mirror_body<D>(args);
}

template <int D>
void add_mirror_sums_avx2(const MirrorSumArgs& args) {
  avx2::mirror_body<D>(args);
}

bool cpu_has_avx2() {
#ifdef SLOSH_KERNEL_SUMS_AVX2
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
#else
  return false;
#endif
}

template <int D>
void add_mirror_sums(const MirrorSumArgs& args) {
  if (cpu_has_avx2()) add_mirror_sums_avx2<D>(args);
  else add_mirror_sums_baseline<D>(args);
}

template <int D>
void add_lattice_sums_baseline(const LatticeSumArgs& args) {
  baseline::lattice_body<D>(args);
}

template <int D>
void add_lattice_sums_avx2(const LatticeSumArgs& args) {
  avx2::lattice_body<D>(args);
}

template <int D>
void add_lattice_sums(const LatticeSumArgs& args) {
  if (cpu_has_avx2()) add_lattice_sums_avx2<D>(args);
  else add_lattice_sums_baseline<D>(args);
}

template void add_mirror_sums<2>(const MirrorSumArgs&);
template void add_mirror_sums<3>(const MirrorSumArgs&);
template void add_mirror_sums_baseline<2>(const MirrorSumArgs&);
template void add_mirror_sums_baseline<3>(const MirrorSumArgs&);
template void add_mirror_sums_avx2<2>(const MirrorSumArgs&);
template void add_mirror_sums_avx2<3>(const MirrorSumArgs&);
template void add_lattice_sums<2>(const LatticeSumArgs&);
template void add_lattice_sums<3>(const LatticeSumArgs&);
template void add_lattice_sums_baseline<2>(const LatticeSumArgs&);
template void add_lattice_sums_baseline<3>(const LatticeSumArgs&);
template void add_lattice_sums_avx2<2>(const LatticeSumArgs&);
template void add_lattice_sums_avx2<3>(const LatticeSumArgs&);

}  // namespace slosh::engine::detail
