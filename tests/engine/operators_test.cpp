#include "engine/kernel_sums.hpp"
#include "engine/motion.hpp"
#include "engine/operators.hpp"
#include "engine/walls.hpp"
#include "geometry/mesh.hpp"
#include "geometry/primitives.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <tuple>

using namespace slosh::engine;

namespace {

template <int D>
Model<D> unit_model(double l0) {
  ModelOptions o;
  o.l0 = l0;
  o.reference_packing = Packing::lattice;  // these tests run on the simple-cubic lattice
  return compile_model<D>(o, FluidOptions{}, Vec<D>::Zero(), 1.0);
}

template <int D>
void check_linear_gradient(int cells) {
  const double l0 = 0.01;
  const Model<D> model = unit_model<D>(l0);
  const auto pts = slosh::test::lattice<D>(cells, l0, 0.2);
  const NeighbourList list = slosh::test::neighbours_of<D>(pts, model.list_radius);
  std::vector<Mat<D>> C;
  const std::size_t fallbacks = correction_matrices<D>(model, pts, list, nullptr, C);
  Vec<D> slope;
  for (int a = 0; a < D; ++a) slope[a] = 1000.0 * (a + 1) - 700.0 * a * a;  // Pa/m
  std::vector<double> phi(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) phi[i] = 3924.0 + slope.dot(pts[i]);
  std::vector<Vec<D>> grad;
  gradient<D>(model, pts, list, nullptr, C, phi, grad);
  // Exact wherever the correction matrix is used: the interior and most of the boundary.
  const Mat<D> plain = (double(D) / model.n0) * Mat<D>::Identity();
  std::size_t exact = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (C[i] == plain) continue;  // fallback particle (a lattice corner): not claimed exact
    INFO("particle " << i);
    REQUIRE((grad[i] - slope).norm() <= 1e-9 * slope.norm());
    ++exact;
  }
  CHECK(exact + fallbacks == pts.size());
  CHECK(fallbacks < pts.size() / 4);
}

}  // namespace

TEST_CASE("corrected gradient reproduces a linear field exactly on a perturbed lattice, 2D", "[operators]") {
  check_linear_gradient<2>(14);
}

TEST_CASE("corrected gradient reproduces a linear field exactly on a perturbed lattice, 3D", "[operators]") {
  check_linear_gradient<3>(8);
}

TEST_CASE("near-singular moment matrices fall back to the plain MPS gradient", "[operators]") {
  const Model<2> model = unit_model<2>(0.01);
  // Three collinear particles: the moment matrix has rank one.
  std::vector<Vec<2>> pts = {Vec<2>(0, 0), Vec<2>(0.01, 0), Vec<2>(0.02, 0)};
  const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
  std::vector<Mat<2>> C;
  CHECK(correction_matrices<2>(model, pts, list, nullptr, C) == 3);
  CHECK(C[1].isApprox((2.0 / model.n0) * Mat<2>::Identity()));
}

