#include "engine/kernel_sums.hpp"
#include "engine/operators.hpp"
#include "engine/ppe.hpp"
#include "engine/walls.hpp"
#include "geometry/mesh.hpp"
#include "geometry/primitives.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

using namespace slosh::engine;
namespace geo = slosh::geometry;

TEMPLATE_TEST_CASE_SIG("stamp frame is orthonormal, right-handed and maps e_x onto the wall normal", "[walls]", ((int D), D), 2, 3) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  std::vector<Vec<D>> normals = {Vec<D>::UnitX(), -Vec<D>::UnitX(), Vec<D>::UnitY(), -Vec<D>::UnitY()};
  for (int k = 0; k < 200; ++k) {
    Vec<D> n;
    for (int a = 0; a < D; ++a) n[a] = g(rng);
    normals.push_back(n.normalized());
  }
  for (const Vec<D>& n : normals) {
    const Mat<D> R = stamp_frame<D>(n);
    INFO("n = " << n.transpose());
    REQUIRE((R * R.transpose() - Mat<D>::Identity()).norm() < 1e-12);
    REQUIRE(R.determinant() == Approx(1.0).margin(1e-12));
    REQUIRE((R * Vec<D>::UnitX() - n).norm() < 1e-12);
  }
}

namespace {

// G-StoP's mirror sums (engine/kernel_sums.hpp) on a random cloud: neighbours around the origin,
// mirror points among them (some farther than re from every neighbour), padded as walls.cpp pads.
template <int D>
struct MirrorSumCase {
  static constexpr double re = 0.021;  // m
  int points;
  std::vector<double> positions, velocities;  // D per particle
  std::vector<int> neighbours;
  std::vector<double> x[3], support, u[3];  // 4 * groups each
  explicit MirrorSumCase(int points_, unsigned seed) : points(points_) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> box(-2.6 * re / 2.1, 2.6 * re / 2.1), speed(-1.0, 1.0);
    const int n = 60;
    for (int j = 0; j < n * D; ++j) positions.push_back(box(rng)), velocities.push_back(speed(rng));
    for (int j = 0; j < n; j += 1 + j % 2) neighbours.push_back(j);  // a subset, out of order below
    std::shuffle(neighbours.begin(), neighbours.end(), rng);
    const int padded = 4 * groups();
    for (int a = 0; a < 3; ++a) x[a].assign(static_cast<std::size_t>(padded), 1e30), u[a].assign(static_cast<std::size_t>(padded), 0.0);
    support.assign(static_cast<std::size_t>(padded), 0.0);
    for (int p = 0; p < points; ++p) {
      for (int a = 0; a < D; ++a) x[a][static_cast<std::size_t>(p)] = 1.5 * box(rng);
      support[static_cast<std::size_t>(p)] = 0.25 * (p + 1);  // sums are added to what is there
      for (int a = 0; a < D; ++a) u[a][static_cast<std::size_t>(p)] = speed(rng);
    }
  }
  int groups() const { return (points + 3) / 4; }
  detail::MirrorSumArgs args() {
    detail::MirrorSumArgs g;
    g.positions = positions.data();
    g.velocities = velocities.data();
    g.neighbours = neighbours.data();
    g.count = static_cast<int>(neighbours.size());
    g.groups = groups();
    g.support = support.data();
    for (int a = 0; a < 3; ++a) g.x[a] = x[a < D ? a : D - 1].data(), g.u[a] = u[a < D ? a : D - 1].data();
    g.inv_re2 = 1.0 / (re * re);
    return g;
  }
};

}  // namespace

TEMPLATE_TEST_CASE_SIG("G-StoP's mirror sums equal the kernel sums, and the AVX2 path gives the baseline's bits", "[walls]",
                       ((int D), D), 2, 3) {
  for (int points : {1, 4, 7, 22, 45}) {
    INFO(points << " mirror points");
    MirrorSumCase<D> base(points, 11u + static_cast<unsigned>(points));
    // The reference: kernel_weight_squared summed in the same order, scalar.
    std::vector<double> support = base.support, u[D];
    for (int a = 0; a < D; ++a) u[a] = base.u[a];
    const double re2 = MirrorSumCase<D>::re * MirrorSumCase<D>::re;
    int beyond = 0;
    for (int p = 0; p < points; ++p) {
      const auto q = static_cast<std::size_t>(p);
      bool reached = false;
      for (int j : base.neighbours) {
        double r2 = 0.0;
        for (int a = 0; a < D; ++a) r2 += std::pow(base.positions[static_cast<std::size_t>(D * j + a)] - base.x[a][q], 2);
        const double w = kernel_weight_squared(r2, re2);
        reached = reached || w > 0.0;
        support[q] += w;
        for (int a = 0; a < D; ++a) u[a][q] += w * base.velocities[static_cast<std::size_t>(D * j + a)];
      }
      beyond += reached ? 0 : 1;
    }
    MirrorSumCase<D> avx = base;
    detail::add_mirror_sums_baseline<D>(base.args());
    for (int p = 0; p < 4 * base.groups(); ++p) {
      const auto q = static_cast<std::size_t>(p);
      if (p >= points) {  // padding: nothing reaches it
        REQUIRE(base.support[q] == 0.0);
        for (int a = 0; a < D; ++a) REQUIRE(base.u[a][q] == 0.0);
        continue;
      }
      REQUIRE(base.support[q] == Approx(support[q]).epsilon(1e-13));
      for (int a = 0; a < D; ++a) REQUIRE(base.u[a][q] == Approx(u[a][q]).epsilon(1e-13).margin(1e-13));
    }
    if (points >= 22) REQUIRE(beyond > 0);  // the cloud also tests points nobody reaches
    if (!detail::cpu_has_avx2()) {
      WARN("this CPU has no AVX2: only the baseline path was tested");
      continue;
    }
    detail::add_mirror_sums_avx2<D>(avx.args());
    for (std::size_t q = 0; q < base.support.size(); ++q) {
      REQUIRE(avx.support[q] == base.support[q]);
      for (int a = 0; a < D; ++a) REQUIRE(avx.u[a][q] == base.u[a][q]);
    }
  }
}

