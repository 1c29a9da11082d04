// Eigen's own OpenMP sparse products open a parallel region per product; on two shared cores with
// passive waiting that doubled the solve time (5.1 ms against 2.7 ms per solve at 2,400 unknowns),
// so Eigen runs serially here (incomplete factorisations, BiCGSTAB); the project's own CG and AMG
// (engine/amg.hpp) and the assembly use the project's parallel seam.
#define EIGEN_DONT_PARALLELIZE
#include "engine/ppe.hpp"

#include "core/parallel.hpp"
#include "core/storage.hpp"
#include "core/timer.hpp"
#include "engine/operators.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cassert>

namespace slosh::engine {
namespace {

// A refreshed AMG hierarchy (the last build's, with the fine smoother set up anew) that needs more than this many
// times the CG iterations of its last full build has drifted from the matrix: rebuild next step.
// 1.5: iterations vary by a few from step to step at a fixed hierarchy; half as many again is drift.
constexpr double kAmgRebuildIterationRatio = 1.5;

struct Entry {
  int col;
  double value;
};

template <class Solver>
void run_solver(Solver& solver, const Eigen::SparseMatrix<double, Eigen::RowMajor>& A, const Eigen::VectorXd& b,
                Eigen::VectorXd& x, const ModelOptions& o, PpeResult& result) {
  solver.setTolerance(o.ppe_tolerance);
  solver.setMaxIterations(o.ppe_max_iterations);
  solver.compute(A);
  x = solver.solveWithGuess(b, x);
  result.iterations = static_cast<int>(solver.iterations());
  result.residual = solver.error();
  result.converged = solver.info() == Eigen::Success;
}

// One V-cycle of the AMG hierarchy as Eigen's BiCGSTAB preconditioner (the interface of Eigen's
// IdentityPreconditioner). The hierarchy is built by the caller, on the symmetric part of the
// matrix: the mirror model's (ERP) matrix differs from a symmetric one only in its wall rows, so the
// V-cycle of its symmetric part is as good an approximate inverse as it is for CG's matrices.
class AmgCycle {
 public:
  void use(const AmgPreconditioner* amg) { amg_ = amg; }
  template <typename M> AmgCycle& analyzePattern(const M&) { return *this; }
  template <typename M> AmgCycle& factorize(const M&) { return *this; }
  template <typename M> AmgCycle& compute(const M&) { return *this; }
  Eigen::VectorXd solve(const Eigen::VectorXd& r) const {
    Eigen::VectorXd z;
    amg_->apply(r, z);
    return z;
  }
  Eigen::ComputationInfo info() const { return amg_ ? Eigen::Success : Eigen::InvalidInput; }

