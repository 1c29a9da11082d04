#include "engine/amg.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace slosh::engine;
using slosh::test::Threads;

namespace {

// The 5-point Laplacian on an n x n grid with Dirichlet values outside (the PPE's shape: a
// positive-definite M-matrix whose rows next to the boundary are diagonally dominant).
SparseRows grid_laplacian(int n) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [n](int i, int j) { return i * n + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      t.emplace_back(id(i, j), id(i, j), 4.0);
      if (i > 0) t.emplace_back(id(i, j), id(i - 1, j), -1.0);
      if (i + 1 < n) t.emplace_back(id(i, j), id(i + 1, j), -1.0);
      if (j > 0) t.emplace_back(id(i, j), id(i, j - 1), -1.0);
      if (j + 1 < n) t.emplace_back(id(i, j), id(i, j + 1), -1.0);
    }
  SparseRows A(n * n, n * n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

// The MPS Laplacian's stencil: weights w = re/r - 1 to every lattice neighbour within re = 2.1 l0
// (l0 = 1), on an n x n block held at zero on its top row (the free surface).
SparseRows mps_laplacian(int n) {
  const double re = 2.1;
  std::vector<Eigen::Triplet<double>> t;
  auto id = [n](int i, int j) { return i * n + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double diag = 0.0;
      for (int di = -2; di <= 2; ++di)
        for (int dj = -2; dj <= 2; ++dj) {
          const double r = std::hypot(di, dj);
          if ((di == 0 && dj == 0) || r >= re) continue;
          const double w = re / r - 1.0;
          const int ii = i + di, jj = j + dj;
          if (jj < 0 || jj >= n || ii < 0) continue;  // side and bottom walls: no neighbour (Neumann)
          diag += w;
          if (ii >= n) continue;  // above the surface: P = 0 (Dirichlet), diagonal only
          t.emplace_back(id(i, j), id(ii, jj), -w);
        }
      t.emplace_back(id(i, j), id(i, j), diag);
    }
  SparseRows A(n * n, n * n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = u(gen);
  return v;
}

struct Solve {
  CgSummary summary;
  Eigen::VectorXd x;
  double true_residual;
};

// CG from zero on A x = A x_exact (x_exact random), preconditioned by M (nullptr: Jacobi).
Solve solve_with(const SparseRows& A, const AmgPreconditioner* M, double tolerance = 1e-8) {
  const Eigen::VectorXd exact = random_vector(A.rows(), 7);
  const Eigen::VectorXd b = A * exact;
  CgWorkspace work;
  Solve s;
  s.x = Eigen::VectorXd::Zero(A.rows());
  s.summary = conjugate_gradient(A, b, s.x, tolerance, 5000, M, work);
  s.true_residual = (b - A * s.x).norm() / b.norm();
  return s;
}

Solve solve(const SparseRows& A, bool amg, double tolerance = 1e-8) {
  AmgPreconditioner M;
  if (amg) REQUIRE(M.build(A));
  return solve_with(A, amg ? &M : nullptr, tolerance);
}

// CG needs v^T M u = u^T M v and u^T M u > 0: checked on two random vectors (the forward/backward
// smoothing pair gives the symmetry to round-off).
void check_symmetric_positive(const AmgPreconditioner& M, Eigen::Index rows) {
  const Eigen::VectorXd u = random_vector(rows, 1), v = random_vector(rows, 2);
  Eigen::VectorXd Mu, Mv;
  M.apply(u, Mu);
  M.apply(v, Mv);
  CHECK(std::abs(v.dot(Mu) - u.dot(Mv)) <= 1e-12 * std::abs(v.dot(Mu)) + 1e-14);
  CHECK(u.dot(Mu) > 0.0);
  CHECK(v.dot(Mv) > 0.0);
}

// How far apart two hierarchies' V-cycles land on one random vector (0: the same bits).
double cycle_difference(const AmgPreconditioner& a, const AmgPreconditioner& b, Eigen::Index rows) {
  const Eigen::VectorXd r = random_vector(rows, 5);
  Eigen::VectorXd za, zb;
  a.apply(r, za);
  b.apply(r, zb);
  return (za - zb).norm();
}

}  // namespace

TEST_CASE("AMG-preconditioned CG reaches the requested residual on a Dirichlet Laplacian", "[amg]") {
  for (const SparseRows& A : {grid_laplacian(64), mps_laplacian(60)}) {
    const Solve s = solve(A, true, 1e-10);
    CHECK(s.summary.converged);
    // The recursive residual CG stops on and the true one agree to round-off.
    CHECK(s.true_residual <= 1.01e-10);
    CHECK(std::abs(s.true_residual - s.summary.residual) < 1e-12);
  }
}

TEST_CASE("The V-cycle is a symmetric positive-definite operator", "[amg]") {
  const SparseRows A = mps_laplacian(70);
  AmgPreconditioner M;
  REQUIRE(M.build(A));
  REQUIRE(M.levels() >= 2);  // 4,900 rows: at least one coarse level below the fine one
  check_symmetric_positive(M, A.rows());
}

TEST_CASE("A coarse level whose factor is cheap is solved directly and ends the hierarchy", "[amg]") {
  // The MPS stencil on 70 x 70 (4,900 rows): its first coarse level (840 rows) lies between
  // coarse_rows and direct_rows. A 2D stencil's factor fills little, so that level becomes the
  // coarsest.
  const SparseRows A = mps_laplacian(70);
  AmgOptions smoothed;  // the same hierarchy with every level above coarse_rows smoothed
  smoothed.direct_fill = 0.0;
  AmgOptions filled = smoothed;  // a fill bound below what the level's factor needs
  filled.direct_fill = 1.0;
  AmgPreconditioner direct, all_smoothed(smoothed), too_filled(filled);
  REQUIRE(direct.build(A));
  REQUIRE(all_smoothed.build(A));
  REQUIRE(too_filled.build(A));
  const AmgOptions defaults;
  const std::size_t coarsest = direct.rows(direct.levels() - 1);
  INFO("levels " << direct.levels() << " (coarsest " << coarsest << " rows) against " << all_smoothed.levels() << " (coarsest "
                 << all_smoothed.rows(all_smoothed.levels() - 1) << ")");
  CHECK(coarsest > static_cast<std::size_t>(defaults.coarse_rows));
  CHECK(coarsest <= static_cast<std::size_t>(defaults.direct_rows));
  CHECK(direct.levels() < all_smoothed.levels());
  // The factor that decided it: within the default bound, beyond the tighter one.
  const double fill = static_cast<double>(direct.coarse_factor_entries()) /
                      static_cast<double>(direct.nonzeros(direct.levels() - 1));
  INFO("the coarsest level's factor holds " << fill << " times its entries");
  CHECK(fill <= defaults.direct_fill);
  CHECK(fill > filled.direct_fill);
  CHECK(all_smoothed.rows(all_smoothed.levels() - 1) <= static_cast<std::size_t>(defaults.coarse_rows));
  // Above the levels that differ the hierarchies are the same, so the fill bound alone decided.
  for (int l = 0; l < direct.levels(); ++l) CHECK(direct.rows(l) == all_smoothed.rows(l));
  CHECK(too_filled.levels() == all_smoothed.levels());
  check_symmetric_positive(direct, A.rows());
  // The exact coarse correction converges faster: a smaller residual after the same iterations
  // (this small case needs 8 either way to 1e-8; the tanks' larger ones lose 10-13 %).
  const Solve with_direct = solve_with(A, &direct);
  REQUIRE(with_direct.summary.converged);
  CHECK(with_direct.true_residual <= 1.01e-8);
  auto residual_after = [&](const AmgPreconditioner& M, int iterations) {
    const Eigen::VectorXd b = A * random_vector(A.rows(), 7);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(A.rows());
    CgWorkspace work;
    conjugate_gradient(A, b, x, 1e-30, iterations, &M, work);
    return (b - A * x).norm() / b.norm();
  };
  for (int iterations : {2, 4, 6}) {
    const double r_direct = residual_after(direct, iterations), r_smoothed = residual_after(all_smoothed, iterations);
    INFO(iterations << " iterations: residual " << r_direct << " against " << r_smoothed);
    CHECK(r_direct < r_smoothed);
  }
}

TEST_CASE("The V-cycle's returned r.z is the dot product of its input and output", "[amg]") {
  // CG takes r.z from the V-cycle's last sweep instead of a pass of its own: it must be r.dot(z)
  // (to round-off) with one or more sweeps, several smoother blocks, and a one-level hierarchy.
  const SparseRows A = mps_laplacian(70);  // 4,900 rows
  const Eigen::VectorXd r = random_vector(A.rows(), 3);
  struct Variant {
    const char* name;
    AmgOptions options;
  };
  AmgOptions two_sweeps, many_blocks, one_level, no_sweeps;
  two_sweeps.sweeps = 2;
  many_blocks.rows_per_block = 256;  // as many blocks as threads, each a few hundred rows
  one_level.max_levels = 1;          // the coarsest level is the fine one: a direct solve
  no_sweeps.sweeps = 0;              // read as one sweep
  for (const Variant& v : {Variant{"default", AmgOptions{}}, Variant{"two sweeps", two_sweeps},
                           Variant{"small blocks", many_blocks}, Variant{"one level", one_level},
                           Variant{"zero sweeps", no_sweeps}}) {
    INFO(v.name);
    AmgPreconditioner M(v.options);
    REQUIRE(M.build(A));
    Eigen::VectorXd z;
    const double rz = M.apply(r, z);
    CHECK(std::isfinite(rz));
    CHECK(rz > 0.0);
    CHECK(std::abs(rz - r.dot(z)) <= 1e-12 * std::abs(r.dot(z)));
  }
}

TEST_CASE("AMG iterations stay nearly flat as the grid is refined; Jacobi's grow as 1/h", "[amg]") {
  const Solve coarse = solve(grid_laplacian(64), true), fine = solve(grid_laplacian(256), true);
  const Solve coarse_j = solve(grid_laplacian(64), false), fine_j = solve(grid_laplacian(256), false);
  REQUIRE(coarse.summary.converged);
  REQUIRE(fine.summary.converged);
  REQUIRE(fine_j.summary.converged);
  INFO("AMG " << coarse.summary.iterations << " -> " << fine.summary.iterations << ", Jacobi "
              << coarse_j.summary.iterations << " -> " << fine_j.summary.iterations);
  // Four times the resolution (16x the unknowns): CG with Jacobi needs about 4x the iterations (the
  // condition number grows as 1/h^2); a multigrid preconditioner must not grow by more than half.
  CHECK(fine.summary.iterations <= 1.5 * coarse.summary.iterations);
  CHECK(fine_j.summary.iterations >= 3.0 * coarse_j.summary.iterations);
  CHECK(fine.summary.iterations * 10 < fine_j.summary.iterations);
}

TEST_CASE("AMG-CG is bit-for-bit repeatable with a fixed thread count and converges with any", "[amg]") {
  const SparseRows A = mps_laplacian(90);  // 8,100 rows: two smoother blocks with two threads
  // Two and three threads (three blocks over a team of three, or the machine's count): the solve is
  // one parallel region whose threads all branch on the same sums (core/parallel.hpp, Team).
  for (int team : {omp_get_max_threads(), 3}) {
    INFO("threads " << team);
    Threads scope(team);
    const Solve first = solve(A, true), second = solve(A, true);
    CHECK(first.summary.converged);
    CHECK(first.summary.iterations == second.summary.iterations);
    CHECK((first.x.array() == second.x.array()).all());
  }
  Solve serial;
  {
    Threads scope(1);
    serial = solve(A, true);
  }
  CHECK(serial.summary.converged);
  CHECK(serial.true_residual <= 1.01e-8);
}

TEST_CASE("One hierarchy gives the same V-cycle bits whatever team applies it", "[amg]") {
  // The V-cycle's sums follow its smoother blocks, fixed when the hierarchy is built; the team that
  // runs it only shares out rows. So a hierarchy built at 3 threads (three blocks on the fine level)
  // must return the same z and r.z applied by 3, 2 or 1 threads.
  const SparseRows A = mps_laplacian(90);  // 8,100 rows
  const Eigen::VectorXd r = random_vector(A.rows(), 11);
  AmgPreconditioner M;
  Eigen::VectorXd z3;
  bool built = false;
  double rz3 = 0.0;
  {
    Threads scope(3);
    built = M.build(A);
    if (built) rz3 = M.apply(r, z3);
  }
  REQUIRE(built);
  double rz_other[2] = {0.0, 0.0};
  Eigen::VectorXd z_other[2];
  for (int t : {2, 1}) {
    Threads scope(t);
    rz_other[t - 1] = M.apply(r, z_other[t - 1]);
  }
  for (int t : {2, 1}) {
    INFO("applied by " << t << " threads");
    CHECK(rz_other[t - 1] == rz3);
    CHECK((z_other[t - 1].array() == z3.array()).all());
  }
}

TEST_CASE("CG reports a right-hand side with a NaN as not converged", "[amg]") {
  // The PPE retries a failed solve with incomplete Cholesky and never hands NaN to the particles:
  // a NaN must not pass the convergence test (every comparison with it is false).
  const SparseRows A = mps_laplacian(70);
  Eigen::VectorXd b = random_vector(A.rows(), 5);
  b[17] = std::numeric_limits<double>::quiet_NaN();
  AmgPreconditioner M;
  REQUIRE(M.build(A));
  const AmgPreconditioner* jacobi = nullptr;
  const AmgPreconditioner* amg = &M;
  for (const AmgPreconditioner* pre : {jacobi, amg}) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(A.rows());
    CgWorkspace work;
    const CgSummary s = conjugate_gradient(A, b, x, 1e-8, 200, pre, work);
    CHECK_FALSE(s.converged);
  }
}

TEST_CASE("AMG refuses a matrix with a non-positive diagonal", "[amg]") {
  SparseRows A = grid_laplacian(8);
  A.coeffRef(5, 5) = 0.0;
  AmgPreconditioner M;
  CHECK_FALSE(M.build(A));
}

// Refresh keeps the last build's hierarchy and sets up only the fine smoother for a new matrix:
// on the matrix it was built for it is the same preconditioner (bit for bit), and on a matrix whose
// weights moved by up to 10 % (particles a step later) CG still reaches the residual, in at most
// kAmgRebuildIterationRatio (ppe.cpp, 1.5) times the iterations of a fresh build.
TEST_CASE("An AMG refresh equals a build on the same matrix and still preconditions a perturbed one", "[amg]") {
  const SparseRows A = mps_laplacian(60);
  SparseRows B = A;  // off-diagonal weights scaled by 1 +- 10 %, symmetric, rows kept diagonally dominant
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int i = 0; i < B.outerSize(); ++i)
    for (SparseRows::InnerIterator it(B, i); it; ++it)
      if (it.col() > i) it.valueRef() *= 1.0 + u(gen);
  for (int i = 0; i < B.outerSize(); ++i)
    for (SparseRows::InnerIterator it(B, i); it; ++it)
      if (it.col() < i) it.valueRef() = B.coeff(it.col(), i);
  for (int i = 0; i < B.outerSize(); ++i) {
    double off = 0.0, diag_from_a = 0.0, off_a = 0.0;
    for (SparseRows::InnerIterator it(B, i); it; ++it)
      if (it.col() != i) off += it.value();
    for (SparseRows::InnerIterator it(A, i); it; ++it)
      if (it.col() != i) off_a += it.value();
    diag_from_a = A.coeff(i, i);
    B.coeffRef(i, i) = diag_from_a + off_a - off;  // the same Dirichlet part, the new row sum
  }
  AmgPreconditioner built, refreshed;
  REQUIRE(built.build(A));
  REQUIRE(refreshed.build(A));
  REQUIRE(refreshed.refresh(A));
  CHECK(cycle_difference(built, refreshed, A.rows()) == 0.0);

