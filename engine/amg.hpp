#pragma once
// Smoothed-aggregation algebraic multigrid (Vanek, Mandel & Brezina 1996) as a preconditioner for
// the pressure Poisson matrix, and the preconditioned conjugate gradient that uses it.
//
// Why: with Jacobi, CG's iterations grow as 1/l0 (the condition number of a Laplacian grows as
// 1/l0^2): 206 per step at l0 = 0.005 m and 445 at 0.0025 m in the 2D tank, 83 % of the step.
// One V-cycle costs about four matrix-vector products and keeps the iteration count nearly flat
// as the resolution grows, which is what a cost per particle-step independent of the particle
// count needs.
//
// A hierarchy is built, then kept for a few steps while the particles move (refresh, remap: only
// the fine level's smoother and row map are set up anew; ppe.cpp decides when to rebuild).
// Smoother: l1 hybrid Gauss-Seidel (Baker, Falgout, Kolev & Yang 2011): Gauss-Seidel inside one contiguous block of rows per thread, Jacobi with the
// l1 row sum added to the diagonal across blocks, forward before the coarse correction and backward
// after it, so the V-cycle is symmetric (CG needs that) and convergent whatever the block split,
// and a run with a fixed thread count is bit-for-bit repeatable. Coarsest level: sparse LDL^T.
#include "core/parallel.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace slosh::engine {

using SparseRows = Eigen::SparseMatrix<double, Eigen::RowMajor>;

struct AmgOptions {
  // Strength of connection: j is a strong neighbour of i when |a_ij| >= theta sqrt(m_i m_j), m the
  // rows' largest off-diagonal magnitudes. With MPS weights w = re/r - 1 (re = 2.1 l0) and theta =
  // 0.5, pairs closer than about 1.35 l0 are strong: the 4 nearest in 2D, 6 in 3D on a lattice.
  // Measured (tests/bench, one thread): against the diagonal-based test of Vanek et al. (theta
  // 0.08 sqrt(a_ii a_jj)), which finds no strong pair in 3D (30 neighbours share the diagonal),
  // the 3D solve at 10k unknowns fell from 2.9 s to 34 ms; theta = 0.25 (8 / 18 strong) built
  // costlier levels for the same iterations.
  double strength_threshold = 0.5;
  // Levels stop coarsening below this many rows; the last is solved directly (its LDL^T costs less
  // than one fine-level smoothing sweep at this size).
  int coarse_rows = 400;
  // A coarse level (not the fine one) of at most direct_rows rows is solved directly, and
  // coarsening stops there, when its LDL^T factor (after a fill-reducing ordering) holds at most
  // direct_fill times the level's own entries. Why: the V-cycle reads a level's matrix three times
  // there (two smoothing sweeps and the residual), besides R, P and the levels below; the direct
  // solve reads the factor twice (two triangular sweeps), so it costs about as much at up to 1.5
  // times the entries counting that level alone, more counting the levels below, and its coarse
  // correction is exact. 2.5 is set by the cases measured (docs/validation.md, session 20): the 2D
  // tank at 2.5 mm, an 807-row level whose factor holds 2.05 times its entries, 13.4 -> 12.0 PPE
  // iterations a step (13.40 -> 11.95 at one thread, 13.51 -> 12.10 at two) and faster; the 3D
  // tank at 0.008 m, 689 rows and 1.84 times, 8.82 -> 7.68; the wine glass's 818-row level, 2.84
  // times (a thin shell's graph fills more), solved directly was slower (setup and solve) and stays
  // a smoothed level. direct_rows bounds the symbolic analysis that decides it (an ordering and a
  // column count, once per candidate level and build): with 4,096 the 3D dam break's setup grew
  // 6 % (with 1,000: 4-5 %, the larger factorisations included).
  int direct_rows = 1000;
  double direct_fill = 2.5;
  int max_levels = 12;
  // Prolongator smoothing weight, as a fraction of 1 / lambda_max(D^-1 A): 4/3 is the choice that
  // minimises the energy of the smoothed basis for the model Laplacian (Vanek et al.).
  double prolongator_weight = 4.0 / 3.0;
  int sweeps = 1;  // Gauss-Seidel sweeps before and after the coarse correction
  // Rows per Gauss-Seidel block below which a level runs in one block (parallel start-up, about
  // 35 us on this machine's VM with passive waiting, would cost more than the sweep). At 4096 the
  // 2.5 mm tank's second level (about 7,700 rows) swept in one serial block, 4 % of the step's
  // samples on one thread alone; at 2048 it splits, and a CG iteration on the 40k benchmark took
  // about 5 % less (1.82 -> 1.74 ms, 2 threads, medians of 5, alternating). The row loops keep
  // their own serial bound of 4,096 rows (amg.cpp, kParallelRows).
  std::size_t rows_per_block = 2048;
};

