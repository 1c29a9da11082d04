#pragma once
// The particle interaction models of the enhanced PNU-MPS method, as free functions over the
// state arrays, the shared neighbour list and the wall model's virtual points. Inputs first,
// outputs last; each loop is in gather form (particle i writes only i).
//
// Conventions: r_ij = r_j - r_i; w_ij = w(|r_ij|) (eq. 3); sums run over fluid neighbours j with
// |r_ij| < re and over i's virtual wall points k. A virtual point's scalar value is
// phi_k = phi_source + pressure_offset_k (see walls.hpp); pass walls = nullptr for fluid only.
#include "core/parallel.hpp"
#include "engine/kernel_sums.hpp"
#include "engine/model.hpp"
#include "engine/neighbours.hpp"
#include "engine/walls.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace slosh::engine {

// Loops over the fluid neighbours of i within re at the current positions: f(j, r_ij, r^2). The one
// place that says which list pairs are neighbours; for loops that need neither r nor the weight.
template <int D, class F>
inline void for_each_neighbour_squared(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                                       std::size_t i, F&& f) {
  const double re2 = model.re * model.re;
  for (int s = list.begin(i); s < list.end(i); ++s) {
    const int j = list.index[s];
    const Vec<D> rij = pos[j] - pos[i];
    const double r2 = rij.squaredNorm();
    if (r2 >= re2 || r2 <= 0.0) continue;
    f(j, rij, r2);
  }
}

// The same neighbours with their distance and kernel weight: f(j, r_ij, r, w).
template <int D, class F>
inline void for_each_neighbour(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                               std::size_t i, F&& f) {
  const double re = model.re;
  for_each_neighbour_squared(model, pos, list, i, [&](int j, const Vec<D>& rij, double r2) {
    const double r = std::sqrt(r2);
    f(j, rij, r, kernel_weight(r, re));
  });
}

// Eq. 5 and eq. 20: particle number density n_i and neighbour count N_i, virtual points included.
template <int D>
void number_density(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                    const VirtualPoints<D>* walls, std::vector<double>& n_out, std::vector<int>& count_out) {
  n_out.resize(pos.size());
  count_out.resize(pos.size());
  parallel_for(pos.size(), [&](std::size_t i) {
    double n = 0.0;
    int count = 0;
    for_each_neighbour(model, pos, list, i, [&](int, const Vec<D>&, double, double w) { n += w; ++count; });
    if (walls)
      for (int k = walls->begin(i); k < walls->end(i); ++k) { n += walls->weight[k]; ++count; }
    n_out[i] = n;
    count_out[i] = count;
  });
}