  auto iterations = [&](const AmgPreconditioner& M) {
    const Solve s = solve_with(B, &M);
    REQUIRE(s.summary.converged);
    return s.summary.iterations;
  };
  AmgPreconditioner fresh;
  REQUIRE(fresh.build(B));
  REQUIRE(refreshed.refresh(B));
  const int n_fresh = iterations(fresh), n_refreshed = iterations(refreshed);
  INFO("fresh " << n_fresh << ", refreshed " << n_refreshed << " iterations");
  CHECK(n_refreshed <= 1.5 * n_fresh);
}

namespace {

// The MPS stencil of mps_laplacian on an n-wide block whose column j holds height[j] particles: a
// free surface with waves. The unknowns are numbered in particle order (particle id i n + j), as
// the PPE numbers them; particles[row] is each row's id.
struct Block {
  SparseRows A;
  std::vector<int> particles;
};

Block mps_block(const std::vector<int>& height) {
  const int n = static_cast<int>(height.size());
  const double re = 2.1;
  Block block;
  std::vector<int> row_of(static_cast<std::size_t>(n * (*std::max_element(height.begin(), height.end()) + 3)), -1);
  auto inside = [&](int i, int j) { return j >= 0 && j < n && i >= 0 && i < height[static_cast<std::size_t>(j)]; };
  for (int i = 0; static_cast<std::size_t>(i * n) < row_of.size(); ++i)
    for (int j = 0; j < n; ++j)
      if (inside(i, j)) {
        row_of[static_cast<std::size_t>(i * n + j)] = static_cast<int>(block.particles.size());
        block.particles.push_back(i * n + j);
      }
  std::vector<Eigen::Triplet<double>> t;
  for (int row = 0; row < static_cast<int>(block.particles.size()); ++row) {
    const int i = block.particles[static_cast<std::size_t>(row)] / n, j = block.particles[static_cast<std::size_t>(row)] % n;
    double diag = 0.0;
    for (int di = -2; di <= 2; ++di)
      for (int dj = -2; dj <= 2; ++dj) {
        const double r = std::hypot(di, dj);
        if ((di == 0 && dj == 0) || r >= re) continue;
        const int ii = i + di, jj = j + dj;
        if (jj < 0 || jj >= n || ii < 0) continue;  // side and bottom walls (Neumann)
        const double w = re / r - 1.0;
        diag += w;
        if (inside(ii, jj)) t.emplace_back(row, row_of[static_cast<std::size_t>(ii * n + jj)], -w);
        // else: a surface particle at P = 0 (Dirichlet), diagonal only
      }
    t.emplace_back(row, row, diag);
  }
  const auto m = static_cast<Eigen::Index>(block.particles.size());
  block.A = SparseRows(m, m);
  block.A.setFromTriplets(t.begin(), t.end());
  block.A.makeCompressed();
  return block;
}

// Each row of `now` as a row of `before` (both in particle order), -1 where `now` has a new unknown.
std::vector<int> old_rows(const Block& before, const Block& now) {
  std::vector<int> old(now.particles.size(), -1);
  for (std::size_t r = 0; r < now.particles.size(); ++r) {
    const auto at = std::lower_bound(before.particles.begin(), before.particles.end(), now.particles[r]);
    if (at != before.particles.end() && *at == now.particles[r]) old[r] = static_cast<int>(at - before.particles.begin());
  }
  return old;
}

}  // namespace