TEST_CASE("Laplacian of a quadratic field: exact on a lattice, refined form closer on a perturbed one", "[operators]") {
  // phi = x^2 + y^2 has lap phi = 4 in 2D. On the regular lattice lambda (eq. 9) is defined so that
  // the MPS Laplacian is exact for this field at full support; perturbing the lattice by
  // +-jitter l0 adds an error of the order of the jitter (the second moments of the cloud lose
  // their isotropy), and the refined Laplacian's L_i term removes the first-order part of it.
  const double l0 = 0.01;
  const Model<2> model = unit_model<2>(l0);
  auto interior = [&](const Vec<2>& p, int cells) {
    return (p.array() > 3 * l0).all() && (p.array() < (cells - 3) * l0).all();
  };
  for (double jitter : {0.0, 0.05}) {
    const int cells = 20;
    const auto pts = slosh::test::lattice<2>(cells, l0, jitter);
    const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
    std::vector<double> phi(pts.size()), lap_std, lap_ref;
    for (std::size_t i = 0; i < pts.size(); ++i) phi[i] = pts[i].squaredNorm();
    std::vector<Mat<2>> C;
    std::vector<Vec<2>> L;
    correction_matrices<2>(model, pts, list, nullptr, C);
    laplacian_correction_vectors<2>(model, pts, list, nullptr, L);
    laplacian<2>(model, pts, list, nullptr, nullptr, nullptr, phi, lap_std);
    laplacian<2>(model, pts, list, nullptr, &L, &C, phi, lap_ref);
    double err_std = 0, err_ref = 0;
    int count = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!interior(pts[i], cells)) continue;
      err_std += (lap_std[i] - 4.0) * (lap_std[i] - 4.0);
      err_ref += (lap_ref[i] - 4.0) * (lap_ref[i] - 4.0);
      ++count;
    }
    err_std = std::sqrt(err_std / count) / 4.0;
    err_ref = std::sqrt(err_ref / count) / 4.0;
    INFO("jitter " << jitter << ": rms relative error standard " << err_std << ", refined " << err_ref);
    if (jitter == 0.0) {
      CHECK(err_std < 1e-10);
      CHECK(err_ref < 1e-10);
    } else {
      // The standard form's error is first order in the jitter and large (0.39 rms at 5 %: the
      // second moments lose their isotropy); the refined form removes that part and leaves 0.013
      // (this fixed-seed lattice). Bounds at about twice the refined error and at a tenth of the
      // standard one: a correction that stopped working (L_i = 0) fails both.
      constexpr double kRefinedErrorPerJitter = 0.5;
      constexpr double kRefinedOverStandard = 0.1;
      CHECK(err_ref < kRefinedErrorPerJitter * jitter);
      CHECK(err_ref < kRefinedOverStandard * err_std);
    }
  }
}

TEST_CASE("velocity divergence of a linear field: exact (gradient form) and close (lattice form)", "[operators]") {
  const double l0 = 0.01;
  const Model<2> model = unit_model<2>(l0);
  const auto pts = slosh::test::lattice<2>(16, l0, 0.0);
  const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
  std::vector<Mat<2>> C;
  correction_matrices<2>(model, pts, list, nullptr, C);
  std::vector<Vec<2>> u(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) u[i] = Vec<2>(2.0 * pts[i].x() + pts[i].y(), -0.5 * pts[i].y());  // div = 1.5 /s
  std::vector<double> div_g, div_l;
  divergence<2>(model, Divergence::gradient, pts, list, nullptr, C, u, div_g);
  divergence<2>(model, Divergence::lattice, pts, list, nullptr, C, u, div_l);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!((pts[i].array() > 4 * l0).all() && (pts[i].array() < 12 * l0).all())) continue;
    CHECK(div_g[i] == Approx(1.5).epsilon(1e-10));
    // Eq. 25 averages over i's neighbours only: around the side point r_i + l0 e_a that cloud is
    // cut at re + skin from r_i, not symmetrically, so a linear field comes back with a small bias
    // (measured 0.046 % on this lattice). Bound: 0.1 %.
    constexpr double kLatticeDivergenceBias = 1e-3;
    CHECK(div_l[i] == Approx(1.5).epsilon(kLatticeDivergenceBias));
  }
}

TEST_CASE("free surface: the top row of a block is surface, a sparse patch inside is not", "[operators]") {
  const double l0 = 0.01;
  ModelOptions o;
  o.l0 = l0;
  const Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.2);
  auto pts = slosh::test::lattice<2>(16, l0, 0.0);
  // A symmetric gap: drop the two opposite diagonal neighbours of (7.5, 7.5) l0. That particle then
  // has n = 0.87 n0 < beta1 n0 and N = 10 < beta2 N0, yet fluid surrounds it on every side.
  const Vec<2> centre(7.5 * l0, 7.5 * l0);
  std::vector<Vec<2>> kept;
  for (const auto& p : pts)
    if ((p - (centre + Vec<2>(l0, l0))).norm() > 1e-9 && (p - (centre - Vec<2>(l0, l0))).norm() > 1e-9) kept.push_back(p);
  const NeighbourList list = slosh::test::neighbours_of<2>(kept, model.list_radius);
  std::vector<double> n;
  std::vector<int> count;
  number_density<2>(model, kept, list, nullptr, n, count);
  std::vector<std::uint8_t> surface;
  free_surface<2>(model, kept, list, nullptr, nullptr, n, count, surface);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const bool top_row = kept[i].y() > 15 * l0;
    if (top_row) CHECK(surface[i] == 1);
    if ((kept[i] - centre).norm() < 1e-9) {
      CHECK(n[i] < o.beta1 * model.n0);  // the plain eq. 19-20 test would flag it ...
      CHECK(count[i] < o.beta2 * model.count0);
      CHECK(n[i] >= o.sparse_surface * model.n0);  // not spray
      CHECK(surface[i] == 0);            // ... the asymmetry test does not: its neighbours surround it
    }
  }
}