namespace {

template <int D>
struct FloorCase {
  Model<D> model;
  WallSet<D> walls;
  std::vector<Vec<D>> pts;
  WallContacts<D> contacts;
  VirtualPoints<D> points;
  NeighbourList list;
};

// A lattice particle a height d above the floor of a unit box tank, amid a block of lattice fluid
// around it (virtual points are placed only where their mirror image has fluid). Particle 0 is the
// one under test.
template <int D>
FloorCase<D> floor_case(const std::string& stamp, double d_over_l0) {
  FloorCase<D> c;
  ModelOptions o;
  o.l0 = 0.01;
  o.stamp = stamp;
  o.reference_packing = Packing::lattice;  // the stamp continues the simple-cubic lattice
  Vec<D> g = Vec<D>::Zero();
  g[D - 1] = -9.81;
  c.model = compile_model<D>(o, FluidOptions{}, g, 0.4);
  if constexpr (D == 2) c.walls.add("tank", geo::make_segment_index(geo::make_rectangle(Vec<2>(0, 0), Vec<2>(1, 1))), true);
  else c.walls.add("tank", geo::make_triangle_index(geo::make_box(Vec<3>(0, 0, 0), Vec<3>(1, 1, 1))), true);
  const double l0 = o.l0;
  Vec<D> p = Vec<D>::Constant(50.5 * l0);
  p[D - 1] = d_over_l0 * l0;
  c.pts = {p};
  const int lateral = 5, rows = 8;
  for (int i = -lateral; i <= lateral; ++i)
    for (int k = (D == 3 ? -lateral : 0); k <= (D == 3 ? lateral : 0); ++k)
      for (int j = 0; j < rows; ++j) {
        Vec<D> q = p;
        q[0] += i * l0;
        if constexpr (D == 3) q[1] += k * l0;
        q[D - 1] = (j + 0.5) * l0;
        if ((q - p).norm() > 1e-12) c.pts.push_back(q);
      }
  c.contacts.resize(c.pts.size());
  c.contacts.invalidate();
  update_contacts(c.walls, c.model, c.pts, c.contacts);
  c.list = slosh::test::neighbours_of<D>(c.pts, c.model.list_radius);
  make_wall_model<D>("gstop")->build(c.model, c.walls, c.pts, std::vector<Vec<D>>(c.pts.size(), Vec<D>::Zero()), c.list, c.contacts, c.points);
  return c;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("paper stamp: 9 points in 3D, 3 in 2D, all in the plane mirroring the particle", "[walls]", ((int D), D), 2, 3) {
  const FloorCase<D> c = floor_case<D>("paper", 0.5);
  REQUIRE(c.contacts.count[0] == 1);
  const WallContact<D>& ct = c.contacts.of(0)[0];
  CHECK(ct.distance == Approx(0.005).epsilon(1e-12));
  CHECK(ct.normal[D - 1] == Approx(-1.0));
  REQUIRE(c.points.count[0] == (D == 3 ? 9 : 3));
  for (int k = c.points.begin(0); k < c.points.end(0); ++k) {
    CHECK(c.points.offset[k].dot(ct.normal) == Approx(2.0 * ct.distance).epsilon(1e-12));  // eq. 32: 2 n_i
    CHECK(c.points.source[k] == -1);
    // eq. 33: P_k - P_i = rho g . (r_k - r_i) = rho g 2d below the particle
    CHECK(c.points.pressure_offset[k] == Approx(1000.0 * 9.81 * 2.0 * 0.005).epsilon(1e-12));
  }
}

TEMPLATE_TEST_CASE_SIG("layered stamp restores the full lattice density at every distance from the wall", "[walls]", ((int D), D), 2, 3) {
  // A lattice particle at a wall distance of (k + 1/2) l0 misses the lattice points behind the
  // wall; the layered stamp places exactly those, so n_i (fluid lattice + virtual) equals n0.
  for (double d : {0.5, 1.5}) {
    const FloorCase<D> c = floor_case<D>("layered", d);
    const double l0 = c.model.l0;
    double n_fluid = 0;
    const int reach = 3;
    for (int i = -reach; i <= reach; ++i)
      for (int j = -reach; j <= reach; ++j)
        for (int k = (D == 3 ? -reach : 0); k <= (D == 3 ? reach : 0); ++k) {
          if (i == 0 && j == 0 && k == 0) continue;
          Vec<D> off;
          off[0] = i * l0;
          if constexpr (D == 3) { off[1] = k * l0; off[2] = j * l0; } else off[1] = j * l0;
          if (c.pts[0][D - 1] + off[D - 1] < 0.0) continue;  // behind the floor: no fluid there
          n_fluid += kernel_weight(off.norm(), c.model.re);
        }
    double n_virtual = 0;
    for (int k = c.points.begin(0); k < c.points.end(0); ++k) n_virtual += c.points.weight[k];
    INFO("d = " << d << " l0");
    CHECK(n_fluid + n_virtual == Approx(c.model.n0).epsilon(1e-12));
  }
}

TEMPLATE_TEST_CASE_SIG("layered stamp: every lattice point within re, in the loop's order, whatever the distance", "[walls]", ((int D), D), 2,
                       3) {
  // GStoP::build walks only the lateral pairs a layer can reach (walls.cpp, ReachSets); the points
  // must be those of the full loop over layers m, then a, then b, that lie within re. The
  // distances include ones whose layers land just inside and just outside re for some pair.
  for (double d : {0.1, 0.14, 0.3, 0.5, 0.77, 1.0, 1.3, 1.5, 1.9}) {
    const FloorCase<D> c = floor_case<D>("layered", d);
    REQUIRE(c.contacts.count[0] == 1);
    const WallContact<D>& ct = c.contacts.of(0)[0];
    const Mat<D> frame = stamp_frame<D>(ct.normal);
    const double l0 = c.model.l0, re = c.model.re;
    const int layers = static_cast<int>(std::ceil(re / l0 - 0.5)), half = static_cast<int>(std::floor(re / l0));
    std::vector<Vec<D>> expected;
    for (int m = 0; m < layers; ++m)
      for (int a = -half; a <= half; ++a)
        for (int b = (D == 3 ? -half : 0); b <= (D == 3 ? half : 0); ++b) {
          Vec<D> off = (ct.distance + (0.5 + m) * l0) * ct.normal + a * l0 * frame.col(1);
          if constexpr (D == 3) off += b * l0 * frame.col(2);
          if (off.norm() < re) expected.push_back(off);
        }
    INFO("d = " << d << " l0");
    REQUIRE(c.points.count[0] == static_cast<int>(expected.size()));
    for (int k = 0; k < c.points.count[0]; ++k) CHECK((c.points.offset[c.points.begin(0) + k] - expected[k]).norm() < 1e-12 * l0);
  }
}

TEMPLATE_TEST_CASE_SIG("the lattice divergence with virtual points gives the bits of its scalar sums", "[walls][operators]", ((int D), D), 2,
                       3) {
  // Each particle's value must be that of the plain loop: the Shepard sums at r_i +- l0 e_a over i,
  // its neighbours in list order, then its virtual points in order, each weighed by its presence
  // (G-StoP's support fade, as n_i and the Laplacian weigh it: weight / w(|r_k - r_i|)).
  FloorCase<D> c = floor_case<D>("layered", 0.7);
  const std::size_t n = c.pts.size();
  std::vector<Vec<D>> u(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < D; ++a) u[i][a] = std::sin(37.0 * c.pts[i][a] + a) + 0.3 * c.pts[i][(a + 1) % D] / c.model.l0;
  make_wall_model<D>("gstop")->build(c.model, c.walls, c.pts, u, c.list, c.contacts, c.points);
  int with_points = 0, faded = 0;
  for (std::size_t i = 0; i < n; ++i) with_points += c.points.count[i] > 0 ? 1 : 0;
  auto presence = [&](int k) {
    const auto q = static_cast<std::size_t>(k);
    return c.points.weight[q] / kernel_weight(c.points.offset[q].norm(), c.model.re);
  };
  for (std::size_t i = 0; i < n; ++i)
    for (int k = c.points.begin(i); k < c.points.end(i); ++k)
      if (presence(k) < 1.0) ++faded;
  REQUIRE(with_points > 10);
  REQUIRE(faded > 0);  // the block's edges: mirrors with part of their support, so the fade is tested
  std::vector<double> div;
  divergence(c.model, Divergence::lattice, c.pts, c.list, &c.points, std::vector<Mat<D>>(n, Mat<D>::Identity()), u, div);
  const double l0 = c.model.l0, re2 = c.model.re * c.model.re;
  for (std::size_t i = 0; i < n; ++i) {
    double expected = 0.0;
    for (int a = 0; a < D; ++a) {
      double side[2];
      for (int sgn = 0; sgn < 2; ++sgn) {
        const Vec<D> xp = c.pts[i] + (sgn == 0 ? l0 : -l0) * Vec<D>::Unit(a);
        double wsum = kernel_weight_squared((c.pts[i] - xp).squaredNorm(), re2);
        double usum = wsum * u[i][a];
        for (int s = c.list.begin(i); s < c.list.end(i); ++s) {
          const auto j = static_cast<std::size_t>(c.list.index[static_cast<std::size_t>(s)]);
          const double w = kernel_weight_squared((c.pts[j] - xp).squaredNorm(), re2);
          wsum += w;
          usum += w * u[j][a];
        }
        for (int k = c.points.begin(i); k < c.points.end(i); ++k) {
          const Vec<D> r = c.pts[i] + c.points.offset[static_cast<std::size_t>(k)];
          const double w = kernel_weight_squared((r - xp).squaredNorm(), re2) * presence(k);
          wsum += w;
          usum += w * c.points.velocity[static_cast<std::size_t>(k)][a];
        }
        side[sgn] = wsum > 0.0 ? usum / wsum : u[i][a];
      }
      expected += (side[0] - side[1]) / (2.0 * l0);
    }
    INFO("particle " << i << " with " << c.points.count[i] << " virtual points");
    REQUIRE(div[i] == expected);
  }
}

TEST_CASE("a particle in a box corner gets one contact per wall and no double-stamped point", "[walls]") {
  ModelOptions o;
  o.l0 = 0.01;
  o.stamp = "paper";
  const Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.4);
  WallSet<2> walls;
  walls.add("tank", geo::make_segment_index(geo::make_rectangle(Vec<2>(0, 0), Vec<2>(1, 1))), true);
  std::vector<Vec<2>> pts;  // a block of lattice fluid in the corner; particle 0 sits in the corner itself
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i) pts.emplace_back((i + 0.5) * 0.01, (j + 0.5) * 0.01);
  WallContacts<2> contacts;
  contacts.resize(pts.size());
  contacts.invalidate();
  update_contacts(walls, model, pts, contacts);
  REQUIRE(contacts.count[0] == 2);
  VirtualPoints<2> vp;
  const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
  make_wall_model<2>("gstop")->build(model, walls, pts, std::vector<Vec<2>>(pts.size(), Vec<2>::Zero()), list, contacts, vp);
  // The paper's stamps at a corner particle: the floor places (-1,-1), (0,-1), (1,-1) (in l0), the
  // side wall (-1,0), (-1,1); its (-1,-1) lies behind the floor and is not placed twice.
  REQUIRE(vp.count[0] == 5);
  for (int a = vp.begin(0); a < vp.end(0); ++a)
    for (int b = a + 1; b < vp.end(0); ++b) CHECK((vp.offset[a] - vp.offset[b]).norm() > 1e-6);
}

