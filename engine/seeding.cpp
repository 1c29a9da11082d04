#include "engine/seeding.hpp"

#include "core/error.hpp"

#include <cmath>
#include <map>
#include <utility>

namespace slosh::engine {
namespace {
// Lattice points exactly l0/2 from a wall are kept; this absorbs the round-off of the lattice sum.
constexpr double kSeedClearanceSlack = 1e-6;  // fraction of l0
// Near a wall that is not aligned with the lattice, a lattice point closer than l0/2 is kept when
// at least half of its l0-cell lies in the fluid (sampled on kCellSamples^D points); one closer
// than kSeedMinClearance l0 (the guard band) moves out to the band's edge. Dropping every such
// point instead leaves a void of about l0/2 along a sloped wall: in the 45-degree tank at
// l0 = 0.02 m the column then slumped by 4.5 cm (the tank is only 0.2 m wide at the water line).
// Dropping only the band's points still left 1.07 % of the 30-degree tank's water unseeded, and
// its level fell 1.5 cm as the fluid closed that gap (error 5 % at the floor, l0 = 0.01 m).
constexpr int kCellSamples = 4;
// A lattice point this close to a wall (fraction of l0) lies on it, to round-off.
constexpr double kOnWallRatio = 1e-9;
constexpr double kSeedMinClearance = 0.25;  // fraction of l0
// Lattice points a seeding may test at most (the limit it always had): 2e8 is far past any run
// this machine can afford (some 40 GB of particle state at 2 KB a particle).
constexpr double kMaxLatticePoints = 2e8;
// An axis counts as across gravity (the lattice is centred along it) when the up direction's
// component along it is at most this: every horizontal axis of an axis-aligned gravity, and none
// that gravity has a real share of.
constexpr double kAcrossGravity = 1e-6;
}  // namespace

template <int D>
std::vector<Vec<D>> seed_fluid(const WallSet<D>& walls, const FluidRegion& region, double l0, const Vec<D>& up,
                               Packing packing, double& free_surface_level) {
  Vec<D> lo, hi;
  if (region.kind == FluidRegion::Kind::box) {
    lo = from3<D>(region.min);
    hi = from3<D>(region.max);
    if ((hi.array() <= lo.array()).any())
      throw InputError("fluid.region: max must exceed min on every axis");
  } else if (region.kind == FluidRegion::Kind::vessel) {
    const geometry::Aabb b = walls.index(static_cast<std::size_t>(region.vessel_wall)).bounds();
    lo = from3<D>(walls.state(static_cast<std::size_t>(region.vessel_wall)).to_world(b.min)).cwiseMin(
        from3<D>(walls.state(static_cast<std::size_t>(region.vessel_wall)).to_world(b.max)));
    hi = from3<D>(walls.state(static_cast<std::size_t>(region.vessel_wall)).to_world(b.min)).cwiseMax(
        from3<D>(walls.state(static_cast<std::size_t>(region.vessel_wall)).to_world(b.max)));
  } else {
    const geometry::Aabb b = walls.bounds();
    if (b.is_empty()) throw InputError("fluid.region kind = \"tank\" needs at least one wall");
    lo = from3<D>(b.min);
    hi = from3<D>(b.max);
    // A closed tank filled to its lid has no free surface: the pressure is then fixed nowhere, the
    // solve has no unique answer, and the run blows up within a few steps.
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (!walls.is_closed(w)) continue;
      const geometry::Aabb body = walls.index(w).bounds();
      double top = -1e300;
      for (int corner = 0; corner < 8; ++corner) top = std::max(top, up.dot(from3<D>(walls.state(w).to_world(body.corner(corner)))));
      const double lowest = std::min(region.level_at(lo[0]), region.level_at(hi[0]));
      if (lowest >= top) {
        // Heights are measured along -gravity; say so when that is not the vertical axis (a
        // gravity pointing up or sideways is the likelier mistake). + 0.0 prints -0 as 0.
        const bool vertical = std::abs(up[D - 1] - 1.0) < 1e-12;
        const std::string along = vertical ? std::string()
                                           : fmt::format(" (heights along -gravity, ({:.3g}{}))", up[0] + 0.0,
                                                         D == 3 ? fmt::format(", {:.3g}, {:.3g}", up[1] + 0.0, up[2] + 0.0) : fmt::format(", {:.3g}", up[1] + 0.0));
        throw InputError(fmt::format("fluid.region.fill_height = {:.4g} m reaches the top of the tank '{}' ({:.4g} m){}: a closed tank "
                                     "filled to its lid has no free surface, so its pressure is undetermined; fill below {:.4g} m{}",
                                     region.fill_height, walls.name(w), top + 0.0, along, top + 0.0,
                                     vertical ? "" : ", or check simulation.gravity (it points down, along -y in 2D and -z in 3D, by default)"));
      }
      break;  // the first closed wall is the tank
    }
  }
  // The conventional cell of the packing and its points (fractions of the cell): one point in an
  // l0 cube for the simple-cubic lattice; two in an a x a sqrt(3) rectangle (hexagonal, a =
  // l0 sqrt(2/sqrt(3))) or four in a cube of edge 4^(1/3) l0 (face-centred cubic), so that each
  // particle has the volume l0^d in every packing. The vertical axis is the last one.
  Vec<D> cell_size = Vec<D>::Constant(l0);
  std::vector<Vec<D>> basis;
  if (packing == Packing::close_packed) {
    if constexpr (D == 2) {
      const double a = l0 * std::sqrt(2.0 / std::sqrt(3.0));
      cell_size = Vec<D>(a, a * std::sqrt(3.0));
      basis = {Vec<D>(0, 0), Vec<D>(0.5, 0.5)};
    } else {
      cell_size = Vec<D>::Constant(std::cbrt(4.0) * l0);
      basis = {Vec<D>(0, 0, 0), Vec<D>(0.5, 0.5, 0), Vec<D>(0.5, 0, 0.5), Vec<D>(0, 0.5, 0.5)};
    }
    // The first points sit l0/2 from the region's lower faces, as in the simple-cubic lattice.
    for (Vec<D>& f : basis) f += (0.5 * l0 / cell_size.array()).matrix();
  } else {
    basis = {Vec<D>::Constant(0.5)};
  }
  // The lattice's size, counted in floating point first: a region in millimetres read as metres
  // (scale = 1000) asked for 4.6e21 points, which overflowed a 64-bit count past the limit, and the
  // seeding then tested points for hours.
  Vec<D> cell_count;  // cells along each axis, whole numbers held as doubles
  double points_needed = static_cast<double>(basis.size());
  for (int a = 0; a < D; ++a) {
    cell_count[a] = std::max(std::ceil((hi[a] - lo[a]) / cell_size[a] - 1e-9), 0.0);
    points_needed *= cell_count[a];
  }
  if (points_needed > kMaxLatticePoints) {
    std::string extent;
    for (int a = 0; a < D; ++a) extent += fmt::format("{}{:.4g}", a ? " x " : "", hi[a] - lo[a]);
    throw InputError(fmt::format("the fluid region spans {} m and needs {:.3g} lattice points at l0 = {} m: if a mesh wall is in "
                                 "millimetres, give it scale = 0.001 (slosh check-mesh shows its extent); otherwise increase "
                                 "simulation.l0", extent, points_needed, l0));
  }
  const Eigen::Matrix<long, D, 1> cells = cell_count.template cast<long>();  // below the limit: exact
  // Across gravity the lattice is centred in the region: its first points sit l0/2 from the lower
  // faces, and the last one that keeps l0/2 from the upper faces may sit up to 1.5 l0 from them; the
  // lattice moves by half the difference, so both sides get the same gap. A tank at rest whose width
  // is not a multiple of l0 otherwise starts lopsided and sloshes: the 0.5 m tank at l0 = 0.03 m
  // had gaps of 0.015 and 0.035 m, and reached 0.075 m/s rms and a 70 N/m side load within 1 s.
  // Along gravity the first row stays l0/2 above the floor (the fill height sets the top).
  Vec<D> shift = Vec<D>::Zero();
  // A box region is placed by its corners (a dam-break column against a wall starts l0/2 from
  // it): only a tank's or a vessel's fill is centred.
  for (int a = 0; a < D && region.kind != FluidRegion::Kind::box; ++a) {
    if (std::abs(up[a]) > kAcrossGravity) continue;
    double first = 1e300, last = -1e300;
    for (const Vec<D>& f : basis) {
      const double lowest = f[a] * cell_size[a];
      // The last point of this sublattice that keeps l0/2 (less the slack) from the upper face.
      const double room = hi[a] - lo[a] - 0.5 * l0 * (1.0 - kSeedClearanceSlack) - lowest;
      if (room < 0.0) continue;
      first = std::min(first, lowest);
      last = std::max(last, lowest + std::floor(room / cell_size[a]) * cell_size[a]);
    }
    if (last < first) continue;
    shift[a] = 0.5 * ((hi[a] - lo[a] - last) - first);
    if (std::abs(shift[a]) < kSeedClearanceSlack * l0) shift[a] = 0.0;  // a width of whole cells, to round-off
  }
  const long total = static_cast<long>(points_needed);