// A step whose free surface moved: some particles joined the unknowns, some left. The remapped
// hierarchy (the last build's, level 0's prolongator rows carried over by particle) must still be a
// symmetric positive-definite V-cycle, or CG would fail, and must precondition as a kept hierarchy
// does (ppe.cpp rebuilds beyond kAmgRebuildIterationRatio, 1.5, times the build's iterations).
TEST_CASE("An AMG remap carries a hierarchy over to unknowns that changed", "[amg]") {
  const int n = 60;
  std::vector<int> flat(n, 50), wave(n);
  for (int j = 0; j < n; ++j) wave[static_cast<std::size_t>(j)] = 50 + static_cast<int>(std::lround(2.0 * std::sin(0.3 * j)));
  const Block before = mps_block(flat), now = mps_block(wave);
  const std::vector<int> old = old_rows(before, now);
  const auto fresh_rows = std::count(old.begin(), old.end(), -1);
  const auto kept = static_cast<std::size_t>(std::count_if(old.begin(), old.end(), [](int o) { return o >= 0; }));
  REQUIRE(fresh_rows > 0);                      // particles joined the unknowns
  REQUIRE(kept < before.particles.size());      // and others left them

  SECTION("the same unknowns: a remap is a refresh, bit for bit") {
    std::vector<int> identity(before.particles.size());
    for (std::size_t r = 0; r < identity.size(); ++r) identity[r] = static_cast<int>(r);
    AmgPreconditioner refreshed, remapped;
    REQUIRE(refreshed.build(before.A));
    REQUIRE(remapped.build(before.A));
    REQUIRE(refreshed.refresh(before.A));
    REQUIRE(remapped.remap(before.A, identity));
    CHECK(cycle_difference(refreshed, remapped, before.A.rows()) == 0.0);
  }
  SECTION("new unknowns: still symmetric positive definite, and still a good preconditioner") {
    AmgPreconditioner M, fresh;
    REQUIRE(M.build(before.A));
    const int levels = M.levels();
    REQUIRE(levels >= 2);
    const CsrMatrix P = M.prolongator(0);  // the build's, before the remap moves its rows
    REQUIRE(M.remap(now.A, old));
    CHECK(M.levels() == levels);  // carried over, not rebuilt
    CHECK(M.builds() == 1);
    // Each unknown that stayed has its row of the build's prolongator; a new one the row of its
    // strongest neighbour that stayed (the first of equal ones), or an empty row without one.
    const CsrMatrix& Q = M.prolongator(0);
    REQUIRE(Q.rows == now.particles.size());
    CHECK(Q.cols == P.cols);
    int new_rows = 0, borrowed = 0;
    for (std::size_t i = 0; i < Q.rows; ++i) {
      const int length = Q.start[i + 1] - Q.start[i];
      int source = old[i];
      if (source < 0) {
        ++new_rows;
        double strongest = 0.0;
        for (SparseRows::InnerIterator e(now.A, static_cast<Eigen::Index>(i)); e; ++e) {
          const std::size_t j = static_cast<std::size_t>(e.col());
          if (j != i && old[j] >= 0 && std::abs(e.value()) > strongest) {
            strongest = std::abs(e.value());
            source = old[j];
          }
        }
        if (source < 0) {
          CHECK(length == 0);
          continue;
        }
        ++borrowed;
      }
      const std::size_t o = static_cast<std::size_t>(source);
      REQUIRE(length == P.start[o + 1] - P.start[o]);
      for (int k = 0; k < length; ++k) {
        CHECK(Q.col[static_cast<std::size_t>(Q.start[i] + k)] == P.col[static_cast<std::size_t>(P.start[o] + k)]);
        CHECK(Q.val[static_cast<std::size_t>(Q.start[i] + k)] == P.val[static_cast<std::size_t>(P.start[o] + k)]);
      }
    }
    INFO(new_rows << " new unknowns, " << borrowed << " of them with a neighbour's row");
    CHECK(new_rows > 0);
    CHECK(borrowed > 0);
    check_symmetric_positive(M, now.A.rows());
    REQUIRE(fresh.build(now.A));
    auto iterations = [&](const AmgPreconditioner& P) {
      const Solve s = solve_with(now.A, &P);
      REQUIRE(s.summary.converged);
      CHECK(s.true_residual <= 1.01e-8);
      return s.summary.iterations;
    };
    const int n_fresh = iterations(fresh), n_remapped = iterations(M);
    INFO("fresh " << n_fresh << ", remapped " << n_remapped << " iterations");
    CHECK(n_remapped <= 1.5 * n_fresh);
  }
  SECTION("a map that breaks the contract builds afresh") {
    std::vector<int> shuffled = old;
    std::reverse(shuffled.begin(), shuffled.end());  // kept rows out of order
    std::vector<int> too_far = old;
    too_far.back() = static_cast<int>(before.particles.size());  // no such row
    for (const std::vector<int>* bad : {&shuffled, &too_far}) {
      AmgPreconditioner M, fresh;
      REQUIRE(M.build(before.A));
      REQUIRE(M.remap(now.A, *bad));
      CHECK(M.builds() == 2);  // the remap fell back to a build
      REQUIRE(fresh.build(now.A));
      CHECK(cycle_difference(M, fresh, now.A.rows()) == 0.0);
    }
    AmgPreconditioner M, fresh;
    REQUIRE(M.build(before.A));
    REQUIRE(M.remap(now.A, std::vector<int>(3, 0)));  // a map of the wrong length
    REQUIRE(fresh.build(now.A));
    CHECK(cycle_difference(M, fresh, now.A.rows()) == 0.0);
  }
}