TEST_CASE("free surface: a lone particle is surface, so the PPE never gets an empty row", "[operators]") {
  ModelOptions o;
  o.l0 = 0.01;
  const Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.2);
  std::vector<Vec<2>> pts = {Vec<2>(0, 0), Vec<2>(1, 1)};  // 1 m apart
  const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
  std::vector<double> n;
  std::vector<int> count;
  number_density<2>(model, pts, list, nullptr, n, count);
  std::vector<std::uint8_t> surface;
  CHECK(free_surface<2>(model, pts, list, nullptr, nullptr, n, count, surface) == 2);
}

namespace {

// Particle 0 at the centre of a 9 x 9 lattice (spacing l0) whose row below is cut: (0, -1) and
// (0, -2) l0 gone and (+-1, -1) moved out to (+-1.05, -1), just outside the 45-degree cone below
// it. It is then as short of support downwards as a particle in a floor corner displaced from its
// lattice place (n = 0.81 n0, 10 of 12 neighbours), with nothing below it. Returns whether
// free_surface calls it surface with wall contacts along the given directions (unit normals from
// the particle to the wall, 0.5 l0 away).
bool cut_below_is_surface(const std::vector<Vec<2>>& normals, double* n_ratio = nullptr, double* count_ratio = nullptr,
                          double wall_distance_l0 = 0.5) {
  const double l0 = 0.01;
  ModelOptions o;
  o.l0 = l0;
  const Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.2);
  std::vector<Vec<2>> pts = {Vec<2>::Zero(), l0 * Vec<2>(1.05, -1), l0 * Vec<2>(-1.05, -1)};
  for (int a = -4; a <= 4; ++a)
    for (int b = -4; b <= 4; ++b)
      if (!(a == 0 && (b == 0 || b == -1 || b == -2)) && !(b == -1 && std::abs(a) == 1)) pts.push_back(l0 * Vec<2>(a, b));
  const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
  std::vector<double> n;
  std::vector<int> count;
  number_density<2>(model, pts, list, nullptr, n, count);
  WallContacts<2> contacts;
  contacts.resize(pts.size());
  for (auto& c : contacts.count) c = 0;
  for (std::size_t c = 0; c < normals.size(); ++c) contacts.hold(0)[c] = {normals[c].normalized(), wall_distance_l0 * l0, 0, 0};
  contacts.count[0] = static_cast<std::uint8_t>(normals.size());
  std::vector<std::uint8_t> surface;
  free_surface<2>(model, pts, list, nullptr, &contacts, n, count, surface);
  if (n_ratio) *n_ratio = n[0] / model.n0;
  if (count_ratio) *count_ratio = count[0] / model.count0;
  return surface[0] == 1;
}

}  // namespace

