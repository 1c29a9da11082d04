#include "engine/tank_probes.hpp"

#include "core/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slosh::engine {

template <int D>
double wave_elevation(const ParticleSet<D>& particles, const Model<D>& model, const Vec<D>& start, const Vec<D>& end,
                      std::vector<double>& n) {
  const double length = (end - start).norm();
  const Vec<D> e = (end - start) / length;
  const double h = kGaugeSampleSpacing * model.l0, re = model.re;
  const int samples = static_cast<int>(std::ceil(length / h)) + 1;
  n.assign(static_cast<std::size_t>(samples), 0.0);
  // Each particle adds its kernel to the samples within re (serial: a fixed summation order).
  for (std::size_t j = 0; j < particles.size(); ++j) {
    const Vec<D> d = particles.position[j] - start;
    const double a = d.dot(e);
    const double perp2 = (d - a * e).squaredNorm();
    if (perp2 >= re * re) continue;
    const double half = std::sqrt(re * re - perp2);
    const int k0 = std::max(0, static_cast<int>(std::ceil((a - half) / h)));
    const int k1 = std::min(samples - 1, static_cast<int>(std::floor((a + half) / h)));
    for (int k = k0; k <= k1; ++k) {
      const double s = k * h - a;
      n[static_cast<std::size_t>(k)] += kernel_weight(std::sqrt(perp2 + s * s), re);
    }
  }
  const double level = model.surface_density;
  for (int k = samples - 1; k >= 0; --k) {
    const double nk = n[static_cast<std::size_t>(k)];
    if (nk < level) continue;
    if (k == samples - 1) return length;
    const double above = n[static_cast<std::size_t>(k + 1)];
    return std::min(length, k * h + h * (nk - level) / (nk - above));
  }
  return std::numeric_limits<double>::quiet_NaN();
}

template <int D>
WallQuadrature<D> make_wall_quadrature(const std::vector<double>& vertices, const std::vector<int>& faces, double spacing) {
  WallQuadrature<D> q;
  auto vertex = [&](int v) { return Eigen::Vector3d(vertices[3 * v], vertices[3 * v + 1], vertices[3 * v + 2]); };
  if constexpr (D == 2) {
    for (std::size_t f = 0; f + 1 < faces.size(); f += 2) {
      const Eigen::Vector3d a = vertex(faces[f]), b = vertex(faces[f + 1]);
      const double len = (b - a).norm();
      if (len <= 0.0) continue;
      const int m = std::max(1, static_cast<int>(std::ceil(len / spacing)));
      const Vec<2> t = ((b - a) / len).head<2>();
      const Vec<2> normal(-t.y(), t.x());
      for (int k = 0; k < m; ++k) {  // midpoints of m equal pieces
        q.point.push_back((a + (k + 0.5) / m * (b - a)).head<2>());
        q.normal.push_back(normal);
        q.area.push_back(len / m);
      }
    }
  } else {
    for (std::size_t f = 0; f + 2 < faces.size(); f += 3) {
      const Eigen::Vector3d a = vertex(faces[f]), b = vertex(faces[f + 1]), c = vertex(faces[f + 2]);
      const Eigen::Vector3d cross = (b - a).cross(c - a);
      const double area = 0.5 * cross.norm();
      if (area <= 0.0) continue;
      const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
      const int m = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
      const Eigen::Vector3d normal = cross.normalized();
      // m^2 congruent sub-triangles (m(m+1)/2 upright, m(m-1)/2 inverted), one point at each centroid.
      const Eigen::Vector3d u = (b - a) / m, v = (c - a) / m;
      for (int i = 0; i < m; ++i)
        for (int j = 0; i + j < m; ++j) {
          q.point.push_back(a + (i + 1.0 / 3.0) * u + (j + 1.0 / 3.0) * v);
          q.normal.push_back(normal);
          q.area.push_back(area / (m * m));
          if (i + j + 1 < m) {
            q.point.push_back(a + (i + 2.0 / 3.0) * u + (j + 2.0 / 3.0) * v);
            q.normal.push_back(normal);
            q.area.push_back(area / (m * m));
          }
        }
    }
  }
  return q;
}

template <int D>
void limit_to_open_side(WallQuadrature<D>& q, const geometry::WallIndex& wall, double reach) {
  // The segment starts this far (a fraction of reach) off the point's own facet, so that it does not
  // report the facet it starts on; a surface nearer than that would be a solid thinner than a
  // micrometre at l0 = 1 cm.
  constexpr double kStartOffset = 1e-6;
  q.backstop.assign(q.point.size(), {});
  parallel_for(q.point.size(), [&](std::size_t k) {
    const Eigen::Vector3d p = to3<D>(q.point[k]), n = to3<D>(q.normal[k]);
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d dir = side == 0 ? n : Eigen::Vector3d(-n);
      const Eigen::Vector3d from = p + kStartOffset * reach * dir, to = p + reach * dir;
      double t = 0.0;
      Eigen::Vector3d facing;  // the crossed face's normal, oriented towards `from`
      if (!wall.first_crossing(from, to, t, facing)) continue;
      auto& b = q.backstop[k][static_cast<std::size_t>(side)];
      b.point = from3<D>(Eigen::Vector3d(from + t * (to - from)));
      b.normal = from3<D>(facing).normalized();
    }
  });
}

template <int D>
void mark_covered_sides(WallQuadrature<D>& q, const WallSet<D>& walls, const RigidState& pose, double offset) {
  q.covered.assign(q.point.size(), {0, 0});
  parallel_for(q.point.size(), [&](std::size_t k) {
    const Eigen::Vector3d p = pose.to_world(to3<D>(q.point[k])), n = pose.R * to3<D>(q.normal[k]);
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d off = p + (side == 0 ? offset : -offset) * n;
      q.covered[k][static_cast<std::size_t>(side)] = walls.is_inside_tank(from3<D>(off)) ? 0 : 1;
    }
  });
}