// Eq. 19-20 and the asymmetry test: particle i is on the free surface when n_i < beta1 n0 and
// N_i < beta2 N0 and its neighbours (virtual points included) sit on one side of it,
// |sum r_ij w_ij| >= surface_asymmetry |F_flat| (Khayyer, Gotoh & Shao 2009). A sparse particle
// (n_i < sparse_surface n0: spray, a droplet, a lone particle with no neighbours at all) is surface
// whatever its asymmetry. Writes 1/0 per particle and returns the count.
//
// Two more conditions, where the paper is silent, keep a particle deep in the fluid off the
// surface. They matter because one wrong P = 0 inside pulls the whole tank's pressure down: in the
// 2D tank at rest (l0 = 0.01 m) a floor-corner particle displaced by a fifth of l0 lost two of its
// twelve neighbours, read as surface for one step, and the bottom-centre pressure fell 15 %, then
// rose 15 % the next step as it returned. Both look along the deficit's direction -f_i,
// f_i = sum_j w_ij r_ij (virtual points included):
//  - not toward a wall: when -f_i lies within 60 degrees (kWallSideCos) of the direction to one of
//    i's wall contacts within kWallSideReach, or has a component toward each of two or more of them
//    (a corner's tip, where no virtual point lies), the missing support is the wall model's, not
//    air's. A particle where the free surface meets a wall misses support upwards, at right angles
//    to its wall, and stays surface (30 degrees of room for a meniscus).
//  - an open cone: some fluid neighbour within re and within 45 degrees of -f_i (kOpenConeCos)
//    means the deficit is a gap in the fluid, not its edge (the "umbrella" of Marrone et al. 2010).
//    In the same tank, particles 0.14-0.26 m deep next to a gap left by the rearranging lattice
//    read as surface without it.
inline constexpr double kWallSideCos = 0.5;     // cos 60 degrees
// Only walls within this distance (in l0) count for the first test: a real free surface can face a
// wall across an air gap (a crest under a roof), and one particle spacing leaves room for none.
// The traced corner particles were 0.43 and 0.68 l0 from their walls.
inline constexpr double kWallSideReach = 1.0;
inline constexpr double kOpenConeCos = 0.7071;  // cos 45 degrees
template <int D>
std::size_t free_surface(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                         const VirtualPoints<D>* walls, const WallContacts<D>* contacts, const std::vector<double>& n,
                         const std::vector<int>& count, std::vector<std::uint8_t>& is_surface) {
  const ModelOptions& o = model.options;
  const double n_limit = o.beta1 * model.n0, count_limit = o.beta2 * model.count0;
  const double asymmetry_limit = o.surface_asymmetry * model.surface_asymmetry0;
  const double sparse_limit = o.sparse_surface * model.n0;
  is_surface.resize(pos.size());
  return parallel_reduce(pos.size(), std::size_t{0}, [&](std::size_t i) -> std::size_t {
    bool surface = n[i] < n_limit && count[i] < count_limit;
    if (surface && asymmetry_limit > 0.0 && n[i] >= sparse_limit && count[i] > 0) {
      Vec<D> f = Vec<D>::Zero();
      for_each_neighbour(model, pos, list, i, [&](int, const Vec<D>& r, double, double w) { f += w * r; });
      if (walls)
        for (int k = walls->begin(i); k < walls->end(i); ++k) f += walls->weight[k] * walls->offset[k];
      const double fn = f.norm();
      // The deficit -f points at a wall within reach, or into each of two or more (a corner's tip).
      auto toward_wall = [&] {
        bool within_angle = false, into_every_wall = true;
        int walls_near = 0;
        for (int c = 0; contacts && c < contacts->count[i]; ++c) {
          if (contacts->of(i)[c].distance > kWallSideReach * model.l0) continue;
          const double cosine = -f.dot(contacts->of(i)[c].normal);  // |normal| = 1; this is |f| cos
          within_angle = within_angle || cosine >= kWallSideCos * fn;
          into_every_wall = into_every_wall && cosine > 0.0;
          ++walls_near;
        }
        return within_angle || (walls_near >= 2 && into_every_wall);
      };
      // A fluid neighbour inside the cone around -f: a gap, not the edge.
      auto gap = [&] {
        bool found = false;
        for_each_neighbour(model, pos, list, i, [&](int, const Vec<D>& r, double d, double) { found = found || -r.dot(f) >= kOpenConeCos * d * fn; });
        return found;
      };
      surface = fn >= asymmetry_limit && !toward_wall() && !gap();
    }
    is_surface[i] = surface ? 1 : 0;
    return surface ? 1 : 0;
  }, [](std::size_t a, std::size_t b) { return a + b; });
}

// Eq. 6-7: C_i, the inverse of the moment matrix M_i = sum w r (x) r / r^2, so that the gradient
// of any linear field is exact. Where M_i is near-singular (smallest eigenvalue below
// gradient_fallback_ratio n0/d: free surface, few neighbours) C_i = (d/n0) I, the plain MPS gradient.
// Returns how many particles used the fallback.
template <int D>
std::size_t correction_matrices(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                                const VirtualPoints<D>* walls, std::vector<Mat<D>>& C) {
  C.resize(pos.size());
  const double full = model.n0 / D;
  const double threshold = model.options.gradient_fallback_ratio * full;
  return parallel_reduce(pos.size(), std::size_t{0}, [&](std::size_t i) -> std::size_t {
    Mat<D> M = Mat<D>::Zero();
    for_each_neighbour(model, pos, list, i, [&](int, const Vec<D>& r, double d, double w) {
      M.noalias() += (w / (d * d)) * r * r.transpose();
    });
    if (walls)
      for (int k = walls->begin(i); k < walls->end(i); ++k) {
        const Vec<D>& r = walls->offset[k];
        M.noalias() += (walls->weight[k] / r.squaredNorm()) * r * r.transpose();
      }
    double lowest;
    if constexpr (D == 2) {
      const double a = M(0, 0), b = M(0, 1), c = M(1, 1);
      lowest = 0.5 * (a + c) - std::sqrt(0.25 * (a - c) * (a - c) + b * b);
    } else {
      Eigen::SelfAdjointEigenSolver<Mat<3>> es;
      es.computeDirect(M, Eigen::EigenvaluesOnly);
      lowest = es.eigenvalues()(0);
    }
    if (lowest > threshold) {
      C[i] = M.inverse();
      return 0;
    }
    C[i] = (double(D) / model.n0) * Mat<D>::Identity();
    return 1;
  }, [](std::size_t a, std::size_t b) { return a + b; });
}