// Compressed sparse rows owned by a level (capacity kept between builds: a rebuild allocates
// only when a level grows).
struct CsrMatrix {
  std::size_t rows = 0, cols = 0;
  std::vector<int> start;  // rows + 1 offsets
  std::vector<int> col;
  std::vector<double> val;
};

// A read-only view of compressed rows: the fine matrix (Eigen's storage) or a level's own.
struct CsrView {
  std::size_t rows = 0, cols = 0;
  const int* start = nullptr;
  const int* col = nullptr;
  const double* val = nullptr;
  std::size_t nonzeros() const { return rows ? static_cast<std::size_t>(start[rows]) : 0; }
};

// Scratch of galerkin_product, one per block of coarse rows (kept between builds).
struct GalerkinScratch {
  std::vector<int> fine_at;           // (R A)_I: where fine column j sits in ra_col, or -1
  std::vector<int> coarse_at;         // C's row I: where coarse column c sits, or before its start
  std::vector<int> ra_col;            // (R A)_I's columns (first-touch order) and values
  std::vector<double> ra_val;
};

// The Galerkin coarse operator C = R A P (R = P^T, given), row by row as (R A) P, without storing
// A P or R A. Rows split into `blocks` static blocks (one scratch each); columns within a row come
// in first-touch order, so C does not depend on the block count.
void galerkin_product(const CsrView& A, const CsrView& P, const CsrView& R, CsrMatrix& C, std::size_t blocks,
                      std::vector<GalerkinScratch>& scratch);

class AmgPreconditioner {
 public:
  // A V-cycle smooths at least once on the way down and once on the way up (its first sweep also
  // starts x from zero and its last sums r.z): sweeps below 1 are read as 1.
  explicit AmgPreconditioner(AmgOptions options = {}) : options_(options) { options_.sweeps = std::max(options_.sweeps, 1); }

  // Builds the hierarchy for A (symmetric positive definite, compressed rows, diagonal present).
  // A must stay alive and unchanged while apply() is used. Returns false when A cannot be
  // handled (a non-positive diagonal, a singular coarsest level); the caller falls back.
  bool build(const SparseRows& A);
  // Reuses the last build's hierarchy for a new matrix with the same unknowns (a step later: the
  // same particles, slightly moved): only the fine level's smoother is set up for it; the
  // prolongators and coarse operators stay those of the build. Builds anew when the size differs
  // or nothing was built. Returns as build() does. The caller rebuilds when the iterations show
  // the hierarchy has drifted from the matrix (ppe.cpp).
  bool refresh(const SparseRows& A);
  // The same reuse for a matrix whose unknowns are partly other particles (a step later, some
  // particles joined or left the free surface): old_row[i] is row i's row in the last matrix, or
  // -1 for an unknown that was none there. Level 0's prolongator keeps the rows of the unknowns that
  // stay; an unknown that is new gets the row of its strongest neighbour that stayed (the largest
  // |a_ij|, the first of equal ones in the row's stored order, by column), so that a smooth error
  // reaches it through the coarse levels as it reaches that neighbour, or an empty row where no
  // neighbour stayed; the coarse levels stay. (Empty rows for every new unknown took the unit
  // test's wave 11 iterations against a fresh build's 7; the borrowed rows take 9.) The rows that
  // stay must keep their order (old_row increasing where it is >= 0: both matrices number their
  // unknowns in particle order; a negative entry is a new unknown). Builds anew when the last
  // hierarchy has one level (its direct solve is of the old matrix) or old_row does not fit.
  bool remap(const SparseRows& A, const std::vector<int>& old_row);
  // Full builds so far (build() itself, or refresh/remap falling back to it).
  std::size_t builds() const { return builds_; }
  // Level `level`'s prolongator (rows: that level's unknowns), for tests.
  const CsrMatrix& prolongator(int level) const { return levels_[static_cast<std::size_t>(level)].P; }
  // The entries of level `level`'s operator, and of the coarsest level's factor L (below its unit
  // diagonal), for tests.
  std::size_t nonzeros(int level) const { return levels_[static_cast<std::size_t>(level)].A.nonzeros(); }
  std::size_t coarse_factor_entries() const { return coarse_.factor_entries(); }
  // z = M^-1 r: one symmetric V-cycle. z is resized. Returns r.z, summed in the cycle's last pass
  // (in a fixed block order: the same thread count gives the same bits).
  double apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;
  // The same V-cycle run by a team already inside its parallel region (the CG solve): every thread
  // of the team calls it, z must already have r's size, and every thread gets r.z.
  double apply(const Eigen::VectorXd& r, Eigen::VectorXd& z, Team& team) const;