TEMPLATE_TEST_CASE_SIG("ERP mirror: the reflection is orthogonal and its own inverse", "[walls]", ((int D), D), 2, 3) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g;
  for (int k = 0; k < 100; ++k) {
    Vec<D> n;
    for (int a = 0; a < D; ++a) n[a] = g(rng);
    n.normalize();
    const Mat<D> R = reflection_matrix<D>(n);
    REQUIRE((R * R.transpose() - Mat<D>::Identity()).norm() < 1e-13);
    REQUIRE((R * R - Mat<D>::Identity()).norm() < 1e-13);  // the mirror of a mirror is the point itself
    REQUIRE((R * n + n).norm() < 1e-13);                   // the normal flips
    REQUIRE(R.determinant() == Approx(-1.0));
  }
}

namespace {

// A 0.2 x 0.4 m tank whose lower half holds lattice fluid (l0 = 0.01 m), with contacts and the
// neighbour list, for one wall model.
struct HalfTank {
  Model<2> model;
  WallSet<2> walls;
  std::vector<Vec<2>> pts;
  WallContacts<2> contacts;
  NeighbourList list;
};

HalfTank half_tank(const std::string& wall_model) {
  HalfTank t;
  ModelOptions o;
  o.l0 = 0.01;
  o.wall_model = wall_model;
  t.model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.2);
  t.walls.add("tank", geo::make_segment_index(geo::make_rectangle(Vec<2>(0, 0), Vec<2>(0.2, 0.4))), true);
  t.pts = slosh::test::lattice<2>(20, 0.01, 0.0);  // fills [0, 0.2]^2: the lower half of the tank
  t.contacts.resize(t.pts.size());
  t.contacts.invalidate();
  update_contacts(t.walls, t.model, t.pts, t.contacts);
  t.list = slosh::test::neighbours_of<2>(t.pts, t.model.list_radius);
  return t;
}

