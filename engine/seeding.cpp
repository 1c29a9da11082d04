#include "engine/seeding.hpp"

#include "core/error.hpp"

#include <cmath>

namespace slosh::engine {
namespace {
// Lattice points exactly l0/2 from a wall are kept; this absorbs the round-off of the lattice sum.
constexpr double kSeedClearanceSlack = 1e-6;  // fraction of l0
}  // namespace

template <int D>
std::vector<Vec<D>> seed_fluid(const WallSet<D>& walls, const FluidRegion& region, double l0, const Vec<D>& up,
                               double& free_surface_level) {
  Vec<D> lo, hi;
  if (region.kind == FluidRegion::Kind::box) {
    lo = from3<D>(region.min);
    hi = from3<D>(region.max);
    if ((hi.array() <= lo.array()).any())
      throw InputError("fluid.region: max must exceed min on every axis");
  } else {
    const geometry::Aabb b = walls.bounds();
    if (b.is_empty()) throw InputError("fluid.region kind = \"tank\" needs at least one wall");
    lo = from3<D>(b.min);
    hi = from3<D>(b.max);
  }
  Eigen::Matrix<long, D, 1> cells;
  for (int a = 0; a < D; ++a) cells[a] = static_cast<long>(std::floor((hi[a] - lo[a]) / l0 + 1e-9));
  long total = 1;
  for (int a = 0; a < D; ++a) total *= std::max(cells[a], 0L);
  if (total > 200'000'000L)
    throw InputError(fmt::format("fluid region needs {} lattice points at l0 = {} m; increase simulation.l0", total, l0));

  const double keep_out = 0.5 * l0 * (1.0 - kSeedClearanceSlack);
  std::vector<Vec<D>> points;
  geometry::WallCandidate near[1];
  for (long flat = 0; flat < total; ++flat) {
    long rest = flat;
    Vec<D> p;
    for (int a = 0; a < D; ++a) {
      p[a] = lo[a] + (static_cast<double>(rest % cells[a]) + 0.5) * l0;
      rest /= cells[a];
    }
    if (region.kind == FluidRegion::Kind::tank && up.dot(p) > region.fill_height) continue;
    const bool inside = walls.is_inside_tank(p);
    if (!inside) {
      if (region.kind == FluidRegion::Kind::box)
        throw InputError(fmt::format("fluid.region: the box reaches outside the tank at ({:.4g}, {:.4g}{}) m; shrink the box to the tank interior or use kind = \"tank\"",
                                     p[0], p[1], D == 3 ? fmt::format(", {:.4g}", p[D - 1]) : std::string()));
      continue;
    }
    bool too_close = false;
    for (std::size_t w = 0; w < walls.size() && !too_close; ++w)
      too_close = walls.index(w).query_within(to3<D>(p), keep_out, near) > 0;
    if (!too_close) points.push_back(p);
  }
  if (points.empty())
    throw InputError("fluid.region holds no particle: it lies outside the tank, below the floor, or is thinner than l0");
  if (region.kind == FluidRegion::Kind::tank) {
    free_surface_level = region.fill_height;
  } else {
    free_surface_level = -1e300;
    for (int corner = 0; corner < (1 << D); ++corner) {
      Vec<D> c;
      for (int a = 0; a < D; ++a) c[a] = (corner >> a & 1) ? hi[a] : lo[a];
      free_surface_level = std::max(free_surface_level, up.dot(c));
    }
  }
  return points;
}

template std::vector<Vec<2>> seed_fluid<2>(const WallSet<2>&, const FluidRegion&, double, const Vec<2>&, double&);
template std::vector<Vec<3>> seed_fluid<3>(const WallSet<3>&, const FluidRegion&, double, const Vec<3>&, double&);

}  // namespace slosh::engine