  int levels() const { return static_cast<int>(used_); }
  std::size_t rows(int level) const { return levels_[static_cast<std::size_t>(level)].A.rows; }
  // Sum over levels of non-zeros, over the fine level's: the V-cycle's cost in fine products.
  double operator_complexity() const;

 private:
  struct Level {
    CsrView A;             // this level's operator (level 0: the caller's matrix)
    CsrMatrix owned;       // storage of A below level 0
    CsrMatrix P, R;        // prolongation from the next level (rows: this level), and P^T
    Eigen::VectorXd inv_l1_diag;  // 1 / (a_ii + sum over other blocks' columns |a_ij|)
    std::size_t blocks = 1;
    mutable Eigen::VectorXd x, b, r, old;  // scratch of the V-cycle at this level (size_scratch)
  };
  bool setup_smoother(Level& L, std::size_t threads);  // false: a non-positive diagonal
  // The symbolic LDL^T analysis of A (coarse_matrix_ made from it): the factor's entries.
  std::size_t analyse_coarsest(const CsrView& A);
  bool factor_coarsest();  // the numeric factor of the last level (analysed first if it was not)
  enum class Sweep { forward_from_zero, forward, backward };
  // rz: when true, returns the sum of b_i x_i after the sweep (on every thread of the team).
  double smooth(const Level& L, const Eigen::VectorXd& b, Eigen::VectorXd& x, Sweep sweep, bool rz, Team& team) const;
  double cycle(std::size_t level, const Eigen::VectorXd& b, Eigen::VectorXd& x, bool rz, Team& team) const;
  void size_scratch();  // the levels' V-cycle vectors, sized once per build (a team cannot resize them)

  AmgOptions options_;
  std::vector<Level> levels_;  // the first used_ are this build's
  std::size_t used_ = 0;
  std::size_t builds_ = 0;
  // Eigen's LDL^T with the factor's size readable after the symbolic analysis alone (matrixL()
  // asserts a numeric factorisation): analyzePattern sizes L's storage to its entries.
  struct CoarseFactor : Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> {
    std::size_t factor_entries() const { return static_cast<std::size_t>(m_matrix.nonZeros()); }
  };
  CoarseFactor coarse_;
  // The coarsest level's operator as the factor reads it (kept, with its capacity, between builds:
  // the coarsest level's entries, about 6 bytes a particle in the 3D tank at 0.008 m).
  Eigen::SparseMatrix<double> coarse_matrix_;
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t analysed_level_ = kNone;  // the level of this build coarse_ holds the analysis of
  // Setup scratch, kept between builds.
  std::vector<int> aggregate_, first_pass_, strong_start_, strong_;
  // remap's new fine prolongator, swapped with level 0's: both keep their capacity, so a flow that
  // remaps holds a second fine prolongator (about 4 entries, 48 bytes, an unknown in 3D; the
  // memory figure's tank at rest never remaps). In place, as before session 20, a borrowed row
  // could overwrite a row not yet moved.
  CsrMatrix remapped_;
  std::vector<GalerkinScratch> galerkin_;  // one per block of coarse rows
  std::vector<double> diag_, row_max_, filtered_diag_, row_lambda_;
  std::vector<Eigen::Triplet<double>> coarse_entries_;
};

struct CgSummary {
  int iterations = 0;
  double residual = 0.0;  // |b - A x| / |b| (recursive residual, as Eigen's CG reports it)
  bool converged = false;
};

struct CgWorkspace {
  Eigen::VectorXd r, z, p, q, inv_diag;
};

// Preconditioned CG on compressed rows, parallel through the project's seam, warm-started from x.
// preconditioner == nullptr: Jacobi. Stops when |r| <= tolerance |b|.
CgSummary conjugate_gradient(const SparseRows& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, double tolerance,
                             int max_iterations, const AmgPreconditioner* preconditioner, CgWorkspace& work);

}  // namespace slosh::engine