TEST_CASE("free surface: a deficit toward the walls is not the surface, the free surface at a wall is", "[operators]") {
  const ModelOptions o;
  double n_ratio = 0, count_ratio = 0;
  CHECK(cut_below_is_surface({}, &n_ratio, &count_ratio));  // no wall: an edge of the fluid
  CHECK(n_ratio < o.beta1);
  CHECK(n_ratio >= o.sparse_surface);  // not spray: the asymmetry and wall tests decide
  CHECK(count_ratio < o.beta2);
  CHECK_FALSE(cut_below_is_surface({Vec<2>(0, -1)}));  // a floor below: the support the wall model lacks
  CHECK_FALSE(cut_below_is_surface({Vec<2>(0.6, -0.8)}));  // 37 degrees off the deficit: still the wall's
  CHECK(cut_below_is_surface({Vec<2>(-1, 0)}));  // a wall beside it: the free surface meeting a wall
  // Two walls each partly toward the deficit, neither within 60 degrees of it: a corner's tip.
  CHECK_FALSE(cut_below_is_surface({Vec<2>(-0.9, -0.3), Vec<2>(0.9, -0.3)}));
  CHECK(cut_below_is_surface({Vec<2>(-0.9, -0.3)}));  // one of them alone is not
  // A wall 1.5 l0 beyond the deficit leaves room for air: a crest under a roof stays surface.
  CHECK(cut_below_is_surface({Vec<2>(0, -1)}, nullptr, nullptr, 1.5));
}

// A particle at the centre of a 9 x 9 lattice with some neighbours taken out (offsets in l0).
TEST_CASE("free surface: a gap inside the fluid is not the surface (open-cone test)", "[operators]") {
  const double l0 = 0.01;
  ModelOptions o;
  o.l0 = l0;
  const Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>(0, -9.81), 0.2);
  // The two lower diagonal neighbours gone: short of support downwards, one-sided enough for the
  // asymmetry test, but (0, -1) and (0, -2) l0 lie straight below, inside the 45-degree cone.
  std::vector<Vec<2>> pts = {Vec<2>::Zero()};
  for (int a = -4; a <= 4; ++a)
    for (int b = -4; b <= 4; ++b)
      if (!(a == 0 && b == 0) && !(b == -1 && std::abs(a) == 1)) pts.push_back(l0 * Vec<2>(a, b));
  const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
  std::vector<double> n;
  std::vector<int> count;
  number_density<2>(model, pts, list, nullptr, n, count);
  Vec<2> f = Vec<2>::Zero();
  for_each_neighbour(model, pts, list, 0, [&](int, const Vec<2>& r, double, double w) { f += w * r; });
  CHECK(n[0] < o.beta1 * model.n0);
  CHECK(n[0] >= o.sparse_surface * model.n0);
  CHECK(count[0] < o.beta2 * model.count0);
  CHECK(f.norm() >= o.surface_asymmetry * model.surface_asymmetry0);  // the asymmetry test alone would flag it
  std::vector<std::uint8_t> surface;
  free_surface<2>(model, pts, list, nullptr, nullptr, n, count, surface);
  CHECK(surface[0] == 0);
}

// The pressure gradient with the neighbour-minimum reference (ModelOptions::gradient_reference):
// the extra term (P_i - P_min) C_i sum r_ij w_ij / r_ij^2 vanishes where the neighbourhood is
// complete and symmetric, and pushes a close pair apart where it is not.
TEST_CASE("neighbour-minimum reference: exact for a linear field on a full lattice, a close pair repels", "[operators]") {
  const double l0 = 0.01, rho = 1000.0, g = 9.81, h = 0.2;
  const Model<2> model = unit_model<2>(l0);
  const int cells = 12;
  auto pts = slosh::test::lattice<2>(cells, l0, 0.0);
  auto hydrostatic = [&](const std::vector<Vec<2>>& p) {
    std::vector<double> phi(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) phi[i] = rho * g * (h - p[i].y());
    return phi;
  };
  // The particle nearest the block's centre: its whole support lies inside the block.
  std::size_t centre = 0;
  const Vec<2> mid = Vec<2>::Constant(0.5 * (cells - 1) * l0);
  for (std::size_t i = 0; i < pts.size(); ++i)
    if ((pts[i] - mid).norm() < (pts[centre] - mid).norm()) centre = i;
  auto gradient_of = [&](const std::vector<Vec<2>>& p, GradientReference reference) {
    const NeighbourList list = slosh::test::neighbours_of<2>(p, model.list_radius);
    std::vector<Mat<2>> C;
    correction_matrices<2>(model, p, list, nullptr, C);
    std::vector<Vec<2>> grad;
    gradient<2>(model, p, list, nullptr, C, hydrostatic(p), grad, reference);
    return grad[centre];
  };
  const Vec<2> exact(0.0, -rho * g);  // Pa/m
  SECTION("a full lattice: both references give the exact gradient") {
    CHECK((gradient_of(pts, GradientReference::particle) - exact).norm() <= 1e-9 * exact.norm());
    CHECK((gradient_of(pts, GradientReference::neighbour_minimum) - exact).norm() <= 1e-9 * exact.norm());
  }
  SECTION("the centre particle moved to 0.8 l0 from its right neighbour") {
    pts[centre].x() += 0.2 * l0;
    const Vec<2> own = gradient_of(pts, GradientReference::particle);
    const Vec<2> minimum = gradient_of(pts, GradientReference::neighbour_minimum);
    // P_i as reference: a linear field stays exact, so nothing pushes the pair apart.
    CHECK((own - exact).norm() <= 1e-9 * exact.norm());
    // P_min as reference: the gradient leans toward the close neighbour, so the acceleration
    // -grad P / rho points away from it, at a tenth of g or more.
    CHECK(-minimum.x() / rho < -0.1 * g);
  }
}