template <int D>
WallLoad wall_load(const ParticleSet<D>& particles, const Model<D>& model, const WallQuadrature<D>& quad,
                   const RigidState& pose, const Eigen::Vector3d& centre, CellGrid<D>& grid) {
  WallLoad load;
  if (particles.size() == 0 || quad.point.empty()) return load;
  const double re = model.re, rho = model.fluid.density;
  // Squared distances above this are beyond re whatever the root's rounding: skipped unweighted.
  constexpr double kRootMargin = 1e-9;
  const double surely_beyond2 = re * re * (1.0 + kRootMargin);
  Vec<D> lo = particles.position[0], hi = lo;
  for (const Vec<D>& p : particles.position) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  grid.setup(lo, hi + Vec<D>::Constant(re), re);
  grid.build(particles.position);
  struct Acc {
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
    double wet = 0.0;
  };
  const Acc acc = parallel_reduce(quad.point.size(), Acc{}, [&](std::size_t k) {
    Acc a;
    const Eigen::Vector3d qw = pose.to_world(to3<D>(quad.point[k]));
    const Vec<D> q = from3<D>(qw);
    const Vec<D> nq = from3<D>(Eigen::Vector3d(pose.R * to3<D>(quad.normal[k])));
    const Vec<D> g_apparent = model.gravity - from3<D>(pose.acceleration(qw));
    double wsum[2] = {0, 0}, psum[2] = {0, 0};  // [0]: the + side (along nq), [1]: the - side
    // Each side's backstop in the world frame (a zero normal: none).
    Vec<D> stop_point[2], stop_normal[2];
    for (int side = 0; side < 2; ++side) {
      stop_point[side] = stop_normal[side] = Vec<D>::Zero();
      if (quad.backstop.empty()) continue;
      const auto& b = quad.backstop[k][static_cast<std::size_t>(side)];
      if (b.normal.squaredNorm() == 0.0) continue;
      stop_point[side] = from3<D>(pose.to_world(to3<D>(b.point)));
      stop_normal[side] = from3<D>(Eigen::Vector3d(pose.R * to3<D>(b.normal)));
    }
    for (int ax = 0; ax < D; ++ax) {
      const int raw = static_cast<int>(std::floor((q[ax] - grid.origin[ax]) / grid.cell));
      if (raw < -1 || raw > grid.dims[ax]) return a;  // no particle within re
    }
    // The cells within re of q, and a squared-distance test before the root: the particles with
    // a weight, in the same order as the full stencil's.
    grid.for_each_near_range(q, re, [&](int begin, int end) {
      for (int s = begin; s < end; ++s) {
        const int j = grid.sorted[static_cast<std::size_t>(s)];
        const Vec<D> d = particles.position[j] - q;
        if (d.squaredNorm() > surely_beyond2) continue;
        const double w = kernel_weight(d.norm(), re);
        if (w <= 0.0) continue;
        const int side = d.dot(nq) >= 0.0 ? 0 : 1;
        if (!quad.covered.empty() && quad.covered[k][static_cast<std::size_t>(side)]) continue;  // outside the fluid domain
        // Behind the wall's next surface on this side: beyond the solid, another face's fluid.
        if ((particles.position[j] - stop_point[side]).dot(stop_normal[side]) < 0.0) continue;
        wsum[side] += w;
        psum[side] += w * (particles.pressure[j] - rho * g_apparent.dot(d));
      }
    });
    const double p_plus = wsum[0] > 0.0 ? psum[0] / wsum[0] : 0.0;
    const double p_minus = wsum[1] > 0.0 ? psum[1] / wsum[1] : 0.0;
    const Eigen::Vector3d f = quad.area[k] * (p_minus - p_plus) * to3<D>(nq);
    a.f = f;
    a.m = (qw - centre).cross(f);
    a.wet = (wsum[0] > 0.0 || wsum[1] > 0.0) ? quad.area[k] : 0.0;
    return a;
  }, [](Acc x, const Acc& y) { x.f += y.f; x.m += y.m; x.wet += y.wet; return x; });
  load.force = acc.f;
  load.moment = acc.m;
  load.wetted_area = acc.wet;
  return load;
}

template double wave_elevation<2>(const ParticleSet<2>&, const Model<2>&, const Vec<2>&, const Vec<2>&, std::vector<double>&);
template double wave_elevation<3>(const ParticleSet<3>&, const Model<3>&, const Vec<3>&, const Vec<3>&, std::vector<double>&);
template WallQuadrature<2> make_wall_quadrature<2>(const std::vector<double>&, const std::vector<int>&, double);
template WallQuadrature<3> make_wall_quadrature<3>(const std::vector<double>&, const std::vector<int>&, double);
template void limit_to_open_side<2>(WallQuadrature<2>&, const geometry::WallIndex&, double);
template void limit_to_open_side<3>(WallQuadrature<3>&, const geometry::WallIndex&, double);
template void mark_covered_sides<2>(WallQuadrature<2>&, const WallSet<2>&, const RigidState&, double);
template void mark_covered_sides<3>(WallQuadrature<3>&, const WallSet<3>&, const RigidState&, double);
template WallLoad wall_load<2>(const ParticleSet<2>&, const Model<2>&, const WallQuadrature<2>&, const RigidState&, const Eigen::Vector3d&, CellGrid<2>&);
template WallLoad wall_load<3>(const ParticleSet<3>&, const Model<3>&, const WallQuadrature<3>&, const RigidState&, const Eigen::Vector3d&, CellGrid<3>&);

}  // namespace slosh::engine
