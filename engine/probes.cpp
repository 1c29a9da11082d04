#include "engine/probes.hpp"

#include "core/parallel.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <limits>

namespace slosh::engine {
namespace {
// Below this ratio of smallest to largest eigenvalue the linear fit is ill-posed (too few or
// collinear particles) and the probe falls back to the kernel average.
constexpr double kProbeFitConditionFloor = 1e-6;
}  // namespace

template <int D>
double sample_pressure(const ParticleSet<D>& particles, const Vec<D>& point, double radius, const WallSet<D>* walls,
                       double near_to) {
  using Moments = Eigen::Matrix<double, D + 1, D + 1>;
  using Rhs = Eigen::Matrix<double, D + 1, 1>;
  struct Acc {
    Moments M = Moments::Zero();
    Rhs b = Rhs::Zero();
  };
  // The probe's own face, found once: the crossings of faces parallel to it within near_to are
  // the probe's own wall (engine/walls.hpp, WallSet::blocked).
  const std::optional<Eigen::Vector3d> own = walls ? walls->nearest_face_normal(to3<D>(point), near_to) : std::nullopt;
  const Eigen::Vector3d* own_normal = own ? &*own : nullptr;
  const Acc acc = parallel_reduce(particles.size(), Acc{}, [&](std::size_t j) {
    Acc a;
    const Vec<D> r = (particles.position[j] - point) / radius;  // scaled so the fit is well conditioned
    const double w = kernel_weight(r.norm(), 1.0);
    if (w <= 0.0) return a;
    if (walls && walls->blocked(to3<D>(particles.position[j]), to3<D>(point), near_to, own_normal)) return a;
    Rhs basis;
    basis[0] = 1.0;
    basis.template tail<D>() = r;
    a.M = w * basis * basis.transpose();
    a.b = (w * particles.pressure[j]) * basis;
    return a;
  }, [](Acc x, const Acc& y) { x.M += y.M; x.b += y.b; return x; });
  if (acc.M(0, 0) <= 0.0) return std::numeric_limits<double>::quiet_NaN();
  Eigen::SelfAdjointEigenSolver<Moments> es(acc.M, Eigen::EigenvaluesOnly);
  const auto& ev = es.eigenvalues();
  if (ev(0) > kProbeFitConditionFloor * ev(D)) return (acc.M.ldlt().solve(acc.b))(0);
  return acc.b(0) / acc.M(0, 0);
}

template double sample_pressure<2>(const ParticleSet<2>&, const Vec<2>&, double, const WallSet<2>*, double);
template double sample_pressure<3>(const ParticleSet<3>&, const Vec<3>&, double, const WallSet<3>*, double);

}  // namespace slosh::engine