// What a wall model needs for fixed particles at rest: their contacts, their neighbour list and
// the model's virtual points.
struct WallState {
  WallContacts<2> contacts;
  NeighbourList list;
  VirtualPoints<2> vp;
};

WallState wall_state(const std::string& wall_model, const Model<2>& model, const WallSet<2>& walls,
                     const std::vector<Vec<2>>& pts) {
  WallState w;
  w.contacts.resize(pts.size());
  w.contacts.invalidate();
  update_contacts(walls, model, pts, w.contacts);
  w.list = slosh::test::neighbours_of<2>(pts, model.list_radius);
  make_wall_model<2>(wall_model)->build(model, walls, pts, std::vector<Vec<2>>(pts.size(), Vec<2>::Zero()), w.list,
                                        w.contacts, w.vp);
  return w;
}

// The paper's 30-degree corner tank (floor 1.6 m, apex 0.46188 m).
WallSet<2> paper_30_tank() {
  WallSet<2> walls;
  walls.add("tank", geo::make_segment_index(geo::make_polygon({Vec<2>(0, 0), Vec<2>(1.6, 0), Vec<2>(0.8, 0.46188)}, true)), true);
  return walls;
}

}  // namespace

// Contract for every registered wall model: virtual points carry the hydrostatic extension of
// the pressure, so with P = rho g.(r - r_top) in the fluid the whole field is linear and the
// corrected gradient (walls in the moment matrix) returns rho g next to the walls too.
TEST_CASE("every wall model reproduces the hydrostatic gradient exactly next to the walls", "[walls]") {
  for (const std::string& name : wall_model_names()) {
    const auto [model, walls, pts, contacts, list] = half_tank(name);
    VirtualPoints<2> vp;
    make_wall_model<2>(name)->build(model, walls, pts, std::vector<Vec<2>>(pts.size(), Vec<2>::Zero()), list, contacts, vp);
    std::vector<Mat<2>> C;
    correction_matrices<2>(model, pts, list, &vp, C);
    std::vector<double> P(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) P[i] = 1000.0 * 9.81 * (0.2 - pts[i].y());
    std::vector<Vec<2>> grad;
    gradient<2>(model, pts, list, &vp, C, P, grad);
    std::size_t with_walls = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (pts[i].y() > 0.15) continue;  // the top rows lack support above (a free surface), not a wall
      with_walls += vp.count[i] > 0;
      INFO(name << ": particle at " << pts[i].transpose());
      REQUIRE((grad[i] - Vec<2>(0.0, -9810.0)).norm() < 1e-8 * 9810.0);
    }
    CHECK(with_walls > 0);
  }
}

// No-slip (eq. 30 for ERP, eq. 34-36 for G-StoP): the mean of a virtual point's velocity and the
// fluid velocity at its mirror image is the wall's velocity. With a uniform fluid velocity U past a
// wall at rest, every model's Shepard or mirror sample is exactly U, so every u_k is -U.
TEST_CASE("every wall model gives virtual points the no-slip velocity of a uniform flow", "[walls]") {
  for (const std::string& name : wall_model_names()) {
    const auto [model, walls, pts, contacts, list] = half_tank(name);
    const Vec<2> U(0.3, -0.2);  // m/s
    VirtualPoints<2> vp;
    make_wall_model<2>(name)->build(model, walls, pts, std::vector<Vec<2>>(pts.size(), U), list, contacts, vp);
    std::size_t checked = 0;
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (int k = vp.begin(i); k < vp.end(i); ++k, ++checked) {
        INFO(name << ": particle at " << pts[i].transpose() << ", point " << k);
        REQUIRE((vp.velocity[k] + U).norm() < 1e-12);
      }
    CHECK(checked > 0);
  }
}