// The lattice divergence's sums (engine/kernel_sums.hpp) against the scalar loop they replaced,
// kernel_weight_squared summed neighbour by neighbour: the same bits, on both code paths, with
// neighbours inside, on and beyond re of the sample points.
TEMPLATE_TEST_CASE_SIG("the lattice divergence's vector sums give the scalar sums' bits on both code paths", "[operators]",
                       ((int D), D), 2, 3) {
  std::mt19937 rng(17);
  const double l0 = 0.01, re = 2.1 * l0, re2 = re * re;
  std::uniform_real_distribution<double> box(-2.6 * l0, 2.6 * l0), speed(-1.0, 1.0);
  const int n = 80;
  std::vector<double> positions, velocities;
  for (int k = 0; k < n * D; ++k) positions.push_back(box(rng)), velocities.push_back(speed(rng));
  // Two neighbours exactly re from sample point 0 (r^2 rounds to re^2 or just off it).
  for (int c = 0; c < D; ++c) positions[static_cast<std::size_t>(c)] = (c == 0 ? l0 + re : 0.0);
  for (int c = 0; c < D; ++c) positions[static_cast<std::size_t>(D + c)] = (c == 1 ? re : 0.0) + (c == 0 ? l0 : 0.0);
  std::vector<int> neighbours;
  for (int j = 0; j < n; ++j) neighbours.push_back((j * 37) % n);
  constexpr int slots = detail::kLatticeSlots;
  double x[3][slots], w0[slots], u0[slots];
  for (int p = 0; p < slots; ++p) {
    for (int c = 0; c < 3; ++c) x[c][p] = 1e30;
    w0[p] = u0[p] = 0.0;
  }
  for (int p = 0; p < 2 * D; ++p) {
    for (int c = 0; c < D; ++c) x[c][p] = (c == p / 2 ? (p % 2 == 0 ? l0 : -l0) : 0.0);
    w0[p] = 0.5 + p, u0[p] = -0.25 * p;  // the sums are added to what is there
  }
  double w_ref[slots], u_ref[slots];
  std::copy(w0, w0 + slots, w_ref);
  std::copy(u0, u0 + slots, u_ref);
  int beyond = 0;
  for (int j : neighbours)
    for (int p = 0; p < 2 * D; ++p) {
      Vec<D> r, xp;
      for (int c = 0; c < D; ++c) r[c] = positions[static_cast<std::size_t>(D * j + c)], xp[c] = x[c][p];
      const double w = kernel_weight_squared((r - xp).squaredNorm(), re2);
      beyond += w == 0.0 ? 1 : 0;
      w_ref[p] += w;
      u_ref[p] += w * velocities[static_cast<std::size_t>(D * j + p / 2)];
    }
  REQUIRE(beyond > 0);
  // With a factor per neighbour (the virtual points' presence) each weight is the kernel's times it.
  std::vector<double> scale(neighbours.size());
  for (std::size_t s = 0; s < scale.size(); ++s) scale[s] = 0.125 + 0.75 * static_cast<double>(s % 7) / 6.0;
  double ws_ref[slots], us_ref[slots];
  std::copy(w0, w0 + slots, ws_ref);
  std::copy(u0, u0 + slots, us_ref);
  for (std::size_t s = 0; s < neighbours.size(); ++s)
    for (int p = 0; p < 2 * D; ++p) {
      const int j = neighbours[s];
      Vec<D> r, xp;
      for (int c = 0; c < D; ++c) r[c] = positions[static_cast<std::size_t>(D * j + c)], xp[c] = x[c][p];
      const double w = kernel_weight_squared((r - xp).squaredNorm(), re2) * scale[s];
      ws_ref[p] += w;
      us_ref[p] += w * velocities[static_cast<std::size_t>(D * j + p / 2)];
    }
  auto run = [&](void (*f)(const detail::LatticeSumArgs&), double* w, double* u, const double* factor = nullptr) {
    std::copy(w0, w0 + slots, w);
    std::copy(u0, u0 + slots, u);
    detail::LatticeSumArgs a;
    a.positions = positions.data();
    a.velocities = velocities.data();
    a.neighbours = neighbours.data();
    a.count = static_cast<int>(neighbours.size());
    for (int c = 0; c < 3; ++c) a.x[c] = x[c];
    a.support = w;
    a.u = u;
    a.re2 = re2;
    a.scale = factor;
    f(a);
  };
  double w[slots], u[slots], ws[slots], us[slots];
  run(&detail::add_lattice_sums_baseline<D>, w, u);
  run(&detail::add_lattice_sums_baseline<D>, ws, us, scale.data());
  for (int p = 0; p < slots; ++p) {
    INFO("point " << p);
    REQUIRE(w[p] == (p < 2 * D ? w_ref[p] : 0.0));
    REQUIRE(u[p] == (p < 2 * D ? u_ref[p] : 0.0));
    REQUIRE(ws[p] == (p < 2 * D ? ws_ref[p] : 0.0));
    REQUIRE(us[p] == (p < 2 * D ? us_ref[p] : 0.0));
  }
  if (!detail::cpu_has_avx2()) {
    WARN("this CPU has no AVX2: only the baseline path was tested");
    return;
  }
  double wa[slots], ua[slots], was[slots], uas[slots];
  run(&detail::add_lattice_sums_avx2<D>, wa, ua);
  run(&detail::add_lattice_sums_avx2<D>, was, uas, scale.data());
  for (int p = 0; p < slots; ++p) {
    INFO("point " << p);
    REQUIRE(wa[p] == w[p]);
    REQUIRE(ua[p] == u[p]);
    REQUIRE(was[p] == ws[p]);
    REQUIRE(uas[p] == us[p]);
  }
}

