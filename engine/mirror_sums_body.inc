// G-StoP's mirror-point sums, the loop itself (engine/mirror_sums.cpp includes it twice: once
// for baseline x86-64, once under "#pragma GCC target" for AVX2, since GCC lowers the 4-lane vector
// operations for the instruction set of the function they are written in, not of its caller).
// kernel_weight_squared without its branch or division: t <= 0 beyond re gives w = 0 (at most a
// 1e-48 weight where r^2 rounds just below re^2, below any sum's round-off).
// Four values at p, without an alignment assumption (passed by reference: a 32-byte vector
// returned by value would have a different calling convention on the two paths).
inline void load(MirrorLanes& v, const double* p) { __builtin_memcpy(&v, p, sizeof v); }
inline void add_to(double* p, const MirrorLanes& v) {
  MirrorLanes s;
  load(s, p);
  s += v;
  __builtin_memcpy(p, &s, sizeof s);
}

template <int D>
void sums_body(const MirrorSumArgs& a) {
  const int groups = a.groups;
  double* __restrict const support = a.support;
  const double* __restrict const x0 = a.x[0];
  const double* __restrict const x1 = a.x[1];
  const double* __restrict const x2 = a.x[D - 1];
  double* __restrict const u0 = a.u[0];
  double* __restrict const u1 = a.u[1];
  double* __restrict const u2 = a.u[D - 1];
  const double inv_re2 = a.inv_re2;
  const MirrorLanes zero = {0.0, 0.0, 0.0, 0.0};
  for (int s = 0; s < a.count; ++s) {
    const double* p = a.positions + static_cast<std::ptrdiff_t>(D) * a.neighbours[s];
    const double* v = a.velocities + static_cast<std::ptrdiff_t>(D) * a.neighbours[s];
    const double p0 = p[0], p1 = p[1], p2 = p[D - 1];
    const double v0 = v[0], v1 = v[1], v2 = v[D - 1];
    for (int h = 0; h < 4 * groups; h += 4) {
      MirrorLanes c0, c1, c2;
      load(c0, x0 + h);
      load(c1, x1 + h);
      const MirrorLanes d0 = p0 - c0, d1 = p1 - c1;
      MirrorLanes r2 = d0 * d0 + d1 * d1;
      if constexpr (D == 3) {
        load(c2, x2 + h);
        const MirrorLanes d2 = p2 - c2;
        r2 += d2 * d2;
      }
      const MirrorLanes t0 = 1.0 - r2 * inv_re2;
      const MirrorLanes t = t0 > zero ? t0 : zero;
      const MirrorLanes w = t * t * t;
      add_to(support + h, w);
      add_to(u0 + h, w * v0);
      add_to(u1 + h, w * v1);
      if constexpr (D == 3) add_to(u2 + h, w * v2);
    }
  }
}