TEST_CASE("ERP mirrors fluid particles through the wall, with the hydrostatic pressure difference", "[walls]") {
  ModelOptions o;
  o.l0 = 0.01;
  const Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.2);
  WallSet<2> walls;
  walls.add("tank", geo::make_segment_index(geo::make_rectangle(Vec<2>(0, 0), Vec<2>(1, 1))), true);
  auto pts = slosh::test::lattice<2>(12, 0.01, 0.0);
  for (auto& p : pts) p.x() += 0.4;  // away from the side walls: only the floor is within reach
  WallContacts<2> contacts;
  contacts.resize(pts.size());
  contacts.invalidate();
  update_contacts(walls, model, pts, contacts);
  const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
  VirtualPoints<2> vp;
  make_wall_model<2>("erp")->build(model, walls, pts, std::vector<Vec<2>>(pts.size(), Vec<2>::Zero()), list, contacts, vp);
  const std::size_t i = 5;  // on the bottom row, (5.5 l0 + 0.4, 0.5 l0)
  REQUIRE(contacts.count[i] == 1);
  REQUIRE(vp.count[i] > 0);
  for (int k = vp.begin(i); k < vp.end(i); ++k) {
    const int j = vp.source[k];
    REQUIRE(j >= 0);
    const Vec<2> image = pts[i] + vp.offset[k];
    CHECK(image.x() == Approx(pts[j].x()));
    CHECK(image.y() == Approx(-pts[j].y()));                                    // mirrored through y = 0
    CHECK(vp.pressure_offset[k] == Approx(1000.0 * 9.81 * 2.0 * pts[j].y()));  // rho g times the drop
  }
}

namespace {

// A thin-walled sphere: the inner shell (radius r) and the outer shell (radius r + gap) in one mesh,
// both finely faceted, so a particle inside sees one curved wall and a particle in the gap two.
geo::TriangleMesh thin_shell(double r, double gap) {
  geo::TriangleMesh m = slosh::test::uv_sphere(r, 96, 48);
  const geo::TriangleMesh outer = slosh::test::uv_sphere(r + gap, 96, 48);
  const int base = static_cast<int>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), outer.vertices.begin(), outer.vertices.end());
  for (const auto& t : outer.triangles) m.triangles.push_back({base + t[0], base + t[2], base + t[1]});
  return m;
}

// The shell tests' model: l0 = 2 mm, so re = 4.2 mm is wider than the shell's 3 mm gap; reuse is
// model.wall_reuse_distance (in l0).
Model<3> shell_model(double reuse) {
  ModelOptions o;
  o.l0 = 0.002;
  o.wall_reuse_distance = reuse;
  return compile_model<3>(o, FluidOptions{}, Vec<3>(0, 0, -9.81), 0.05);
}

// The shell as the only wall.
WallSet<3> shell_walls(double r, double gap) {
  WallSet<3> walls;
  walls.add("shell", geo::make_triangle_index(thin_shell(r, gap)), false);
  return walls;
}

// The contact rule from every triangle within reach, by brute force: candidates nearest first, one
// contact per distinct plane, a plane being distinct when its face normal is more than 25 degrees
// from every accepted one's (walls.cpp, kSameWallCos) and its closest point lies in front of every
// accepted contact's plane.
std::vector<WallContact<3>> contacts_by_brute_force(const geo::TriangleMesh& mesh, const Vec<3>& p, double re) {
  struct Candidate { double d; Vec<3> q, face; };
  std::vector<Candidate> all;
  for (const auto& t : mesh.triangles) {
    const auto &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const Vec<3> q = geo::closest_point_on_triangle(p, a, b, c);
    Vec<3> n = (b - a).cross(c - a).normalized();
    if ((p - q).dot(n) < 0.0) n = -n;
    all.push_back({(q - p).norm(), q, n});
  }
  std::sort(all.begin(), all.end(), [](const Candidate& x, const Candidate& y) { return x.d < y.d; });
  const double same_wall_cos = std::cos(25.0 * M_PI / 180.0), tol = 1e-12;
  std::vector<WallContact<3>> out;
  std::vector<Vec<3>> faces;
  for (const Candidate& c : all) {
    if (c.d >= re || out.size() == static_cast<std::size_t>(kMaxContacts)) break;
    const Vec<3> unit = (c.q - p) / c.d;
    bool is_new = true;
    for (std::size_t k = 0; k < out.size() && is_new; ++k)
      is_new = c.face.dot(faces[k]) <= same_wall_cos && (c.q - p).dot(out[k].normal) - out[k].distance <= -tol;
    if (!is_new) continue;
    out.push_back(WallContact<3>{unit, c.d, 0, -1});
    faces.push_back(c.face);
  }
  return out;
}

}  // namespace

// The query passes over the nearest wall's neighbouring facets without computing their closest
// points (geometry/wall_index.hpp, KnownWall); the contacts must be those the rule picks from
// every triangle within reach.
TEST_CASE("contacts on a finely faceted thin shell equal the rule applied to every triangle", "[walls]") {
  const Model<3> model = shell_model(0.0);  // every particle queried
  const double r = 0.05, gap = 0.003;  // m: the gap is narrower than re = 4.2 mm
  const geo::TriangleMesh mesh = thin_shell(r, gap);
  WallSet<3> walls;
  walls.add("shell", geo::make_triangle_index(mesh), false);
  std::mt19937 rng(12);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> radius(r - 1.2 * model.re, r + gap - 1e-4);
  std::vector<Vec<3>> pts;
  for (int k = 0; k < 600; ++k) {
    Vec<3> d(g(rng), g(rng), g(rng));
    pts.push_back(radius(rng) * d.normalized());
  }
  WallContacts<3> contacts;
  contacts.resize(pts.size());
  contacts.invalidate();
  update_contacts(walls, model, pts, contacts);
  int two = 0, one = 0, beyond = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto expected = contacts_by_brute_force(mesh, pts[i], model.re);
    INFO("particle at " << pts[i].transpose() << ", |p| = " << pts[i].norm());
    REQUIRE(contacts.count[i] == expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      CHECK(contacts.of(i)[k].distance == Approx(expected[k].distance).margin(1e-12));
      CHECK((contacts.of(i)[k].normal - expected[k].normal).norm() < 1e-9);
    }
    // The nearest facet's distance is the clearance that bounds later moves; beyond re, with no
    // contact, it is also the reach (update_contacts then skips the candidate search).
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& t : mesh.triangles)
      nearest = std::min(nearest, (geo::closest_point_on_triangle(pts[i], mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]) - pts[i]).norm());
    if (nearest < model.list_radius) {
      CHECK(contacts.clearance[i] == Approx(nearest).epsilon(1e-12).margin(1e-15));
      if (expected.empty()) {
        CHECK(contacts.reach[i] == Approx(nearest).epsilon(1e-12).margin(1e-15));
        ++beyond;
      }
    }
    two += expected.size() == 2;
    one += expected.size() == 1;
  }
  CHECK(two > 50);  // particles in the gap see both shells
  CHECK(one > 50);
  CHECK(beyond > 20);  // particles deeper than re inside the inner shell
}