// Eq. 4 (and eq. 14, 33): <grad phi>_i = C_i sum (phi_j - phi_ref) r_ij w_ij / r_ij^2, with the
// virtual points' values phi_k = phi_source + pressure_offset_k. phi_ref = phi_i (the paper), or with
// GradientReference::neighbour_minimum the smallest phi among i and its fluid neighbours: the
// difference adds (phi_i - phi_ref) C_i sum r_ij w_ij / r_ij^2, zero on a complete symmetric
// neighbourhood and a repulsion from whichever neighbour is closest elsewhere.
template <int D>
inline Vec<D> gradient_at(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                          const VirtualPoints<D>* walls, const Mat<D>& C, const std::vector<double>& phi, std::size_t i,
                          GradientReference reference = GradientReference::particle) {
  Vec<D> g = Vec<D>::Zero();
  const double own = phi[i];
  double pi = own;
  if (reference == GradientReference::neighbour_minimum)  // the minimum needs no distance or weight
    for_each_neighbour_squared(model, pos, list, i, [&](int j, const Vec<D>&, double) { pi = std::min(pi, phi[j]); });
  for_each_neighbour(model, pos, list, i, [&](int j, const Vec<D>& r, double d, double w) {
    g += ((phi[j] - pi) * w / (d * d)) * r;
  });
  if (walls)
    for (int k = walls->begin(i); k < walls->end(i); ++k) {
      const int src = walls->source[k];
      const double pk = (src < 0 ? own : phi[src]) + walls->pressure_offset[k];
      const Vec<D>& r = walls->offset[k];
      g += ((pk - pi) * walls->weight[k] / r.squaredNorm()) * r;
    }
  return C * g;
}

template <int D>
void gradient(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
              const VirtualPoints<D>* walls, const std::vector<Mat<D>>& C, const std::vector<double>& phi,
              std::vector<Vec<D>>& out, GradientReference reference = GradientReference::particle) {
  out.resize(pos.size());
  parallel_for(pos.size(), [&](std::size_t i) { out[i] = gradient_at(model, pos, list, walls, C[i], phi, i, reference); });
}

// Eq. 10: L_i = (2d / (lambda n0)) sum r_ij w_ij, virtual points included.
template <int D>
void laplacian_correction_vectors(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                                  const VirtualPoints<D>* walls, std::vector<Vec<D>>& L) {
  L.resize(pos.size());
  parallel_for(pos.size(), [&](std::size_t i) {
    Vec<D> s = Vec<D>::Zero();
    for_each_neighbour(model, pos, list, i, [&](int, const Vec<D>& r, double, double w) { s += w * r; });
    if (walls)
      for (int k = walls->begin(i); k < walls->end(i); ++k) s += walls->weight[k] * walls->offset[k];
    L[i] = model.laplacian_scale * s;
  });
}

// Eq. 8 written per pair: <lap phi>_i = sum a_ij (phi_j - phi_i) with
// a_ij = (2d/(lambda n0)) w_ij - L_i . C_i r_ij w_ij / r_ij^2 (refined) or the first term alone
// (standard). The PPE matrix uses the same coefficients.
template <int D>
inline double laplacian_coefficient(double scale, double w, const Vec<D>& r, const Vec<D>* L, const Mat<D>* C) {
  double a = scale * w;
  if (L) a -= L->dot((*C) * r) * w / r.squaredNorm();
  return a;
}