 private:
  const AmgPreconditioner* amg_ = nullptr;
};

}  // namespace

template <int D>
PpeResult PressureSolver<D>::solve(const Model<D>& model, double dt, const std::vector<Vec<D>>& pos,
                                   const NeighbourList& list, const VirtualPoints<D>& walls,
                                   const std::vector<std::uint8_t>& is_surface, const std::vector<double>& number_density,
                                   const std::vector<double>& divergence, const std::vector<Vec<D>>* L,
                                   const std::vector<Mat<D>>* C, std::vector<double>& pressure) {
  PpeResult result;
  Stopwatch watch;
  const std::size_t n = pos.size();
  const ModelOptions& o = model.options;
  const double rho = model.fluid.density, n0 = model.source_n0, scale = model.laplacian_scale;

  // Unknowns: every particle not on the free surface that has a fluid neighbour within re (a row
  // without one would be empty: such a particle is held at P = 0 like the surface).
  row_of_.resize(n);
  parallel_for(n, [&](std::size_t i) {
    bool has_neighbour = false;
    if (!is_surface[i])
      for_each_neighbour_squared(model, pos, list, i, [&](int, const Vec<D>&, double) { has_neighbour = true; });
    row_of_[i] = has_neighbour ? 1 : -1;
  });
  particle_of_.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (row_of_[i] > 0) {
      row_of_[i] = static_cast<int>(particle_of_.size());
      particle_of_.push_back(static_cast<int>(i));
    }
  const std::size_t m = particle_of_.size();
  result.unknowns = m;
  // Only the points in use count: slots past count[i] hold stale values.
  const bool has_foreign_sources = parallel_reduce(n, false, [&](std::size_t i) {
    for (int k = walls.begin(i); k < walls.end(i); ++k)
      if (walls.source[k] >= 0) return true;
    return false;
  }, [](bool a, bool b) { return a || b; });
  result.symmetric = (L == nullptr) && !has_foreign_sources;

  // One row of A = -lap and of b; entries merged by column and sorted, diagonal included.
  auto build_row = [&](int row, std::vector<Entry>& entries, double& rhs) {
    const std::size_t i = static_cast<std::size_t>(particle_of_[row]);
    const Vec<D>* Li = L ? &(*L)[i] : nullptr;
    const Mat<D>* Ci = C ? &(*C)[i] : nullptr;
    entries.clear();
    double diag = 0.0;
    auto add = [&](int particle, double a) {
      diag += a;
      const int col = row_of_[particle];
      if (col < 0) return;  // P = 0 on the surface
      // A column can repeat only when a virtual point sources a fluid particle's pressure (ERP's
      // mirrors): the neighbour list holds each particle once. The search is 8-9 % of a 3D row's
      // assembly (32 entries), so it runs only then.
      if (has_foreign_sources)
        for (Entry& e : entries)
          if (e.col == col) { e.value -= a; return; }
      entries.push_back({col, -a});
    };
    for_each_neighbour(model, pos, list, i, [&](int j, const Vec<D>& r, double, double w) {
      add(j, laplacian_coefficient<D>(scale, w, r, Li, Ci));
    });
    rhs = -((1.0 - o.gamma) * (rho / dt) * divergence[i] - o.gamma * (rho / (dt * dt)) * (number_density[i] - n0) / n0);
    for (int k = walls.begin(i); k < walls.end(i); ++k) {
      const double a = laplacian_coefficient<D>(scale, walls.weight[k], walls.offset[k], Li, Ci);
      rhs += a * walls.pressure_offset[k];
      if (walls.source[k] >= 0) add(walls.source[k], a);
    }
    // The diagonal, merged with the entry that a virtual point sourced from i itself made (ERP's
    // mirror of i), so that each column appears once in the row: Eigen's sparse algorithms and
    // diagonal_of assume it (a debug build's assertion in IncompleteLUT found the duplicate).
    bool merged = false;
    for (Entry& e : entries)
      if (e.col == row) { e.value += diag; merged = true; break; }
    if (!merged) entries.push_back({row, diag});
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.col < b.col; });
  };

  // Pass 1: row lengths. Pass 2: fill the compressed rows in place.
  A_.resize(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
  b_.resize(static_cast<Eigen::Index>(m));
  std::vector<int>& lengths = lengths_;
  lengths.assign(m + 1, 0);
  // A row holds its diagonal and one entry per neighbour within re that is an unknown, unless a
  // virtual point sources its pressure from a fluid particle (ERP), whose entry may merge with a
  // neighbour's: only then is the row built to be counted. Counting without the coefficients, the
  // merge and the sort made the assembly about a third cheaper (docs/validation.md).
  parallel_for(m, [&](std::size_t row) {
    if (!has_foreign_sources) {
      int k = 1;
      for_each_neighbour_squared(model, pos, list, static_cast<std::size_t>(particle_of_[row]),
                                 [&](int j, const Vec<D>&, double) { k += row_of_[static_cast<std::size_t>(j)] >= 0 ? 1 : 0; });
      lengths[row + 1] = k;
      return;
    }
    thread_local std::vector<Entry> entries;
    double rhs;
    build_row(static_cast<int>(row), entries, rhs);
    lengths[row + 1] = static_cast<int>(entries.size());
  });
  for (std::size_t r = 0; r < m; ++r) lengths[r + 1] += lengths[r];
  A_.makeCompressed();
  // The rows are about to be rewritten whole: free the old storage before allocating more
  // (core/storage.hpp says why), with the same headroom.
  if (A_.data().allocatedSize() < lengths[m]) {
    A_.data().clear();
    A_.data().squeeze();
    A_.data().reserve(static_cast<Eigen::Index>(with_headroom(static_cast<std::size_t>(lengths[m]))));
  }
  A_.resizeNonZeros(lengths[m]);
  std::copy(lengths.begin(), lengths.end(), A_.outerIndexPtr());
  parallel_for(m, [&](std::size_t row) {
    thread_local std::vector<Entry> entries;
    double rhs;
    build_row(static_cast<int>(row), entries, rhs);
    assert(static_cast<int>(entries.size()) == lengths[row + 1] - lengths[row]);
    int at = lengths[row];
    for (const Entry& e : entries) {
      A_.innerIndexPtr()[at] = e.col;
      A_.valuePtr()[at] = e.value;
      ++at;
    }
    b_[static_cast<Eigen::Index>(row)] = rhs;
  });
  x_.resize(static_cast<Eigen::Index>(m));
  for (std::size_t r = 0; r < m; ++r) x_[static_cast<Eigen::Index>(r)] = pressure[static_cast<std::size_t>(particle_of_[r])];
  result.assembly_seconds = watch.seconds();
  watch.restart();

  if (m > 0) {
    using SpMat = Eigen::SparseMatrix<double, Eigen::RowMajor>;
    const bool use_cg = o.solver == PpeSolver::cg || (o.solver == PpeSolver::automatic && result.symmetric);
    result.used_cg = use_cg;
    Preconditioner pre = o.preconditioner;
    // AMG for both solvers (measured: docs/validation.md, "ERP's solve with AMG"); BiCGSTAB's
    // V-cycle is that of the matrix's symmetric part.
    if (pre == Preconditioner::automatic) pre = Preconditioner::amg;
    guess_ = x_;
    const Eigen::VectorXd& guess = guess_;
    // The hierarchy for this step's matrix S (A itself for CG): a full build after amg_reuse_steps
    // or a failure, else the last one's with a new fine smoother (refresh), its fine rows carried
    // over by particle where the unknowns changed (remap). nullptr: S could not be handled (the
    // solve then runs unpreconditioned and is retried below if it fails).
    bool fresh = false;
    auto prepare_amg = [&](const SpMat& S) -> const AmgPreconditioner* {
      Stopwatch setup;
      fresh = amg_stale_ || amg_age_ + 1 >= o.amg_reuse_steps;
      const std::size_t builds_before = amg_.builds();
      bool ok;
      const bool same_unknowns = amg_particles_ == particle_of_;
      if (fresh) {
        ok = amg_.build(S);
      } else if (same_unknowns) {
        ok = amg_.refresh(S);
      } else {
        // Some particles joined or left the free surface: the unknowns that stay keep their rows of
        // the hierarchy. Both lists are in particle order, so one merge finds each one's old row.
        amg_old_row_.resize(m);
        std::size_t k = 0;
        for (std::size_t r = 0; r < m; ++r) {
          while (k < amg_particles_.size() && amg_particles_[k] < particle_of_[r]) ++k;
          amg_old_row_[r] = k < amg_particles_.size() && amg_particles_[k] == particle_of_[r] ? static_cast<int>(k) : -1;
        }
        ok = amg_.remap(S, amg_old_row_);
      }
      amg_stale_ = !ok;
      // refresh and remap build anew when they cannot reuse (one level, a map out of order): that
      // is a fresh hierarchy, whose iterations the next steps are judged against.
      fresh = amg_.builds() != builds_before;
      if (!same_unknowns) amg_particles_ = particle_of_;  // the rows of the hierarchy's fine level
      if (fresh) {
        amg_age_ = 0;
      } else {
        ++amg_age_;
      }
      result.setup_seconds += setup.seconds();
      if (!ok) return nullptr;
      result.amg_levels = amg_.levels();
      return &amg_;
    };
    // A kept hierarchy that needs far more iterations than its build did has drifted from the matrix.
    auto judge_amg = [&](int iterations) {
      if (fresh) amg_build_iterations_ = iterations;
      else if (iterations > kAmgRebuildIterationRatio * std::max(amg_build_iterations_, 1)) amg_stale_ = true;
    };
    auto solve_with = [&](Preconditioner p) {
      x_ = guess;
      if (use_cg && (p == Preconditioner::jacobi || p == Preconditioner::amg)) {
        const AmgPreconditioner* m_inv = p == Preconditioner::amg ? prepare_amg(A_) : nullptr;
        const CgSummary cg = conjugate_gradient(A_, b_, x_, o.ppe_tolerance, o.ppe_max_iterations, m_inv, cg_work_);
        if (p == Preconditioner::amg) judge_amg(cg.iterations);
        result.iterations = cg.iterations;
        result.residual = cg.residual;
        result.converged = cg.converged;
      } else if (!use_cg && p == Preconditioner::amg) {
        {
          Stopwatch setup;
          SpMat transposed = A_.transpose();
          symmetric_part_ = 0.5 * (A_ + transposed);
          result.setup_seconds += setup.seconds();
        }
        const AmgPreconditioner* m_inv = prepare_amg(symmetric_part_);
        if (m_inv == nullptr) {
          result.converged = false;  // retried below with ILU
          return;
        }
        Eigen::BiCGSTAB<SpMat, AmgCycle> s;
        s.preconditioner().use(m_inv);
        run_solver(s, A_, b_, x_, o, result);
        judge_amg(result.iterations);
      } else if (use_cg && p == Preconditioner::incomplete_cholesky) {
        Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> s;
        run_solver(s, A_, b_, x_, o, result);
      } else if (p == Preconditioner::incomplete_lu) {
        Eigen::BiCGSTAB<SpMat, Eigen::IncompleteLUT<double>> s;
        run_solver(s, A_, b_, x_, o, result);
      } else {
        Eigen::BiCGSTAB<SpMat, Eigen::DiagonalPreconditioner<double>> s;
        run_solver(s, A_, b_, x_, o, result);
      }
      result.converged = result.converged && x_.allFinite();
    };
    solve_with(pre);
    // A failed solve (BiCGSTAB can break down) is retried once with the most robust pairing.
    if (!result.converged && !(pre == Preconditioner::incomplete_lu && !use_cg)) {
      const int first_iterations = result.iterations;
      solve_with(use_cg ? Preconditioner::incomplete_cholesky : Preconditioner::incomplete_lu);
      result.iterations += first_iterations;
      result.retried = true;
    }
    if (!x_.allFinite()) x_ = guess;  // never hand NaN to the particles; the run reports the failure
  }
  for (std::size_t i = 0; i < n; ++i) {
    const int r = row_of_[i];
    double p = r < 0 ? 0.0 : x_[r];
    if (o.clamp_negative_pressure && p < 0.0) p = 0.0;
    pressure[i] = p;
  }
  result.solve_seconds = watch.seconds();
  return result;
}

template class PressureSolver<2>;
template class PressureSolver<3>;

}  // namespace slosh::engine