// Reuse (model.wall_reuse_distance): a particle that has moved less than the reuse distance
// relative to its wall keeps its contacts' primitives. On a wall faceted finer than l0 a
// neighbouring facet may have become nearer; the distance to the kept facet then exceeds the true
// one by at most twice the distance moved (the kept facet was nearest at the anchor, and each
// distance changes by at most the move). The test walks particles near the thin shell in small
// steps and compares every step with exact queries.
TEST_CASE("reused wall contacts stay within twice the distance moved of exact queries", "[walls]") {
  const Model<3> model = shell_model(0.1), exact_model = shell_model(0.0);
  const double r = 0.05, gap = 0.003;
  const WallSet<3> walls = shell_walls(r, gap);
  std::mt19937 rng(21);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> radius(r - 1.2 * model.re, r - 0.2 * model.l0);
  std::vector<Vec<3>> pts, drift;
  for (int k = 0; k < 400; ++k) {
    pts.push_back(radius(rng) * Vec<3>(g(rng), g(rng), g(rng)).normalized());
    drift.push_back(0.02 * model.l0 * Vec<3>(g(rng), g(rng), g(rng)).normalized());  // m per step, along the wall or across it
  }
  WallContacts<3> reused, exact;
  for (auto* c : {&reused, &exact}) {
    c->resize(pts.size());
    c->invalidate();
  }
  std::size_t reuses = 0, compared = 0;
  double worst = 0.0;
  for (int step = 0; step < 30; ++step) {
    for (std::size_t i = 0; i < pts.size(); ++i) pts[i] += drift[i];
    reuses += update_contacts(walls, model, pts, reused).reused;
    exact.invalidate();
    update_contacts(walls, exact_model, pts, exact);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (reused.count[i] == 0 || exact.count[i] == 0) continue;
      const double moved = (pts[i] - reused.anchor[i]).norm();
      const double error = reused.of(i)[0].distance - exact.of(i)[0].distance;
      INFO("particle " << i << " step " << step << ", moved " << moved << " m since its query");
      REQUIRE(error >= -1e-12);  // the kept facet is never nearer than the nearest
      REQUIRE(error <= 2.0 * moved + 1e-12);
      worst = std::max(worst, error);
      ++compared;
    }
  }
  CHECK(reuses > compared / 2);  // most near-wall updates were reuses
  // invalidate() forces a query for every particle, reuse included.
  reused.invalidate();
  const WallQueryStats after = update_contacts(walls, model, pts, reused);
  CHECK(after.reused == 0);
  CHECK(after.queries == pts.size());
  CHECK(worst > 0.0);  // a facet did switch, so the bound was exercised (measured: 0.008 l0 here)
}

TEST_CASE("G-StoP gives the particles in an acute corner's tip nearly their full number density", "[walls]") {
  // The left corner (30 degrees) of the paper's triangular tank, filled with the square lattice
  // the seed places there. A particle near the tip has two contacts and most of its support
  // behind the walls; without virtual points there its n falls far below n0, and its pressure
  // then swings from step to step (docs/decisions.md, "Walls").
  // Each wall's layered stamp continues a lattice aligned with that wall, so where two walls meet
  // at 30 degrees the stamps neither tile nor continue the fluid's square lattice: these particles
  // read 0.85-0.94 n0 with the stamp. Without its points in the tip (the mirror test applied
  // there) the tip particle reads 0.35 n0 and the next one 0.80 n0.
  constexpr double kTipDensityTolerance = 0.2;
  ModelOptions o;
  o.l0 = 0.01;
  o.reference_packing = Packing::lattice;  // the stamp continues the square lattice
  const Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.4);
  const WallSet<2> walls = paper_30_tank();
  const double l0 = o.l0, c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
  std::vector<Vec<2>> pts;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 20; ++i) {
      const Vec<2> q((i + 0.5) * l0, (j + 0.5) * l0);
      if (q.x() * s30 - q.y() * c30 > 0.25 * l0) pts.push_back(q);  // inside, clear of the slope's guard band
    }
  const auto [contacts, list, vp] = wall_state("gstop", model, walls, pts);
  int tips = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (contacts.count[i] < 2 || pts[i].x() > 4.0 * l0) continue;
    ++tips;
    double n = 0;
    for (int s = list.begin(i); s < list.end(i); ++s)
      n += kernel_weight((pts[static_cast<std::size_t>(list.index[s])] - pts[i]).norm(), model.re);
    double n_fluid = n;
    for (int k = vp.begin(i); k < vp.end(i); ++k) n += vp.weight[k];
    INFO("particle at " << pts[i].transpose() / l0 << " l0: n_fluid / n0 = " << n_fluid / model.n0 << ", n / n0 = " << n / model.n0);
    CHECK(n / model.n0 == Approx(1.0).margin(kTipDensityTolerance));
  }
  CHECK(tips >= 2);
}