TEST_CASE("artificial viscosity: a pressure that repels approaching pairs, doubling when lengths halve", "[operators]") {
  // Two particles on x, j at distance d from i and closing at speed v. With C_i = I the gradient is
  // Q w(d) / d^2 (r_j - r_i), Q = alpha rho c l0 v / d (Pa): a pressure whose gradient points at j,
  // so -grad Q / rho pushes i away from j.
  const double c = 20.0;  // m/s, given so that it does not depend on a fluid height
  const double v = 0.5;   // m/s closing speed
  auto grad_q = [&](double l0, double d, double closing) {
    ModelOptions o;
    o.l0 = l0;
    o.av_sound_speed = c;
    const Model<2> model = compile_model<2>(o, FluidOptions{}, Vec<2>::Zero(), 1.0);
    const std::vector<Vec<2>> pts{Vec<2>::Zero(), Vec<2>(d, 0.0)};
    const std::vector<Vec<2>> u{Vec<2>::Zero(), Vec<2>(-closing, 0.0)};
    const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
    const std::vector<Mat<2>> C(2, Mat<2>::Identity());
    std::vector<Vec<2>> out;
    artificial_viscosity_gradient<2>(model, pts, list, nullptr, C, u, out);
    const double q = o.av_alpha * model.fluid.density * c * l0 * closing / d;  // Pa
    return std::make_pair(out[0], q * kernel_weight(d, model.re) / d);  // gradient, expected x component
  };
  // Round-off of a handful of products and quotients.
  constexpr double kRelTolerance = 1e-12;
  const double l0 = 0.01;
  const auto [g, expected] = grad_q(l0, 1.3 * l0, v);
  CHECK(g.x() == Approx(expected).epsilon(kRelTolerance));
  CHECK(g.x() > 0.0);  // towards j: -grad Q drives i away
  CHECK(g.y() == 0.0);
  // A pressure's gradient over the same configuration at half the size is twice as steep.
  const auto [g_half, expected_half] = grad_q(0.5 * l0, 0.65 * l0, v);
  CHECK(g_half.x() == Approx(2.0 * g.x()).epsilon(kRelTolerance));
  CHECK(expected_half == Approx(2.0 * expected).epsilon(kRelTolerance));
  // Separating pairs feel nothing.
  const auto [g_sep, unused] = grad_q(l0, 1.3 * l0, -v);
  CHECK(g_sep.norm() == 0.0);
}

