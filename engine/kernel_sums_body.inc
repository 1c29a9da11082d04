// The loops of engine/kernel_sums.hpp themselves. engine/kernel_sums.cpp includes this twice: once
// for baseline x86-64, once under "#pragma GCC target" for AVX2, since GCC lowers the 4-lane vector
// operations for the instruction set of the function they are written in, not of its caller.
// Four values at p, without an alignment assumption (passed by reference: a 32-byte vector
// returned by value would have a different calling convention on the two paths).
inline void load(Lanes& v, const double* p) { __builtin_memcpy(&v, p, sizeof v); }
inline void add_to(double* p, const Lanes& v) {
  Lanes s;
  load(s, p);
  s += v;
  __builtin_memcpy(p, &s, sizeof s);
}

// G-StoP's mirror sums: kernel_weight_squared without its branch or division, t <= 0 beyond re
// giving w = 0.
template <int D>
void mirror_body(const MirrorSumArgs& a) {
  const int groups = a.groups;
  double* __restrict const support = a.support;
  const double* __restrict const x0 = a.x[0];
  const double* __restrict const x1 = a.x[1];
  const double* __restrict const x2 = a.x[D - 1];
  double* __restrict const u0 = a.u[0];
  double* __restrict const u1 = a.u[1];
  double* __restrict const u2 = a.u[D - 1];
  const double inv_re2 = a.inv_re2;
  const Lanes zero = {0.0, 0.0, 0.0, 0.0};
  for (int s = 0; s < a.count; ++s) {
    const double* p = a.positions + static_cast<std::ptrdiff_t>(D) * a.neighbours[s];
    const double* v = a.velocities + static_cast<std::ptrdiff_t>(D) * a.neighbours[s];
    const double p0 = p[0], p1 = p[1], p2 = p[D - 1];
    const double v0 = v[0], v1 = v[1], v2 = v[D - 1];
    for (int h = 0; h < 4 * groups; h += 4) {
      Lanes c0, c1, c2;
      load(c0, x0 + h);
      load(c1, x1 + h);
      const Lanes d0 = p0 - c0, d1 = p1 - c1;
      Lanes r2 = d0 * d0 + d1 * d1;
      if constexpr (D == 3) {
        load(c2, x2 + h);
        const Lanes d2 = p2 - c2;
        r2 += d2 * d2;
      }
      const Lanes t0 = 1.0 - r2 * inv_re2;
      const Lanes t = t0 > zero ? t0 : zero;
      const Lanes w = t * t * t;
      add_to(support + h, w);
      add_to(u0 + h, w * v0);
      add_to(u1 + h, w * v1);
      if constexpr (D == 3) add_to(u2 + h, w * v2);
    }
  }
}

// The lattice divergence's sums: kernel_weight_squared as written (the branch as a select, the
// division, (s s) s), so each lane rounds as the scalar loop did.
template <int D>
void lattice_body(const LatticeSumArgs& a) {
  constexpr int groups = D == 2 ? 1 : 2;  // 4 or 8 lanes for the 2D points
  Lanes x[groups][D], support[groups], u[groups];
  for (int g = 0; g < groups; ++g) {
    for (int c = 0; c < D; ++c) load(x[g][c], a.x[c] + 4 * g);
    load(support[g], a.support + 4 * g);
    load(u[g], a.u + 4 * g);
  }
  const Lanes re2 = {a.re2, a.re2, a.re2, a.re2};
  const Lanes zero = {0.0, 0.0, 0.0, 0.0};
  for (int s = 0; s < a.count; ++s) {
    const double* p = a.positions + static_cast<std::ptrdiff_t>(D) * a.neighbours[s];
    const double* v = a.velocities + static_cast<std::ptrdiff_t>(D) * a.neighbours[s];
    // Point p takes velocity component p / 2: lanes (u_x, u_x, u_y, u_y) and in 3D (u_z, u_z, -, -).
    const Lanes vel[2] = {{v[0], v[0], v[1], v[1]}, {v[D - 1], v[D - 1], 0.0, 0.0}};
    for (int g = 0; g < groups; ++g) {
      const Lanes d0 = p[0] - x[g][0], d1 = p[1] - x[g][1];
      Lanes r2 = d0 * d0 + d1 * d1;
      if constexpr (D == 3) {
        const Lanes d2 = p[2] - x[g][D - 1];
        r2 += d2 * d2;
      }
      const Lanes t = 1.0 - r2 / re2;
      Lanes w = r2 >= re2 ? zero : t * t * t;
      if (a.scale) w *= a.scale[s];  // after the kernel, as the scalar loop multiplies it
      support[g] += w;
      u[g] += w * vel[g];
    }
  }
  for (int g = 0; g < groups; ++g) {
    __builtin_memcpy(a.support + 4 * g, &support[g], sizeof support[g]);
    __builtin_memcpy(a.u + 4 * g, &u[g], sizeof u[g]);
  }
}
