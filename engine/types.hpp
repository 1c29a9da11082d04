#pragma once
// Fixed-size vector types of the engine, templated on the space dimension D (2 or 3), and the
// MPS kernel (eq. 3).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace slosh::engine {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;
template <int D>
using Mat = Eigen::Matrix<double, D, D>;

// Eq. 3: w(r) = (1 - r/re)^3 (1 + r/re)^3 = (1 - (r/re)^2)^3 for r < re, else 0.
// Finite at r = 0 (w = 1), and w, w', w'' vanish at re.
inline double kernel_weight(double r, double re) {
  if (r >= re) return 0.0;
  const double s = 1.0 - (r / re) * (r / re);
  return s * s * s;
}

// The same kernel from the squared distance r2 = r^2 (re2 = re^2), for loops that test many points
// against re and need no r: no square root. Equal to kernel_weight to round-off, and exactly zero
// at and beyond re as r >= re implies r^2 >= re^2 in floating point too.
inline double kernel_weight_squared(double r2, double re2) {
  if (r2 >= re2) return 0.0;
  const double s = 1.0 - r2 / re2;
  return s * s * s;
}

// The cubic smoothstep 3t^2 - 2t^3 of t clamped to [0, 1]: 0 up to 0, 1 from 1, C1 between. The
// blends that must not jump (G-StoP's support fade, the reference ramp) use it.
inline double smoothstep(double t) {
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  return t * t * (3.0 - 2.0 * t);
}

// Lift a D-vector to 3D (z = 0 in 2D) and back, for geometry queries and output.
template <int D>
inline Eigen::Vector3d to3(const Vec<D>& v) {
  if constexpr (D == 3) return v;
  else return Eigen::Vector3d(v.x(), v.y(), 0.0);
}
template <int D>
inline Vec<D> from3(const Eigen::Vector3d& v) {
  if constexpr (D == 3) return v;
  else return Vec<D>(v.x(), v.y());
}

}  // namespace slosh::engine