// Eq. 21 on a pair: the closing normal speed comes back as b times itself, opening; momentum and
// the tangential velocities are untouched; opening pairs and pairs beyond the collision distance
// feel nothing.
TEST_CASE("collision model: an approaching pair separates at b times its closing speed, momentum kept", "[operators]") {
  const double l0 = 0.01;
  const Model<2> model = unit_model<2>(l0);
  const double b = model.options.collision_b, dc = model.options.collision_distance * l0;
  const WallSet<2> no_walls;
  WallContacts<2> contacts;
  auto change = [&](double d, const Vec<2>& ui, const Vec<2>& uj) {
    const Vec<2> dir = Vec<2>(3.0, 4.0) / 5.0;  // the pair's line, off the axes
    const std::vector<Vec<2>> pts{Vec<2>(0.1, 0.2), Vec<2>(0.1, 0.2) + d * dir};
    const std::vector<Vec<2>> u{ui, uj};
    const NeighbourList list = slosh::test::neighbours_of<2>(pts, model.list_radius);
    contacts.resize(pts.size());
    for (auto& c : contacts.count) c = 0;
    std::vector<Vec<2>> du;
    const std::size_t colliding = collision_velocity_change<2>(model, no_walls, 1e-3, pts, pts, u, list, contacts, du);
    return std::make_tuple(du, colliding, dir);
  };
  // Round-off of a few products.
  constexpr double kTolerance = 1e-14;  // m/s
  const Vec<2> ui(1.0, 0.3), uj(-0.5, 0.2);
  const auto [du, colliding, dir] = change(0.7 * l0, ui, uj);
  REQUIRE(colliding == 2);
  const Vec<2> vi = ui + du[0], vj = uj + du[1];
  const double closing = (ui - uj).dot(dir);
  REQUIRE(closing > 0.0);
  CHECK((vi - vj).dot(dir) == Approx(-b * closing).epsilon(0.0).margin(kTolerance));
  CHECK(((vi + vj) - (ui + uj)).norm() <= kTolerance);  // equal masses: momentum kept
  const Vec<2> tangent(-dir.y(), dir.x());
  CHECK(std::abs((vi - ui).dot(tangent)) <= kTolerance);
  CHECK(std::abs((vj - uj).dot(tangent)) <= kTolerance);
  // Opening, or beyond the collision distance: nothing.
  const auto [du_open, colliding_open, d1] = change(0.7 * l0, uj, ui);
  CHECK(colliding_open == 0);
  CHECK(du_open[0].norm() + du_open[1].norm() == 0.0);
  const auto [du_far, colliding_far, d2] = change(1.001 * dc, ui, uj);
  CHECK(colliding_far == 0);
  CHECK(du_far[0].norm() + du_far[1].norm() == 0.0);
}