  // Inside the fluid region (before the clearance rules): the tank's interior, or a vessel's cavity.
  const double reach = (hi - lo).norm() + l0;
  auto in_region = [&](const Vec<D>& q) {
    if (region.kind != FluidRegion::Kind::vessel) return walls.is_inside_tank(q);
    const std::size_t v = static_cast<std::size_t>(region.vessel_wall);
    if (walls.index(v).contains(walls.state(v).to_body(to3<D>(q)))) return false;  // in the glass itself
    // Enclosed from below and on every horizontal side: each ray meets the vessel.
    Vec<D> dirs[5];
    int count = 0;
    dirs[count++] = -up;
    for (int a = 0; a < D; ++a) {
      Vec<D> e = Vec<D>::Zero();
      e[a] = 1.0;
      e -= e.dot(up) * up;
      if (e.norm() < 0.5) continue;  // the vertical axis
      e.normalize();
      dirs[count++] = e;
      dirs[count++] = -e;
    }
    for (int k = 0; k < count; ++k) {
      double t;
      Eigen::Vector3d n;
      if (!walls.first_crossing(v, to3<D>(q), to3<D>(Vec<D>(q + reach * dirs[k])), t, n)) return false;
    }
    return true;
  };
  const double keep_out = 0.5 * l0 * (1.0 - kSeedClearanceSlack);
  const double guard = kSeedMinClearance * l0;
  // The nearest wall point within radius of q over all walls: its wall's index, or -1 if none.
  auto nearest_within = [&](const Vec<D>& q, double radius, geometry::WallCandidate& best) {
    int wall = -1;
    geometry::WallCandidate c[1];
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (walls.query_within(w, to3<D>(q), radius, c) > 0 && (wall < 0 || c[0].distance < best.distance)) {
        best = c[0];
        wall = static_cast<int>(w);
      }
    return wall;
  };
  // q moved to the guard band's edge from the wall point foot along the unit vector dir, if it may
  // stand there: in the fluid, below the fill, clear of every wall's band.
  auto stand_off = [&](Vec<D>& q, const Vec<D>& foot, const Vec<D>& dir) {
    const Vec<D> moved = foot + guard * (1.0 + kSeedClearanceSlack) * dir;
    geometry::WallCandidate c;
    if (nearest_within(moved, guard, c) >= 0 || !in_region(moved)) return false;
    if (region.kind != FluidRegion::Kind::box && up.dot(moved) > region.level_at(moved[0])) return false;
    q = moved;
    return true;
  };
  auto move_out_of_guard_band = [&](Vec<D>& q) {
    geometry::WallCandidate c;
    if (nearest_within(q, guard, c) < 0) return true;
    const Vec<D> foot = from3<D>(c.point);
    const Vec<D> away = c.distance > kSeedClearanceSlack * l0 ? Vec<D>((q - foot) / c.distance) : from3<D>(c.face_normal);
    return stand_off(q, foot, away);
  };
  // A lattice point on a wall (a slope through lattice points, as at 45 degrees) has exactly half
  // its cell in the fluid, and round-off decides which side the inside test and the face normal
  // put it on: the 45-degree tank kept 26 of the 40 on one slope and 1 of the 40 on the other,
  // and its level fell 0.75 cm. Every other such point of each wall primitive is kept, moved out
  // to the band's edge on whichever side is fluid, so that together they stand for their half cells.
  std::map<std::pair<int, int>, int> on_wall_seen;
  auto seed_on_wall = [&](Vec<D>& q, const geometry::WallCandidate& on, int wall) {
    const int seen = on_wall_seen[{wall, on.primitive}]++;
    if (seen % 2 != 0) return false;
    const Vec<D> foot = from3<D>(on.point), normal = from3<D>(on.face_normal);
    const double first = (seen / 2) % 2 == 0 ? 1.0 : -1.0;  // a baffle with fluid on both sides gets both
    return stand_off(q, foot, first * normal) || stand_off(q, foot, -first * normal);
  };
  std::vector<Vec<D>> points;
  double top_row = -1e300;  // height (up . x) of the highest lattice row seeded
  for (long flat = 0; flat < total; ++flat) {
    long rest = flat / static_cast<long>(basis.size());
    const Vec<D>& fraction = basis[static_cast<std::size_t>(flat % static_cast<long>(basis.size()))];
    Vec<D> p;
    for (int a = 0; a < D; ++a) {
      p[a] = lo[a] + shift[a] + (static_cast<double>(rest % cells[a]) + fraction[a]) * cell_size[a];
      rest /= cells[a];
    }
    // Points within l0/2 of the region's upper faces belong to the next region (kept l0/2 clear, as the lower faces are).
    if ((p.array() > hi.array() - 0.5 * l0 * (1.0 - kSeedClearanceSlack)).any()) continue;
    // A row whose height is a flat fill's height has half its cells below it, and is kept (the
    // half-cell rule of the walls below); the slack makes that so whatever the round-off of the
    // lattice sum (0.15 m at l0 = 0.02 m kept its row, 0.41 m did not). A tilted fill keeps the
    // exact test: its validated seed (sloshing-free-2d, 3,001 particles) stays as it was.
    const double level_slack = region.surface_slope == 0.0 ? kSeedClearanceSlack * l0 : 0.0;
    if (region.kind != FluidRegion::Kind::box && up.dot(p) > region.level_at(p[0]) + level_slack) continue;
    const double row_height = up.dot(p);  // before any move off a wall
    // One query per lattice point: its nearest wall within l0/2, if any.
    geometry::WallCandidate nearest{};  // read only when nearest_within found a wall
    const int nearest_wall = nearest_within(p, keep_out, nearest);
    const bool too_close = nearest_wall >= 0;
    if (too_close && nearest.distance <= kOnWallRatio * l0) {
      if (seed_on_wall(p, nearest, nearest_wall)) {
        points.push_back(p);
        top_row = std::max(top_row, row_height);
      }
      continue;
    }
    const bool inside = in_region(p);
    if (!inside) {
      if (region.kind == FluidRegion::Kind::box)
        throw InputError(fmt::format("fluid.region: the box reaches outside the tank (the first closed wall), or into a solid wall in it, "
                                     "at ({:.4g}, {:.4g}{}) m; shrink the box to the tank's open interior or use kind = \"tank\"",
                                     p[0], p[1], D == 3 ? fmt::format(", {:.4g}", p[D - 1]) : std::string()));
      continue;
    }
    if (too_close) {
      // Fraction of the point's cell inside the tank (and below the fill height).
      int inside = 0, total_samples = 0;
      const int kz = D == 3 ? kCellSamples : 1;
      for (int a = 0; a < kCellSamples; ++a)
        for (int b = 0; b < kCellSamples; ++b)
          for (int c = 0; c < kz; ++c) {
            Vec<D> q = p;
            q[0] += ((a + 0.5) / kCellSamples - 0.5) * l0;
            q[1] += ((b + 0.5) / kCellSamples - 0.5) * l0;
            if constexpr (D == 3) q[2] += ((c + 0.5) / kCellSamples - 0.5) * l0;
            ++total_samples;
            if (region.kind != FluidRegion::Kind::box && up.dot(q) > region.level_at(q[0])) continue;
            if (in_region(q)) ++inside;
          }
      if (2 * inside < total_samples) continue;
      // A point in the guard band still stands for its cell's fluid: it moves out to the band's
      // edge along the normal of its nearest wall, and is dropped only where that lands it in
      // another wall's band (the tip of an acute corner) or outside.
      if (!move_out_of_guard_band(p)) continue;
    }
    points.push_back(p);
    top_row = std::max(top_row, row_height);
  }
  if (points.empty())
    throw InputError("fluid.region holds no particle: it lies outside the tank, below the floor, or is thinner than l0");
  if (region.kind != FluidRegion::Kind::box && region.surface_slope == 0.0) {
    // A flat fill stands where its top row's cells end, half a row spacing above the row: the
    // lattice holds whole rows, so a fill height between two row tops is rounded to the nearer
    // (0.15 m at l0 = 0.02 m holds 8 rows, 0.16 m of water). The seeded level, not the asked one,
    // is what the initial pressure and the run's reports must use (scene/build.cpp warns when
    // they differ by more than kLevelRoundingWarning).
    // Rows are level only when gravity runs along a lattice axis; under a tilted gravity the
    // highest point lies at the fill height itself, and the fill height stands.
    int vertical = -1;
    for (int a = 0; a < D; ++a)
      if (std::abs(std::abs(up[a]) - 1.0) < kAcrossGravity) vertical = a;
    if (vertical >= 0) {
      // Half a row spacing: l0/2 on the square lattice; a quarter of the cell on the close
      // packings, whose cells hold two rows along every axis.
      const double half_row = packing == Packing::close_packed ? 0.25 * cell_size[vertical] : 0.5 * l0;
      free_surface_level = top_row + half_row;
    } else {
      free_surface_level = region.fill_height;
    }
  } else if (region.kind != FluidRegion::Kind::box) {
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

template std::vector<Vec<2>> seed_fluid<2>(const WallSet<2>&, const FluidRegion&, double, const Vec<2>&, Packing, double&);
template std::vector<Vec<3>> seed_fluid<3>(const WallSet<3>&, const FluidRegion&, double, const Vec<3>&, Packing, double&);

}  // namespace slosh::engine
