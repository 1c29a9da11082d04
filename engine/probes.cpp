#include "engine/probes.hpp"

#include "core/parallel.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace slosh::engine {
namespace {
// Below this ratio of smallest to largest eigenvalue the linear fit is ill-posed (too few or
// collinear particles) and the probe falls back to the kernel average.
constexpr double kProbeFitConditionFloor = 1e-6;
// How far the linear fit may carry the kernel average, in units of the spread (max - min) of the
// pressures it fits. A wall probe under water at rest sits about 0.6 of the spread from its average
// on a lattice (re = 2.1 l0: rows at l0/2 and 3l0/2 in reach), about 0.85 a quarter spacing inside
// its wall and up to about 1 in a settled, disordered column (estimates from the rows in reach);
// twice the spread leaves those alone (docs/decisions.md, "Probes", says how that was checked). A
// front's first spray on a wall can put the fit far beyond its data: in the dam break at l0 = 0.05 m
// P3 read 1.99 MPa for one 2 ms step, then -0.76 MPa, while no particle held more than 39 kPa at that step (the
// plane through a few sparse particles, one of them loaded, carried to the face).
constexpr double kProbeFitReachOfSpread = 2.0;
}  // namespace

template <int D>
double sample_pressure(const ParticleSet<D>& particles, const Vec<D>& point, double radius, const WallSet<D>* walls,
                       double near_to, bool* both_sides) {
  using Moments = Eigen::Matrix<double, D + 1, D + 1>;
  using Rhs = Eigen::Matrix<double, D + 1, 1>;
  struct Acc {
    Moments M = Moments::Zero();
    Rhs b = Rhs::Zero();
    double low = std::numeric_limits<double>::infinity(), high = -std::numeric_limits<double>::infinity();  // Pa, the fitted pressures' range
    bool front = false, back = false;  // fluid read on either side of the own face's plane, beyond near_to
  };
  // The probe's own face, found once: the crossings of faces parallel to it within near_to are
  // the probe's own wall (engine/walls.hpp, WallSet::blocked).
  const std::optional<geometry::WallCandidate> own = walls ? walls->nearest_face(to3<D>(point), near_to) : std::nullopt;
  const Eigen::Vector3d* own_normal = own ? &own->face_normal : nullptr;
  const Acc acc = parallel_reduce(particles.size(), Acc{}, [&](std::size_t j) {
    Acc a;
    const Vec<D> r = (particles.position[j] - point) / radius;  // scaled so the fit is well conditioned
    const double w = kernel_weight(r.norm(), 1.0);
    if (w <= 0.0) return a;
    if (walls && walls->blocked(to3<D>(particles.position[j]), to3<D>(point), near_to, own_normal)) return a;
    if (own) {
      const double side = (to3<D>(particles.position[j]) - own->point).dot(own->face_normal);  // m
      a.front = side > near_to;
      a.back = side < -near_to;
    }
    Rhs basis;
    basis[0] = 1.0;
    basis.template tail<D>() = r;
    a.M = w * basis * basis.transpose();
    a.b = (w * particles.pressure[j]) * basis;
    a.low = a.high = particles.pressure[j];
    return a;
  }, [](Acc x, const Acc& y) {
    x.M += y.M;
    x.b += y.b;
    x.low = std::min(x.low, y.low);
    x.high = std::max(x.high, y.high);
    x.front = x.front || y.front;
    x.back = x.back || y.back;
    return x;
  });
  if (both_sides) *both_sides = acc.front && acc.back;
  if (acc.M(0, 0) <= 0.0) return std::numeric_limits<double>::quiet_NaN();
  const double average = acc.b(0) / acc.M(0, 0);
  Eigen::SelfAdjointEigenSolver<Moments> es(acc.M, Eigen::EigenvaluesOnly);
  const auto& ev = es.eigenvalues();
  if (!(ev(0) > kProbeFitConditionFloor * ev(D))) return average;
  // The fit carries the kernel average (the data's weighted mean) to the probe along its gradient,
  // by at most kProbeFitReachOfSpread times the spread of the pressures it fits (a clamp, so the
  // reading is continuous in the fit where it starts to act; the spread is unweighted, so a
  // particle entering the radius can move it at once while the clamp acts).
  const double fit = (acc.M.ldlt().solve(acc.b))(0);
  const double reach = kProbeFitReachOfSpread * (acc.high - acc.low);
  return average + std::clamp(fit - average, -reach, reach);
}

template double sample_pressure<2>(const ParticleSet<2>&, const Vec<2>&, double, const WallSet<2>*, double, bool*);
template double sample_pressure<3>(const ParticleSet<3>&, const Vec<3>&, double, const WallSet<3>*, double, bool*);

}  // namespace slosh::engine