// The wall's partner is the particle's mirror image, at twice its distance from the wall, moving
// with the wall. The contact was measured at r^n with the wall at its pose of t; the explicit stage
// moved the particle to r*, and in the step the wall moves too: the partner is taken at t + dt,
// from the particle's move less the wall's, along the contact's normal.
TEST_CASE("collision model: a wall partner at t + dt reflects the closing speed relative to a moving wall", "[operators]") {
  const double l0 = 0.01;
  const Model<2> model = unit_model<2>(l0);
  const double b = model.options.collision_b, dc = model.options.collision_distance * l0;
  WallSet<2> walls;
  walls.add("tank", slosh::geometry::make_segment_index(slosh::geometry::make_rectangle(Vec<2>(0, 0), Vec<2>(1, 1))), true);
  const double floor_speed = 0.4;  // m/s, the tank rising
  MotionSpec rise;
  rise.kind = "constant_velocity";
  rise.axis = Eigen::Vector3d::UnitY();
  rise.speed = floor_speed;
  walls.set_motion(0, make_motion(rise));
  walls.set_time(0.0);
  const double dt = 0.1 * l0 / floor_speed;  // s: the floor rises 0.1 l0 in the step
  // At r^n the particle is 0.5 l0 above the floor: its mirror 1.0 l0 away, beyond the collision
  // distance (0.85 l0).
  const double x = 0.5, above_n = 0.5 * l0;
  REQUIRE(2.0 * above_n > dc);
  const std::vector<Vec<2>> at_n{Vec<2>(x, above_n)};
  const std::vector<Vec<2>> u{Vec<2>(0.2, -1.0)};  // closing on the floor
  WallContacts<2> contacts;
  contacts.resize(1);
  contacts.invalidate();
  update_contacts(walls, model, at_n, contacts);
  REQUIRE(contacts.count[0] == 1);
  REQUIRE(contacts.of(0)[0].distance == Approx(above_n).epsilon(0.0).margin(1e-12));
  const NeighbourList list = slosh::test::neighbours_of<2>(at_n, model.list_radius);
  std::vector<Vec<2>> du;
  auto collides = [&](double step, const Vec<2>& move_l0, const std::vector<Vec<2>>& velocity) {
    const std::vector<Vec<2>> at_star{at_n[0] + l0 * move_l0};
    return collision_velocity_change<2>(model, walls, step, at_star, at_n, velocity, list, contacts, du) == 1;
  };
  // The particle's own move: 0.2 l0 down, to 0.3 l0 above the floor (0.2 l0 with the floor's
  // rise). Taken at r^n, as before session 23, the partner would have been out of reach.
  CHECK_FALSE(collides(0.0, Vec<2>::Zero(), u));
  REQUIRE(collides(0.0, Vec<2>(0.0, -0.2), u));
  const Vec<2> v = u[0] + du[0];
  constexpr double kTolerance = 1e-12;  // m/s, round-off of the wall's velocity and the products
  const double closing = floor_speed - u[0].y();  // 1.4 m/s towards the floor, relative to it
  CHECK(v.y() - floor_speed == Approx(b * closing).epsilon(0.0).margin(kTolerance));
  CHECK(v.x() == Approx(u[0].x()).epsilon(0.0).margin(kTolerance));  // no tangential change
  // The wall's move: 0.05 l0 down and 0.3 l0 along the floor leaves the particle 0.45 l0 above
  // the floor at rest (mirror 0.9 l0, out of reach), 0.35 l0 above the rising one (0.7 l0).
  CHECK_FALSE(collides(0.0, Vec<2>(0.3, -0.05), u));
  CHECK(collides(dt, Vec<2>(0.3, -0.05), u));
  // Only the normal part of a move counts: 0.1 l0 up and 0.3 l0 along, with the floor's rise,
  // leaves the gap at 0.5 l0 (a move's length, 0.32 l0, would bring it within reach).
  CHECK_FALSE(collides(dt, Vec<2>(0.3, 0.1), u));
  // Moving away from the floor faster than it rises: nothing.
  CHECK_FALSE(collides(dt, Vec<2>(0.0, -0.2), {Vec<2>(0.2, 0.5)}));
  CHECK(du[0].norm() == 0.0);
}
