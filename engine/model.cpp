#include "engine/model.hpp"

#include <algorithm>
#include <cmath>

namespace slosh::engine {

template <int D>
void lattice_constants(double l0, double re, double& n0, double& count0, double& lambda) {
  const int reach = static_cast<int>(std::ceil(re / l0)) + 1;
  double sum_w = 0, sum_r2w = 0, count = 0;
  const int kz = (D == 3) ? reach : 0;
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -kz; k <= kz; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double r = l0 * std::sqrt(double(i * i + j * j + k * k));
        const double w = kernel_weight(r, re);
        if (w <= 0.0) continue;
        sum_w += w;
        sum_r2w += r * r * w;
        count += 1;
      }
  n0 = sum_w;
  count0 = count;
  lambda = sum_r2w / sum_w;
}

template <int D>
void close_packed_constants(double l0, double re, double& n0, double& count0, double& lambda) {
  // Primitive vectors with one particle per cell of volume l0^d: hexagonal in 2D (spacing
  // l0 sqrt(2/sqrt(3))), face-centred cubic in 3D (nearest distance 2^(1/6) l0).
  Eigen::Matrix3d basis = Eigen::Matrix3d::Zero();
  if constexpr (D == 2) {
    const double a = l0 * std::sqrt(2.0 / std::sqrt(3.0));
    basis.col(0) = Eigen::Vector3d(a, 0, 0);
    basis.col(1) = Eigen::Vector3d(0.5 * a, 0.5 * std::sqrt(3.0) * a, 0);
  } else {
    const double b = l0 / std::cbrt(2.0);
    basis.col(0) = Eigen::Vector3d(0, b, b);
    basis.col(1) = Eigen::Vector3d(b, 0, b);
    basis.col(2) = Eigen::Vector3d(b, b, 0);
  }
  const int reach = static_cast<int>(std::ceil(2.0 * re / l0)) + 2;
  const int kz = (D == 3) ? reach : 0;
  double sum_w = 0, sum_r2w = 0, count = 0;
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -kz; k <= kz; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double r = (basis * Eigen::Vector3d(i, j, k)).norm();
        const double w = kernel_weight(r, re);
        if (w <= 0.0) continue;
        sum_w += w;
        sum_r2w += r * r * w;
        count += 1;
      }
  n0 = sum_w;
  count0 = count;
  lambda = sum_r2w / sum_w;
}

template <int D>
double flat_surface_asymmetry(double l0, double re) {
  const int reach = static_cast<int>(std::ceil(re / l0)) + 1;
  const int kz = (D == 3) ? reach : 0;
  double down = 0.0;  // the sum points straight down into the fluid; only its vertical part survives
  for (int i = -reach; i <= reach; ++i)
    for (int k = -kz; k <= kz; ++k)
      for (int j = -reach; j <= 0; ++j) {  // j: the vertical index; the particle's own row included
        if (i == 0 && j == 0 && k == 0) continue;
        const double r = l0 * std::sqrt(double(i * i + j * j + k * k));
        down += kernel_weight(r, re) * (-j * l0);
      }
  return down;
}

template <int D>
double flat_surface_density(double l0, double re) {
  const int reach = static_cast<int>(std::ceil(re / l0)) + 1;
  const int kz = (D == 3) ? reach : 0;
  constexpr int kLateralSamples = 8;  // per axis within one cell
  const int sz = (D == 3) ? kLateralSamples : 1;
  double total = 0;
  for (int a = 0; a < kLateralSamples; ++a)
    for (int b = 0; b < sz; ++b) {
      const double ox = (a + 0.5) / kLateralSamples * l0, oz = (D == 3) ? (b + 0.5) / kLateralSamples * l0 : 0.0;
      for (int i = -reach; i <= reach; ++i)
        for (int k = -kz; k <= kz; ++k)
          for (int j = 0; j <= reach; ++j) {  // rows at depths (j + 1/2) l0 below the edge
            const double dx = i * l0 - ox, dz = k * l0 - oz, dy = (j + 0.5) * l0;
            total += kernel_weight(std::sqrt(dx * dx + dy * dy + dz * dz), re);
          }
    }
  return total / (kLateralSamples * sz);
}

template <int D>
Model<D> compile_model(const ModelOptions& options, const FluidOptions& fluid, const Vec<D>& gravity, double fluid_height) {
  Model<D> m;
  m.options = options;
  m.fluid = fluid;
  m.gravity = gravity;
  m.l0 = options.l0;
  m.re = options.re_ratio * options.l0;
  m.list_radius = m.re + options.neighbour_skin * options.l0;
  double sc_n0, sc_count, sc_lambda;
  lattice_constants<D>(m.l0, m.re, sc_n0, sc_count, sc_lambda);
  const bool close_packed = options.reference_packing == Packing::close_packed ||
                            (options.reference_packing == Packing::automatic && D == 2);
  double cp_n0 = 0.0, cp_count = 0.0, cp_lambda = 0.0;
  close_packed_constants<D>(m.l0, m.re, cp_n0, cp_count, cp_lambda);
  if (close_packed)
    m.n0 = cp_n0, m.count0 = cp_count, m.lambda = cp_lambda;
  else
    m.n0 = sc_n0, m.count0 = sc_count, m.lambda = sc_lambda;
  m.seed_n0 = options.seed_packing == Packing::close_packed ? cp_n0 : sc_n0;
  m.source_n0 = m.n0;

  m.laplacian_scale = 2.0 * D / (m.lambda * m.n0);
  m.surface_asymmetry0 = flat_surface_asymmetry<D>(m.l0, m.re);
  m.surface_density = flat_surface_density<D>(m.l0, m.re);
  m.fluid_height = fluid_height;
  const double g = gravity.norm();
  // Free-fall speed over the fluid height: the largest speed a gravity-driven flow reaches.
  const double speed_scale = std::sqrt(2.0 * std::max(g, 1e-12) * std::max(fluid_height, m.l0));
  m.dt_gravity_wave = options.courant * m.l0 / speed_scale;
  // A scene's dt_max can only lower the step: above the gravity-wave step a tank near rest (where
  // the Courant bound, set by the speed, does not act) loses its pressures (2D tank at rest,
  // l0 = 0.02 m, 1 s: 3.5x that step swung the bottom probe between -563 and 10,811 Pa, rho g h
  // being 3,924 Pa; 7,000x took one step past the end time with the water on the lid). The scene
  // reader warns when it asks for more (scene/build.cpp).
  m.dt_max = options.dt_max > 0.0 ? std::min(options.dt_max, m.dt_gravity_wave) : m.dt_gravity_wave;
  m.av_sound_speed = options.av_sound_speed > 0.0 ? options.av_sound_speed : 10.0 * std::sqrt(g * std::max(fluid_height, m.l0));
  return m;
}

template void lattice_constants<2>(double, double, double&, double&, double&);
template void lattice_constants<3>(double, double, double&, double&, double&);
template void close_packed_constants<2>(double, double, double&, double&, double&);
template void close_packed_constants<3>(double, double, double&, double&, double&);
template double flat_surface_density<2>(double, double);
template double flat_surface_density<3>(double, double);
template double flat_surface_asymmetry<2>(double, double);
template double flat_surface_asymmetry<3>(double, double);
template Model<2> compile_model<2>(const ModelOptions&, const FluidOptions&, const Vec<2>&, double);
template Model<3> compile_model<3>(const ModelOptions&, const FluidOptions&, const Vec<3>&, double);

}  // namespace slosh::engine