TEST_CASE("G-StoP's stamp at the water line changes continuously as its particle moves", "[walls]") {
  // The particle where the water line meets the left wall of a tank at rest rises by l0 in 200
  // steps of l0/200, the rest of the lattice fixed. Its stamp rides with it, so the mirrors of the
  // stamp's upper points leave the fluid: their support falls from about 0.77 to 0.23 of a full
  // lattice site's. Each point's weight fades with that support, so the wall's share of n_i changes
  // by 0.002 n0 at most per step. Switched at one support threshold (the rule before), it jumped by
  // points' whole weights, 0.19 n0 at once in this sweep, and every such jump was a one-step pulse
  // in the number density (walls.cpp, kMirrorFadeLow).
  constexpr int kSteps = 200;
  constexpr double kLargestStepChange = 0.005;  // of n0 per l0/200: 2.4x the fade's largest, 1/37 of the switch's jump
  auto [model, walls, pts, contacts0, list0] = half_tank("gstop");
  const double l0 = model.l0;
  std::size_t corner = 0;  // the top row's particle at the left wall
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i].x() < l0 && pts[i].y() > pts[corner].y() - 1e-12 && (pts[i].y() > pts[corner].y() + 1e-12 || pts[i].x() < pts[corner].x()))
      corner = i;
  REQUIRE(pts[corner].x() == Approx(0.5 * l0));
  const Vec<2> start = pts[corner];
  double previous = -1.0, first = 0.0, last = 0.0, largest = 0.0;
  for (int s = 0; s <= kSteps; ++s) {
    pts[corner] = start + Vec<2>(0.0, s * l0 / kSteps);
    const auto [contacts, list, vp] = wall_state("gstop", model, walls, pts);
    double n_wall = 0.0;
    for (int k = vp.begin(corner); k < vp.end(corner); ++k) n_wall += vp.weight[k];
    n_wall /= model.n0;
    if (s == 0) first = n_wall;
    if (previous >= 0.0) largest = std::max(largest, std::abs(n_wall - previous));
    previous = last = n_wall;
  }
  INFO("wall share of n_i: " << first << " n0 at the start, " << last << " n0 one l0 higher; largest change in one step "
                             << largest << " n0");
  CHECK(first - last > 0.05);  // the sweep does take the stamp out of the fluid
  CHECK(largest < kLargestStepChange);
}

TEST_CASE("ERP's non-symmetric PPE solved by BiCGSTAB with the AMG cycle agrees with ILU", "[walls][ppe]") {
  // The mirror model couples a wall row to the mirrored particles' own unknowns. Its matrix need
  // not be symmetric (a pair is mirrored in one particle's row and not in the other's when their
  // contacts differ in order or in which facets merge into one plane), so the engine solves it with
  // BiCGSTAB, which takes the V-cycle of the matrix's symmetric part as its preconditioner
  // (engine/ppe.cpp). It must reach the same pressure as the incomplete-LU pairing. (Here the
  // matrix is symmetric to round-off, 3e-9 relative: the pairs that would break it carry no weight.) Both stop at the relative residual model.ppe_tolerance (1e-8); the
  // matrix's condition number at this size (a few hundred) leaves their pressures within
  // kSolverAgreement of each other.
  constexpr double kSolverAgreement = 1e-5;  // fraction of the floor's rho g h
  // The bottom 0.1 m of the paper's 30-degree tank, both acute corners included; 1,400 unknowns
  // give the hierarchy more than its coarsest level.
  ModelOptions o;
  o.l0 = 0.01;
  o.wall_model = "erp";
  Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.1);
  const WallSet<2> walls = paper_30_tank();
  // The lattice is jittered by up to 0.1 l0, as a running tank's particles are.
  const double c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.001, 0.001);  // m
  std::vector<Vec<2>> pts;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 160; ++i) {
      const Vec<2> q((i + 0.5) * 0.01 + jitter(rng), (j + 0.5) * 0.01 + jitter(rng));
      if (std::min(q.x(), 1.6 - q.x()) * s30 - q.y() * c30 > 0.25 * 0.01 && q.y() > 0.25 * 0.01) pts.push_back(q);
    }
  const auto [contacts, list, vp] = wall_state("erp", model, walls, pts);
  std::vector<double> n;
  std::vector<int> count;
  number_density<2>(model, pts, list, &vp, n, count);
  std::vector<std::uint8_t> surface(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i) surface[i] = pts[i].y() > 0.09;  // the top row
  // A compressed bottom half (n 1 % above n0) gives the PPE a non-trivial source.
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i].y() < 0.05) n[i] *= 1.01;
  const std::vector<double> divergence(pts.size(), 0.0);
  const double rho_g_h = 1000.0 * 9.81 * 0.1, dt = 1e-3;  // Pa, s
  std::vector<double> by[2];
  const Preconditioner kinds[2] = {Preconditioner::incomplete_lu, Preconditioner::amg};
  for (int k = 0; k < 2; ++k) {
    model.options.preconditioner = kinds[k];
    PressureSolver<2> solver;
    by[k].assign(pts.size(), 0.0);
    const PpeResult r = solver.solve(model, dt, pts, list, vp, surface, n, divergence, nullptr, nullptr, by[k]);
    INFO("preconditioner " << k << ": " << r.iterations << " iterations, residual " << r.residual);
    REQUIRE(!r.symmetric);
    REQUIRE(!r.used_cg);
    REQUIRE(r.converged);
    REQUIRE(!r.retried);
    if (k == 1) CHECK(r.amg_levels >= 2);
    // Each column once per row, in order: the mirror of i itself sources i's own unknown, and that
    // entry is merged with the diagonal (Eigen's incomplete LU asserts it in a debug build).
    const auto& A = solver.matrix();
    for (Eigen::Index row = 0; row < A.outerSize(); ++row)
      for (int e = A.outerIndexPtr()[row] + 1; e < A.outerIndexPtr()[row + 1]; ++e) REQUIRE(A.innerIndexPtr()[e - 1] < A.innerIndexPtr()[e]);
  }
  double largest = 0.0, difference = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    largest = std::max(largest, std::abs(by[0][i]));
    difference = std::max(difference, std::abs(by[0][i] - by[1][i]));
  }
  INFO("largest pressure " << largest << " Pa, largest difference " << difference << " Pa");
  CHECK(largest > 0.1 * rho_g_h);
  CHECK(difference < kSolverAgreement * rho_g_h);
}