// Scalar Laplacian (eq. 8), fluid neighbours and virtual points. L and C may be empty for the
// standard form.
template <int D>
void laplacian(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
               const VirtualPoints<D>* walls, const std::vector<Vec<D>>* L, const std::vector<Mat<D>>* C,
               const std::vector<double>& phi, std::vector<double>& out) {
  out.resize(pos.size());
  const double scale = model.laplacian_scale;
  parallel_for(pos.size(), [&](std::size_t i) {
    const Vec<D>* Li = L ? &(*L)[i] : nullptr;
    const Mat<D>* Ci = C ? &(*C)[i] : nullptr;
    double s = 0.0;
    for_each_neighbour(model, pos, list, i, [&](int j, const Vec<D>& r, double, double w) {
      s += laplacian_coefficient<D>(scale, w, r, Li, Ci) * (phi[j] - phi[i]);
    });
    if (walls)
      for (int k = walls->begin(i); k < walls->end(i); ++k) {
        const int src = walls->source[k];
        const double pk = (src < 0 ? phi[i] : phi[src]) + walls->pressure_offset[k];
        s += laplacian_coefficient<D>(scale, walls->weight[k], walls->offset[k], Li, Ci) * (pk - phi[i]);
      }
    out[i] = s;
  });
}

// Viscous term nu <lap u>_i (eq. 34) with the virtual velocities u_k of the no-slip wall.
template <int D>
void vector_laplacian(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                      const VirtualPoints<D>* walls, const std::vector<Vec<D>>* L, const std::vector<Mat<D>>* C,
                      const std::vector<Vec<D>>& u, std::vector<Vec<D>>& out) {
  out.resize(pos.size());
  const double scale = model.laplacian_scale;
  parallel_for(pos.size(), [&](std::size_t i) {
    const Vec<D>* Li = L ? &(*L)[i] : nullptr;
    const Mat<D>* Ci = C ? &(*C)[i] : nullptr;
    Vec<D> s = Vec<D>::Zero();
    for_each_neighbour(model, pos, list, i, [&](int j, const Vec<D>& r, double, double w) {
      s += laplacian_coefficient<D>(scale, w, r, Li, Ci) * (u[j] - u[i]);
    });
    if (walls)
      for (int k = walls->begin(i); k < walls->end(i); ++k)
        s += laplacian_coefficient<D>(scale, walls->weight[k], walls->offset[k], Li, Ci) * (walls->velocity[k] - u[i]);
    out[i] = s;
  });
}