namespace {

// A prolongator of the shape the build makes: each fine row of an n x n grid carries its 2 x 2
// aggregate with weight 1 - omega-ish and, for some rows, a neighbouring aggregate with a small
// weight (the smoothing's reach), values drawn at random so that no two entries are alike.
SparseRows test_prolongator(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.05, 0.4);
  const int na = (n + 1) / 2;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int row = i * n + j, own = (i / 2) * na + j / 2;
      t.emplace_back(row, own, 1.0 - u(gen));
      if (i % 2 == 1 && i / 2 + 1 < na) t.emplace_back(row, own + na, u(gen));
      if (j % 2 == 1 && j / 2 + 1 < na) t.emplace_back(row, own + 1, u(gen));
    }
  SparseRows P(n * n, na * na);
  P.setFromTriplets(t.begin(), t.end());
  P.makeCompressed();
  return P;
}

CsrView view(const SparseRows& M) {
  return {static_cast<std::size_t>(M.rows()), static_cast<std::size_t>(M.cols()), M.outerIndexPtr(), M.innerIndexPtr(),
          M.valuePtr()};
}

// C from galerkin_product against Eigen's R A P; each row's columns distinct.
void check_galerkin(const SparseRows& A, const SparseRows& P, std::size_t blocks, CsrMatrix& C) {
  const SparseRows R = SparseRows(P.transpose());
  std::vector<GalerkinScratch> scratch;
  galerkin_product(view(A), view(P), view(R), C, blocks, scratch);
  const SparseRows expected = SparseRows(R * A * P);
  REQUIRE(C.rows == static_cast<std::size_t>(expected.rows()));
  REQUIRE(C.cols == static_cast<std::size_t>(expected.cols()));
  const double scale = expected.coeffs().cwiseAbs().maxCoeff();
  // Sums of some hundred products taken in another order: round-off of a few ulps of the largest entry.
  constexpr double kRoundOff = 1e-13;
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t I = 0; I < C.rows; ++I) {
    std::vector<int> cols(C.col.begin() + C.start[I], C.col.begin() + C.start[I + 1]);
    std::sort(cols.begin(), cols.end());
    REQUIRE(std::adjacent_find(cols.begin(), cols.end()) == cols.end());
    for (int k = C.start[I]; k < C.start[I + 1]; ++k) t.emplace_back(static_cast<int>(I), C.col[k], C.val[k]);
  }
  SparseRows ours(expected.rows(), expected.cols());
  ours.setFromTriplets(t.begin(), t.end());
  const SparseRows difference = SparseRows(ours - expected);
  CHECK(difference.coeffs().cwiseAbs().maxCoeff() <= kRoundOff * scale);
  CHECK(static_cast<Eigen::Index>(C.start[C.rows]) == expected.nonZeros());
}

// C against Eigen with one block and with `blocks`, and the two the same to the bit.
void check_galerkin_split(const SparseRows& A, const SparseRows& P, std::size_t blocks) {
  CsrMatrix one, split;
  check_galerkin(A, P, 1, one);
  check_galerkin(A, P, blocks, split);
  CHECK(one.start == split.start);
  CHECK(one.col == split.col);
  CHECK(one.val == split.val);
}

}  // namespace

TEST_CASE("The Galerkin product R A P is that of Eigen, whatever the block split", "[amg]") {
  SECTION("a small grid, rows split in 1 and 3 blocks") {
    check_galerkin_split(mps_laplacian(24), test_prolongator(24, 11), 3);
  }
  SECTION("coarse rows enough for the parallel blocks (>= 4,096), 1 and 2 threads") {
    const SparseRows A = mps_laplacian(140), P = test_prolongator(140, 12);
    REQUIRE(P.cols() >= 4096);
    Threads scope(2);
    check_galerkin_split(A, P, 2);
  }
}