namespace {

// The pool's contract (walls.hpp, WallContacts): an entry is held exactly by the particles with
// contacts, no entry by two, and every entry is either held or free.
void check_pool(const WallContacts<3>& c) {
  std::size_t held = 0;
  std::vector<int> seen(c.pool.size(), 0);
  for (std::size_t i = 0; i < c.slot.size(); ++i) {
    INFO("particle " << i);
    REQUIRE((c.slot[i] >= 0) == (c.count[i] > 0));
    if (c.slot[i] < 0) continue;
    REQUIRE(static_cast<std::size_t>(c.slot[i]) < c.pool.size());
    REQUIRE(++seen[static_cast<std::size_t>(c.slot[i])] == 1);
    ++held;
  }
  for (int f : c.free_slots) REQUIRE(++seen[static_cast<std::size_t>(f)] == 1);
  CHECK(held + c.free_slots.size() == c.pool.size());
}

void check_same_contacts(const WallContacts<3>& a, std::size_t i, const WallContacts<3>& b, std::size_t j) {
  INFO("particle " << i << " against " << j);
  REQUIRE(a.count[i] == b.count[j]);
  for (int k = 0; k < a.count[i]; ++k) {
    CHECK(a.of(i)[k].distance == b.of(j)[k].distance);
    CHECK(a.of(i)[k].normal == b.of(j)[k].normal);
    CHECK(a.of(i)[k].primitive == b.of(j)[k].primitive);
  }
}

}  // namespace

// Particles inside a thin shell, some within re of it and most farther in, drifting in and out
// and back: the contacts kept in the pool equal fresh queries at every step (after the guard's partial
// update too), the pool holds entries for the particles near the wall only, entries freed as
// particles leave are taken by others, and a permutation of the particles carries their contacts
// along and lays the pool out in particle order.
TEST_CASE("wall contacts live in a pool held only near walls, and follow a permutation of the particles", "[walls]") {
  const Model<3> model = shell_model(0.0);  // every query exact, so kept contacts can be compared with fresh ones
  const double r = 0.05, gap = 0.003;
  const WallSet<3> walls = shell_walls(r, gap);
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> radius(r - 8.0 * model.re, r - 0.2 * model.l0);
  std::vector<Vec<3>> pts;
  for (int k = 0; k < 500; ++k) pts.push_back(radius(rng) * Vec<3>(g(rng), g(rng), g(rng)).normalized());
  std::vector<Vec<3>> previous = pts, velocities(pts.size(), Vec<3>::Zero());
  std::vector<double> heading(pts.size());  // +1 outwards, -1 inwards: some arrive while others leave
  for (double& h : heading) h = g(rng) > 0.0 ? 1.0 : -1.0;
  WallContacts<3> kept;
  kept.resize(pts.size());
  kept.invalidate();
  auto fresh_at = [&](const std::vector<Vec<3>>& at) {
    WallContacts<3> f;
    f.resize(at.size());
    f.invalidate();
    update_contacts(walls, model, at, f);
    return f;
  };
  auto check_against_fresh = [&]() {
    check_pool(kept);
    const WallContacts<3> fresh = fresh_at(pts);
    std::size_t near = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      check_same_contacts(kept, i, fresh, i);
      near += kept.count[i] > 0;
    }
    REQUIRE(near > 0);
    REQUIRE(near < pts.size() / 2);  // the case has particles far from the wall, as a tank has
    return near;
  };
  std::vector<std::uint8_t> done;
  std::size_t pushed = 0, freed_and_taken = 0;
  for (int step = 0; step < 24; ++step) {
    INFO("step " << step);
    const std::size_t free_before = kept.free_slots.size();
    const std::vector<int> slots_before = kept.slot;
    update_contacts(walls, model, pts, kept);
    std::size_t near = check_against_fresh();
    std::size_t arrivals = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) arrivals += slots_before[i] < 0 && kept.slot[i] >= 0;
    if (free_before > 0 && arrivals > 0) ++freed_and_taken;  // arrivals take free entries first
    // The guard pushes particles closer than its distance back and re-queries only them.
    pushed += keep_clearance(walls, model, previous, pts, velocities, kept).pushed_out;
    near = check_against_fresh();
    if (step % 4 == 3) {
      // A permutation, as the Morton sort makes: particle i becomes the old particle order[i].
      std::vector<std::uint32_t> order(pts.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
      std::shuffle(order.begin(), order.end(), rng);
      const WallContacts<3> before = kept;
      auto gather = [&](auto& field) {
        auto copy = field;
        for (std::size_t i = 0; i < order.size(); ++i) field[i] = copy[order[i]];
      };
      gather(pts);
      gather(previous);
      gather(heading);
      gather(kept.count);
      gather(kept.clearance);
      gather(kept.anchor);
      gather(kept.travel_at_anchor);
      gather(kept.anchor_body);
      gather(kept.reach);
      kept.permute(order, done);
      check_pool(kept);
      CHECK(kept.free_slots.empty());
      CHECK(kept.pool.size() == near);
      int last = -1;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        check_same_contacts(kept, i, before, order[i]);
        if (kept.slot[i] < 0) continue;
        CHECK(kept.slot[i] == last + 1);  // laid out in particle order
        last = kept.slot[i];
      }
    }
    // 0.3 l0 a step along each particle's heading, reversed halfway: particles come within re of
    // the shell and take entries while others leave it and free theirs.
    previous = pts;
    const double move = (step < 12 ? 0.3 : -0.3) * model.l0;
    for (std::size_t i = 0; i < pts.size(); ++i) pts[i] += heading[i] * move * pts[i].normalized();
  }
  CHECK(pushed > 0);           // the guard's partial update was exercised
  CHECK(freed_and_taken > 0);  // and entries given back were taken again
}