// Velocity divergence. Eq. 13 (corrected): div u_i = trace(C_i sum r_ij (u_j - u_i)^T w / r^2).
// Eq. 24-25 (lattice): central differences of Shepard averages at r_i +- l0 e_a over i, its
// neighbours and its virtual points; a side with no support takes u_i.
template <int D>
void divergence(const Model<D>& model, Divergence kind, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                const VirtualPoints<D>* walls, const std::vector<Mat<D>>& C, const std::vector<Vec<D>>& u,
                std::vector<double>& out) {
  out.resize(pos.size());
  const double re = model.re, l0 = model.l0;
  parallel_for(pos.size(), [&](std::size_t i) {
    if (kind == Divergence::gradient) {
      Mat<D> G = Mat<D>::Zero();
      for_each_neighbour(model, pos, list, i, [&](int j, const Vec<D>& r, double d, double w) {
        G.noalias() += (w / (d * d)) * r * (u[j] - u[i]).transpose();
      });
      if (walls)
        for (int k = walls->begin(i); k < walls->end(i); ++k) {
          const Vec<D>& r = walls->offset[k];
          G.noalias() += (walls->weight[k] / r.squaredNorm()) * r * (walls->velocity[k] - u[i]).transpose();
        }
      out[i] = (C[i] * G).trace();
      return;
    }
    // The 2D sample points x = r_i +- l0 e_a, all summed in one pass over the neighbours
    // (engine/kernel_sums.hpp: four points at a time, the same bits as the scalar sum), then one
    // over the virtual points.
    const double re2 = re * re;
    constexpr int slots = detail::kLatticeSlots;
    constexpr double kFar = 1e30;  // m: the padding slots, beyond re of everything
    double x[3][slots], wsum[slots], usum[slots];
    for (int p = 0; p < slots; ++p) {
      for (int c = 0; c < 3; ++c) x[c][p] = kFar;
      wsum[p] = usum[p] = 0.0;
    }
    for (int a = 0; a < D; ++a)
      for (int sgn = 0; sgn < 2; ++sgn) {
        const int p = 2 * a + sgn;
        const Vec<D> xp = pos[i] + (sgn == 0 ? l0 : -l0) * Vec<D>::Unit(a);
        for (int c = 0; c < D; ++c) x[c][p] = xp[c];
        wsum[p] = kernel_weight_squared((pos[i] - xp).squaredNorm(), re2);
        usum[p] = wsum[p] * u[i][a];
      }
    detail::LatticeSumArgs sums;
    sums.positions = pos.data()->data();
    sums.velocities = u.data()->data();
    sums.neighbours = list.index.data() + list.begin(i);
    sums.count = list.end(i) - list.begin(i);
    for (int c = 0; c < 3; ++c) sums.x[c] = x[c];
    sums.support = wsum;
    sums.u = usum;
    sums.re2 = re2;
    detail::add_lattice_sums<D>(sums);
    if (walls && walls->count[i] > 0) {
      // The virtual points through the same loop, as i's neighbours were: their positions
      // r_i + (r_k - r_i) in the thread's scratch, their velocities where they are. Each is
      // weighed by its presence, as n_i and the Laplacian weigh it: G-StoP's support fade
      // (walls.cpp, kMirrorFadeLow), recovered as weight / w(|r_k - r_i|), 1 exactly for a point
      // at full weight and for ERP's. At full weight, a point near the water line that n_i holds
      // at 1.6 % entered these Shepard averages as a whole particle, and its fade to nothing was a
      // jump of the divergence (a one-step pulse of the PPE's source).
      thread_local std::vector<double> at, presence;
      thread_local std::vector<int> order;
      const int first = walls->begin(i), m = walls->count[i];
      const auto points = static_cast<std::size_t>(m);
      if (at.size() < D * points) at.resize(D * points);
      if (presence.size() < points) presence.resize(points);
      while (order.size() < points) order.push_back(static_cast<int>(order.size()));
      for (int q = 0; q < m; ++q) {
        const auto k = static_cast<std::size_t>(first + q);
        const Vec<D> r = pos[i] + walls->offset[k];
        for (int c = 0; c < D; ++c) at[D * static_cast<std::size_t>(q) + static_cast<std::size_t>(c)] = r[c];
        // Both models store only points with w > 0 (within re of i), so the division is safe; the
        // guard keeps a future model that stored one at w = 0 from dividing by zero (such a point
        // would be dropped here, though it could still reach a sample point r_i +- l0 e_a).
        const double w = kernel_weight(walls->offset[k].norm(), re);
        presence[static_cast<std::size_t>(q)] = w > 0.0 ? walls->weight[k] / w : 0.0;
      }
      sums.positions = at.data();
      sums.velocities = walls->velocity[static_cast<std::size_t>(first)].data();
      sums.neighbours = order.data();
      sums.count = m;
      sums.scale = presence.data();
      detail::add_lattice_sums<D>(sums);
    }
    double div = 0.0;
    for (int a = 0; a < D; ++a) {
      const double plus = wsum[2 * a] > 0.0 ? usum[2 * a] / wsum[2 * a] : u[i][a];
      const double minus = wsum[2 * a + 1] > 0.0 ? usum[2 * a + 1] / wsum[2 * a + 1] : u[i][a];
      div += (plus - minus) / (2.0 * l0);
    }
    out[i] = div;
  });
}

// Eq. 21, collision model: for each approaching pair closer than collision_distance l0,
// du_i = -(1 + b) ((u_i - u_rel) . n) n with u_rel the mass-weighted mean (equal densities here).
// A wall contact acts as a partner moving with the wall: the mirror image of i, at twice i's
// distance to the wall. Returns the number of colliding particles.
// The pairs are taken at r* (pos), the predicted positions at t + dt; the wall contacts were
// measured at contact_pos (r^n), with the walls at their pose of t, where they still are. Each
// contact's distance is carried to t + dt along its normal, the particle's move less the wall's:
//   d* = d - ((r* - r^n) - dt u_wall(x_c)) . n,   x_c = r^n + d n the contact point,
// exact for a plane at rest or translating at constant velocity, first order in the moves for an
// accelerating, curved or turning wall. Taken at r^n, a particle that moved from 0.5 l0 to 0.3 l0
// of a wall in the explicit stage (a Courant step moves it up to 0.2 l0; a moving wall may travel
// 0.5 l0 a step, kWallStepReach) met its partner a step late, and the wall guard stopped it instead.
template <int D>
std::size_t collision_velocity_change(const Model<D>& model, const WallSet<D>& wallset, double dt, const std::vector<Vec<D>>& pos,
                                      const std::vector<Vec<D>>& contact_pos, const std::vector<Vec<D>>& u,
                                      const NeighbourList& list, const WallContacts<D>& contacts, std::vector<Vec<D>>& du) {
  du.resize(pos.size());
  const double dc = model.options.collision_distance * model.l0, dc2 = dc * dc;
  const double f = 1.0 + model.options.collision_b;
  return parallel_reduce(pos.size(), std::size_t{0}, [&](std::size_t i) -> std::size_t {
    Vec<D> d = Vec<D>::Zero();
    for (int s = list.begin(i); s < list.end(i); ++s) {
      const int j = list.index[s];
      const Vec<D> rij = pos[j] - pos[i];
      const double r2 = rij.squaredNorm();
      if (r2 >= dc2 || r2 <= 0.0) continue;
      const Vec<D> nr = rij / std::sqrt(r2);
      const double approach = (u[i] - u[j]).dot(nr);  // > 0: closing in
      if (approach > 0.0) d -= f * 0.5 * approach * nr;
    }
    for (int c = 0; c < contacts.count[i]; ++c) {
      const WallContact<D>& ct = contacts.of(i)[c];
      const auto w = static_cast<std::size_t>(ct.wall);
      const Vec<D> wall_move = dt * wallset.velocity(w, contact_pos[i] + ct.distance * ct.normal);
      const double distance = ct.distance - (pos[i] - contact_pos[i] - wall_move).dot(ct.normal);  // m, at t + dt
      if (2.0 * distance >= dc) continue;
      const double approach = (u[i] - wallset.velocity(w, pos[i] + distance * ct.normal)).dot(ct.normal);
      if (approach > 0.0) d -= f * approach * ct.normal;
    }
    du[i] = d;
    return d.squaredNorm() > 0.0 ? 1 : 0;
  }, [](std::size_t a, std::size_t b) { return a + b; });
}

// Eq. 22-23, artificial viscosity: <grad Q>_i = C_i sum Q_ij r_ij w / r^2 (the gradient of eq. 4
// with Q_ij in place of P_j - P_i) with the pair pressure
//   Q_ij = -alpha rho c l0 (u_ij . r_ij) / |r_ij|^2   (Pa)
// for approaching pairs (u_ij . r_ij < 0), else 0: rho c times the closing speed u_ij . r_ij/|r_ij|,
// scaled by alpha l0/|r_ij| (von Neumann-Richtmyer's linear term, Monaghan's SPH form). The printed
// eq. 23 gives alpha rho l0 c (u_ij . r_ij) as Q_ij, Pa m^2, and the sign of an attraction; Q must
// be a pressure, positive in compression (docs/decisions.md, "Artificial viscosity").
// Before session 21 slosh divided by |r_ij| once (Pa m): the term was |r_ij|/(1 m) of this one,
// 1/200 to 1/25 at l0 = 5-20 mm (|r_ij| from l0 to 2 l0), and weakened as l0 shrank. Monaghan adds
// 0.01 h^2 to |r_ij|^2 against pairs far closer than a spacing; here the collision model parts
// pairs closer than its distance (about 0.85 l0) and the wall guard keeps a particle 0.1 l0 from a
// wall (its mirror points 0.2 l0 away), so 1/|r_ij|^2 stays bounded and the term has no floor.
template <int D>
void artificial_viscosity_gradient(const Model<D>& model, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                                   const VirtualPoints<D>* walls, const std::vector<Mat<D>>& C,
                                   const std::vector<Vec<D>>& u, std::vector<Vec<D>>& out) {
  out.resize(pos.size());
  const double q = model.options.av_alpha * model.fluid.density * model.l0 * model.av_sound_speed;
  parallel_for(pos.size(), [&](std::size_t i) {
    Vec<D> g = Vec<D>::Zero();
    auto pair = [&](const Vec<D>& r, double d, double w, const Vec<D>& uj) {
      const double closing = (uj - u[i]).dot(r);
      if (closing >= 0.0) return;
      const double Q = -q * closing / (d * d);
      g += (Q * w / (d * d)) * r;
    };
    for_each_neighbour(model, pos, list, i, [&](int j, const Vec<D>& r, double d, double w) { pair(r, d, w, u[j]); });
    if (walls)
      for (int k = walls->begin(i); k < walls->end(i); ++k)
        pair(walls->offset[k], walls->offset[k].norm(), walls->weight[k], walls->velocity[k]);
    out[i] = C[i] * g;
  });
}

}  // namespace slosh::engine
