// Smoothed-aggregation AMG and the parallel preconditioned CG (see amg.hpp for the method and why).
#include "engine/amg.hpp"

#include "core/parallel.hpp"
#include "core/storage.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace slosh::engine {
namespace {

// Row loops and vector operations (residual, restriction, prolongation, CG's updates and sums) over
// fewer rows than this run serially: waking the second thread (passive waiting, about 35 us here)
// costs more than the loop. Lowered to 2,048 with rows_per_block, it made the 3,000-particle
// sloshing tank about 20 % slower (1.54-1.73 against 1.96-2.05 us/particle-step, 2 threads,
// alternating runs) and the 40k benchmark no faster. The smoother's block split has its own bound.
constexpr std::size_t kParallelRows = 4096;
// Aggregates per row above which coarsening has stalled (few strong connections left): another
// level would cost nearly as much as this one and reduce nothing.
constexpr double kStallRatio = 0.9;
// Blocks of the Galerkin product at most: each keeps a fine-column marker of 4 bytes a fine row,
// 32 bytes a particle at 8 (the product is a small part of a build made every amg_reuse_steps
// steps, so more threads would gain little there).
constexpr std::size_t kMaxGalerkinBlocks = 8;

template <class F>
void for_rows(std::size_t n, F&& body) {
  if (n >= kParallelRows) {
    parallel_rows(n, body);
  } else {
    for (std::size_t i = 0; i < n; ++i) body(i);
  }
}

// body(block, begin, end) over `blocks` static blocks; in parallel only when the work is large.
template <class F>
void for_blocks(std::size_t n, std::size_t blocks, F&& body) {
  if (n >= kParallelRows && blocks > 1) {
    parallel_blocks(n, blocks, body);
  } else {
    for (std::size_t b = 0; b < blocks; ++b) {
      const BlockRange r = block_range(n, blocks, b);
      body(b, r.begin, r.end);
    }
  }
}

double row_times(const SparseRows& A, Eigen::Index i, const Eigen::VectorXd& x) {
  const int* col = A.innerIndexPtr();
  const double* val = A.valuePtr();
  double s = 0.0;
  for (int k = A.outerIndexPtr()[i]; k < A.outerIndexPtr()[i + 1]; ++k) s += val[k] * x[col[k]];
  return s;
}

double row_times(const CsrView& A, std::size_t i, const Eigen::VectorXd& x) {
  double s = 0.0;
  for (int k = A.start[i]; k < A.start[i + 1]; ++k) s += A.val[k] * x[A.col[k]];
  return s;
}

double diagonal_of(const SparseRows& A, Eigen::Index i) {
  for (int k = A.outerIndexPtr()[i]; k < A.outerIndexPtr()[i + 1]; ++k)
    if (A.innerIndexPtr()[k] == i) return A.valuePtr()[k];
  return 0.0;
}

// Teams for the solve: the fine level is large enough to split, else one thread.
std::size_t solve_threads(std::size_t rows) {
  return rows >= kParallelRows ? static_cast<std::size_t>(std::max(1, thread_count())) : 1;
}

CsrView view_of(const CsrMatrix& M) { return {M.rows, M.cols, M.start.data(), M.col.data(), M.val.data()}; }

void transpose(const CsrMatrix& M, CsrMatrix& T) {
  T.rows = M.cols;
  T.cols = M.rows;
  T.start.assign(M.cols + 1, 0);
  for (int c : M.col) ++T.start[static_cast<std::size_t>(c) + 1];
  for (std::size_t r = 0; r < M.cols; ++r) T.start[r + 1] += T.start[r];
  resize_for_overwrite(T.col, M.col.size());
  resize_for_overwrite(T.val, M.val.size());
  std::vector<int>& next = T.start;  // fill by advancing each row's start, then shift back
  for (std::size_t i = 0; i < M.rows; ++i)
    for (int k = M.start[i]; k < M.start[i + 1]; ++k) {
      const int at = next[static_cast<std::size_t>(M.col[static_cast<std::size_t>(k)])]++;
      T.col[static_cast<std::size_t>(at)] = static_cast<int>(i);
      T.val[static_cast<std::size_t>(at)] = M.val[static_cast<std::size_t>(k)];
    }
  for (std::size_t r = M.cols; r > 0; --r) T.start[r] = T.start[r - 1];
  T.start[0] = 0;
}

}  // namespace

bool AmgPreconditioner::build(const SparseRows& fine) {
  ++builds_;
  const std::size_t threads = static_cast<std::size_t>(std::max(1, thread_count()));
  used_ = 0;
  // Level views point into other levels' storage: the vector must never reallocate.
  levels_.reserve(static_cast<std::size_t>(std::max(options_.max_levels, 1)));
  auto next_level = [&]() -> Level& {
    if (levels_.size() <= used_) levels_.emplace_back();
    return levels_[used_++];
  };
  {
    Level& L0 = next_level();
    L0.A = {static_cast<std::size_t>(fine.rows()), static_cast<std::size_t>(fine.cols()), fine.outerIndexPtr(),
            fine.innerIndexPtr(), fine.valuePtr()};
  }
  for (;;) {
    Level& L = levels_[used_ - 1];
    const CsrView A = L.A;
    const std::size_t m = A.rows;

    if (!setup_smoother(L, threads)) return false;
    if (m <= static_cast<std::size_t>(options_.coarse_rows) || used_ >= static_cast<std::size_t>(options_.max_levels)) break;
    // A coarse level small enough to solve directly is solved so when its factor is cheap (amg.hpp,
    // AmgOptions::direct_rows): the exact coarse correction takes iterations off every solve.
    if (used_ > 1 && m <= static_cast<std::size_t>(options_.direct_rows) &&
        static_cast<double>(analyse_coarsest(A)) <= options_.direct_fill * static_cast<double>(A.nonzeros())) {
      analysed_level_ = used_ - 1;
      break;
    }

    // Strong connections: |a_ij| >= theta sqrt(m_i m_j), m_i the largest off-diagonal of row i (the
    // MPS stencil is wide: in 3D 30 neighbours share the diagonal, so a test against the diagonal
    // would find none strong). The filtered matrix A_F keeps the strong entries and lumps the weak
    // ones into its diagonal; it smooths the prolongator, so P and the coarse operators stay
    // sparse. lambda: the Gershgorin bound of lambda_max(D_F^-1 A_F).
    row_max_.resize(m);
    for_rows(m, [&](std::size_t i) {
      double top = 0.0;
      for (int k = A.start[i]; k < A.start[i + 1]; ++k)
        if (static_cast<std::size_t>(A.col[k]) != i) top = std::max(top, std::abs(A.val[k]));
      row_max_[i] = top;
    });
    // Row i's strong entries sit at [strong_start_[i], strong_start_[i + 1]) of strong_, each as its
    // position in A (A.col and A.val give its column and value: no copy of either). Counted, then
    // filled, so that strong_ holds the strong entries alone: in 3D about 6 of a row's 33, where
    // room for the whole row was 127 bytes per particle (docs/validation.md, "Peak memory").
    strong_start_.resize(m + 1);
    filtered_diag_.resize(m);
    row_lambda_.resize(m);
    const double theta = options_.strength_threshold;
    auto is_strong = [&](std::size_t i, int k) {
      const std::size_t j = static_cast<std::size_t>(A.col[k]);
      return j != i && std::abs(A.val[k]) >= theta * std::sqrt(row_max_[i] * row_max_[j]);
    };
    auto strong_col = [&](int k) { return static_cast<std::size_t>(A.col[strong_[static_cast<std::size_t>(k)]]); };
    for_rows(m, [&](std::size_t i) {
      double d = diag_[i], off = 0.0;
      int count = 0;
      for (int k = A.start[i]; k < A.start[i + 1]; ++k) {
        if (static_cast<std::size_t>(A.col[k]) == i) continue;
        if (is_strong(i, k)) {
          ++count;
          off += std::abs(A.val[k]);
        } else {
          d += A.val[k];
        }
      }
      if (!(d > 0.0)) d = diag_[i];  // lumping would empty the diagonal: keep the unfiltered one
      filtered_diag_[i] = d;
      row_lambda_[i] = 1.0 + off / d;
      strong_start_[i + 1] = count;
    });
    strong_start_[0] = 0;
    for (std::size_t i = 0; i < m; ++i) strong_start_[i + 1] += strong_start_[i];
    resize_for_overwrite(strong_, static_cast<std::size_t>(strong_start_[m]));
    for_rows(m, [&](std::size_t i) {
      int at = strong_start_[i];
      for (int k = A.start[i]; k < A.start[i + 1]; ++k)
        if (is_strong(i, k)) strong_[static_cast<std::size_t>(at++)] = k;
    });
    double lambda = 0.0;
    for (std::size_t i = 0; i < m; ++i) lambda = std::max(lambda, row_lambda_[i]);

    // Aggregation (Vanek et al., three passes): roots whose strong neighbours are all free take
    // them; the rest join a neighbouring aggregate of the first pass; what remains groups itself.
    aggregate_.assign(m, -1);
    int count = 0;
    for (std::size_t i = 0; i < m; ++i) {
      if (aggregate_[i] >= 0) continue;
      bool free = true;
      for (int k = strong_start_[i]; k < strong_start_[i + 1] && free; ++k) free = aggregate_[strong_col(k)] < 0;
      if (!free) continue;
      aggregate_[i] = count;
      for (int k = strong_start_[i]; k < strong_start_[i + 1]; ++k) aggregate_[strong_col(k)] = count;
      ++count;
    }
    first_pass_ = aggregate_;
    for (std::size_t i = 0; i < m; ++i) {
      if (aggregate_[i] >= 0) continue;
      for (int k = strong_start_[i]; k < strong_start_[i + 1]; ++k) {
        const int a = first_pass_[strong_col(k)];
        if (a >= 0) {
          aggregate_[i] = a;
          break;
        }
      }
    }
    for (std::size_t i = 0; i < m; ++i) {
      if (aggregate_[i] >= 0) continue;
      aggregate_[i] = count;
      for (int k = strong_start_[i]; k < strong_start_[i + 1]; ++k) {
        int& a = aggregate_[strong_col(k)];
        if (a < 0) a = count;
      }
      ++count;
    }
    if (static_cast<double>(count) > kStallRatio * static_cast<double>(m)) break;

    // Smoothed prolongator P = (I - omega D_F^-1 A_F) P_tent, P_tent(i, aggregate(i)) = 1.
    const double omega = options_.prolongator_weight / lambda;
    CsrMatrix& P = L.P;
    P.rows = m;
    P.cols = static_cast<std::size_t>(count);
    P.start.resize(m + 1);
    // Row i of P: the aggregates of i and of its strong neighbours, first-touch order (merged by a
    // linear search: rows are short).
    auto prolongator_row = [&](std::size_t i, int* cols, double* vals) {
      int n = 0;
      auto add = [&](int c, double v) {
        for (int e = 0; e < n; ++e)
          if (cols[e] == c) { vals[e] += v; return; }
        cols[n] = c;
        vals[n] = v;
        ++n;
      };
      add(aggregate_[i], 1.0 - omega);  // (1 - omega d_F / d_F) on the own aggregate
      for (int k = strong_start_[i]; k < strong_start_[i + 1]; ++k)
        add(aggregate_[strong_col(k)], -omega * A.val[strong_[static_cast<std::size_t>(k)]] / filtered_diag_[i]);
      return n;
    };
    // Each row's length first (the distinct aggregates among i's own and its strong neighbours'),
    // then the rows into storage of exactly that size. Writing into room for the bound (1 + the
    // strong count) and compacting had left P's arrays at the bound's capacity: in 3D about 7
    // entries a row held for 4 used (docs/validation.md, "Peak memory").
    for_rows(m, [&](std::size_t i) {
      const int own = aggregate_[i];
      int n = 1;
      for (int k = strong_start_[i]; k < strong_start_[i + 1]; ++k) {
        const int a = aggregate_[strong_col(k)];
        bool seen = a == own;
        for (int e = strong_start_[i]; e < k && !seen; ++e) seen = aggregate_[strong_col(e)] == a;
        n += seen ? 0 : 1;
      }
      P.start[i + 1] = n;
    });
    P.start[0] = 0;
    for (std::size_t i = 0; i < m; ++i) P.start[i + 1] += P.start[i];
    resize_for_overwrite(P.col, static_cast<std::size_t>(P.start[m]));
    resize_for_overwrite(P.val, static_cast<std::size_t>(P.start[m]));
    for_rows(m, [&](std::size_t i) {
      const std::size_t at = static_cast<std::size_t>(P.start[i]);
      [[maybe_unused]] const int n = prolongator_row(i, P.col.data() + at, P.val.data() + at);
      assert(n == P.start[i + 1] - P.start[i]);
    });
    transpose(P, L.R);
    Level& C = next_level();
    galerkin_product(A, view_of(P), view_of(L.R), C.owned, threads, galerkin_);
    C.A = view_of(C.owned);
  }
  if (!factor_coarsest()) return false;
  size_scratch();
  return true;
}

bool AmgPreconditioner::refresh(const SparseRows& fine) {
  // One level is the coarsest: its factorisation is of the old matrix, so factor anew (build).
  if (used_ <= 1 || static_cast<std::size_t>(fine.rows()) != levels_[0].A.rows) return build(fine);
  // The coarse levels stay as built: the V-cycle smooths with the new matrix and corrects with
  // the old coarse operators, still a symmetric positive-definite preconditioner. Recomputing the
  // coarse operators R A P as well cost 4x more setup for the same iterations (2D tank at rest,
  // l0 = 2.5 mm: 13.4 per step either way).
  levels_[0].A = {static_cast<std::size_t>(fine.rows()), static_cast<std::size_t>(fine.cols()), fine.outerIndexPtr(),
                  fine.innerIndexPtr(), fine.valuePtr()};
  if (!setup_smoother(levels_[0], static_cast<std::size_t>(std::max(1, thread_count())))) return false;
  size_scratch();
  return true;
}

bool AmgPreconditioner::remap(const SparseRows& fine, const std::vector<int>& old_row) {
  const std::size_t m = static_cast<std::size_t>(fine.rows());
  if (used_ <= 1 || old_row.size() != m) return build(fine);
  Level& L0 = levels_[0];
  CsrMatrix& P = L0.P;
  const int old_rows = static_cast<int>(P.rows);
  int last = -1;
  for (std::size_t i = 0; i < m; ++i) {
    const int o = old_row[i];
    if (o >= old_rows || (o >= 0 && o <= last)) return build(fine);  // not the contract: start afresh
    if (o >= 0) last = o;
  }
  // Each row's source among the old rows: its own, or for a new unknown its strongest neighbour's
  // that stayed (the first of equal ones, in column order), or none.
  std::vector<int>& source = first_pass_;  // the setup's idle scratch (the next build overwrites it)
  source.resize(m);
  const int* col = fine.innerIndexPtr();
  const double* val = fine.valuePtr();
  for_rows(m, [&](std::size_t i) {
    int from = old_row[i];
    if (from < 0) {
      double strongest = 0.0;
      for (int k = fine.outerIndexPtr()[i]; k < fine.outerIndexPtr()[i + 1]; ++k) {
        const std::size_t j = static_cast<std::size_t>(col[k]);
        if (j != i && old_row[j] >= 0 && std::abs(val[k]) > strongest) {
          strongest = std::abs(val[k]);
          from = old_row[j];
        }
      }
    }
    source[i] = from;
  });
  CsrMatrix& Q = remapped_;
  Q.rows = m;
  Q.cols = P.cols;
  Q.start.resize(m + 1);
  Q.start[0] = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const int o = source[i];
    Q.start[i + 1] = Q.start[i] + (o >= 0 ? P.start[static_cast<std::size_t>(o) + 1] - P.start[static_cast<std::size_t>(o)] : 0);
  }
  resize_for_overwrite(Q.col, static_cast<std::size_t>(Q.start[m]));
  resize_for_overwrite(Q.val, static_cast<std::size_t>(Q.start[m]));
  for_rows(m, [&](std::size_t i) {
    const int o = source[i];
    if (o < 0) return;
    const int from = P.start[static_cast<std::size_t>(o)], length = P.start[static_cast<std::size_t>(o) + 1] - from;
    std::copy_n(P.col.begin() + from, length, Q.col.begin() + Q.start[i]);
    std::copy_n(P.val.begin() + from, length, Q.val.begin() + Q.start[i]);
  });
  std::swap(P, Q);
  transpose(P, L0.R);
  L0.A = {m, static_cast<std::size_t>(fine.cols()), fine.outerIndexPtr(), fine.innerIndexPtr(), fine.valuePtr()};
  if (!setup_smoother(L0, static_cast<std::size_t>(std::max(1, thread_count())))) return false;
  size_scratch();
  return true;
}

// The diagonal, checked positive, and the l1 smoother's blocks and inverse diagonal.
bool AmgPreconditioner::setup_smoother(Level& L, std::size_t threads) {
  const CsrView A = L.A;
  const std::size_t m = A.rows;
  diag_.resize(m);
  for_rows(m, [&](std::size_t i) {
    double d = 0.0;
    for (int k = A.start[i]; k < A.start[i + 1]; ++k)
      if (static_cast<std::size_t>(A.col[k]) == i) d += A.val[k];
    diag_[i] = d;
  });
  for (std::size_t i = 0; i < m; ++i)
    if (!(diag_[i] > 0.0)) return false;
  L.blocks = std::clamp<std::size_t>(m / options_.rows_per_block, 1, std::min(threads, kMaxBlocks));
  L.inv_l1_diag.resize(static_cast<Eigen::Index>(m));
  for_blocks(m, L.blocks, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      double d = diag_[i];
      for (int k = A.start[i]; k < A.start[i + 1]; ++k)
        if (static_cast<std::size_t>(A.col[k]) < begin || static_cast<std::size_t>(A.col[k]) >= end) d += std::abs(A.val[k]);
      L.inv_l1_diag[static_cast<Eigen::Index>(i)] = 1.0 / d;
    }
  });
  return true;
}

// Coarsest level: sparse LDL^T (symmetric, so its rows are its columns).
std::size_t AmgPreconditioner::analyse_coarsest(const CsrView& A) {
  coarse_entries_.clear();
  for (std::size_t i = 0; i < A.rows; ++i)
    for (int k = A.start[i]; k < A.start[i + 1]; ++k) coarse_entries_.emplace_back(static_cast<int>(i), A.col[k], A.val[k]);
  coarse_matrix_.resize(static_cast<Eigen::Index>(A.rows), static_cast<Eigen::Index>(A.rows));
  coarse_matrix_.setFromTriplets(coarse_entries_.begin(), coarse_entries_.end());
  coarse_.analyzePattern(coarse_matrix_);
  return coarse_.factor_entries();
}

bool AmgPreconditioner::factor_coarsest() {
  const CsrView& last = levels_[used_ - 1].A;
  // A level that ended coarsening for its cheap factor is analysed already; one below coarse_rows,
  // at max_levels or where coarsening stalled is not (or was analysed and refused, then stalled:
  // analysed again, a rare repeat).
  if (analysed_level_ != used_ - 1) analyse_coarsest(last);
  analysed_level_ = kNone;
  coarse_.factorize(coarse_matrix_);
  return coarse_.info() == Eigen::Success;
}

// C = R A P without A P (amg.hpp), as (R A) P one coarse row at a time: row I of R A combines the
// rows of A of aggregate I's fine rows (R's row I), and row I of C is that row times P. Why: A P
// was the largest buffer of a build, about 20 entries a fine row in 3D (246 bytes per particle at
// the peak, docs/validation.md), and forming it a row at a time instead meant forming each row
// again for every coarse row that reaches it (the setup took 70 % longer). (R A)_I is formed once,
// into a buffer of one row; each block keeps a marker of the fine columns (4 bytes a fine row),
// which is why the blocks are capped (kMaxGalerkinBlocks). Two passes over the blocks: count each
// row's columns, then fill.
void galerkin_product(const CsrView& A, const CsrView& P, const CsrView& R, CsrMatrix& C, std::size_t blocks,
                      std::vector<GalerkinScratch>& scratch) {
  assert(A.rows == A.cols && P.rows == A.cols && R.rows == P.cols && R.cols == P.rows);
  const std::size_t coarse = P.cols, fine = A.rows;
  C.rows = coarse;
  C.cols = coarse;
  C.start.resize(coarse + 1);
  blocks = std::clamp<std::size_t>(blocks, 1, kMaxGalerkinBlocks);
  scratch.resize(blocks);
  auto each_row = [&](std::size_t block, std::size_t begin, std::size_t end, bool fill) {
    GalerkinScratch& s = scratch[block];
    s.fine_at.resize(fine, -1);  // -1 between rows: each row's entries are cleared after it
    s.coarse_at.assign(coarse, -1);
    for (std::size_t I = begin; I < end; ++I) {
      const int row = static_cast<int>(I);
      // (R A)_I into ra_col / ra_val, first-touch order (values only when filling).
      std::size_t rn = 0;
      for (int e = R.start[I]; e < R.start[I + 1]; ++e) {
        const double r = R.val[e];
        const std::size_t i = static_cast<std::size_t>(R.col[e]);
        for (int k = A.start[i]; k < A.start[i + 1]; ++k) {
          const int j = A.col[k];
          int& at = s.fine_at[static_cast<std::size_t>(j)];
          if (at < 0) {
            at = static_cast<int>(rn);
            if (rn == s.ra_col.size()) { s.ra_col.push_back(j); s.ra_val.push_back(0.0); }
            else s.ra_col[rn] = j;
            if (fill) s.ra_val[rn] = r * A.val[k];
            ++rn;
          } else if (fill) {
            s.ra_val[static_cast<std::size_t>(at)] += r * A.val[k];
          }
        }
      }
      for (std::size_t q = 0; q < rn; ++q) s.fine_at[static_cast<std::size_t>(s.ra_col[q])] = -1;
      // C's row I = (R A)_I P.
      int n = 0;
      const std::size_t base = fill ? static_cast<std::size_t>(C.start[I]) : 0;
      for (std::size_t q = 0; q < rn; ++q) {
        const std::size_t j = static_cast<std::size_t>(s.ra_col[q]);
        const double v = s.ra_val[q];
        for (int l = P.start[j]; l < P.start[j + 1]; ++l) {
          const int c = P.col[l];
          int& at = s.coarse_at[static_cast<std::size_t>(c)];
          if (!fill) {
            if (at != row) { at = row; ++n; }
            continue;
          }
          if (at < static_cast<int>(base)) {
            at = static_cast<int>(base) + n;
            C.col[base + static_cast<std::size_t>(n)] = c;
            C.val[base + static_cast<std::size_t>(n)] = v * P.val[l];
            ++n;
          } else {
            C.val[static_cast<std::size_t>(at)] += v * P.val[l];
          }
        }
      }
      if (!fill) C.start[I + 1] = n;
    }
  };
  for_blocks(coarse, blocks, [&](std::size_t b, std::size_t begin, std::size_t end) { each_row(b, begin, end, false); });
  C.start[0] = 0;
  for (std::size_t I = 0; I < coarse; ++I) C.start[I + 1] += C.start[I];
  resize_for_overwrite(C.col, static_cast<std::size_t>(C.start[coarse]));
  resize_for_overwrite(C.val, static_cast<std::size_t>(C.start[coarse]));
  for_blocks(coarse, blocks, [&](std::size_t b, std::size_t begin, std::size_t end) { each_row(b, begin, end, true); });
}

double AmgPreconditioner::operator_complexity() const {
  if (used_ == 0) return 0.0;
  double total = 0.0;
  for (std::size_t l = 0; l < used_; ++l) total += static_cast<double>(levels_[l].A.nonzeros());
  return total / static_cast<double>(levels_[0].A.nonzeros());
}

// One l1 hybrid Gauss-Seidel sweep. Columns in another block read `old`, the values before the
// sweep, so blocks never race. from_zero: x starts at zero (the first sweep of a level), so the other
// blocks' columns contribute nothing and nothing needs copying. Otherwise the caller has set L.old
// (when blocks > 1): the prolongation writes it beside x, in the same pass. rz: each block adds up
// b_i x_i over its rows after its sweep (the r.z that CG needs next), summed in block order.
double AmgPreconditioner::smooth(const Level& L, const Eigen::VectorXd& b, Eigen::VectorXd& x, Sweep sweep, bool rz,
                                 Team& team) const {
  const CsrView& A = L.A;
  const bool forward = sweep != Sweep::backward;
  const bool from_zero = sweep == Sweep::forward_from_zero;
  const double* old = L.blocks > 1 ? L.old.data() : x.data();
  auto sweep_block = [&](std::size_t, std::size_t begin, std::size_t end) {
    if (from_zero)
      for (std::size_t i = begin; i < end; ++i) x[static_cast<Eigen::Index>(i)] = 0.0;
    auto relax = [&](std::size_t i) {
      double s = b[static_cast<Eigen::Index>(i)];
      for (int k = A.start[i]; k < A.start[i + 1]; ++k) {
        const std::size_t j = static_cast<std::size_t>(A.col[k]);
        if (j >= begin && j < end) {
          s -= A.val[k] * x[static_cast<Eigen::Index>(j)];
        } else if (!from_zero) {
          s -= A.val[k] * old[j];
        }
      }
      x[static_cast<Eigen::Index>(i)] += s * L.inv_l1_diag[static_cast<Eigen::Index>(i)];
    };
    if (forward) {
      for (std::size_t i = begin; i < end; ++i) relax(i);
    } else {
      for (std::size_t i = end; i-- > begin;) relax(i);
    }
    double sum = 0.0;
    if (rz)
      for (std::size_t i = begin; i < end; ++i) sum += b[static_cast<Eigen::Index>(i)] * x[static_cast<Eigen::Index>(i)];
    return sum;
  };
  if (rz) return team.sum(A.rows, L.blocks, kParallelRows, sweep_block);
  team.blocks(A.rows, L.blocks, kParallelRows, sweep_block);
  return 0.0;
}

// A level whose loops all run on one thread (below kParallelRows, one smoothing block) has only
// smaller levels below it: the lead runs the rest of the cycle alone and the team meets once, after.
double AmgPreconditioner::cycle(std::size_t level, const Eigen::VectorXd& b, Eigen::VectorXd& x, bool rz,
                                Team& team) const {
  const Level& L = levels_[level];
  const std::size_t m = L.A.rows;
  if (team.size() > 1 && m < kParallelRows && L.blocks == 1) {
    return team.broadcast([&] {
      std::array<std::array<double, kMaxBlocks>, 2> partials;
      Team alone(0, 1, &partials);
      return cycle(level, b, x, rz, alone);
    });
  }
  if (level + 1 == used_) {
    // The coarsest level is small: one serial solve and sum.
    return team.broadcast([&] {
      x = coarse_.solve(b);
      return rz ? b.dot(x) : 0.0;
    });
  }
  const bool blocked = L.blocks > 1;  // sweeps read other blocks' values from L.old
  auto keep_old = [&] { team.rows(m, kParallelRows, [&](std::size_t i) { L.old[static_cast<Eigen::Index>(i)] = x[static_cast<Eigen::Index>(i)]; }); };
  for (int s = 0; s < options_.sweeps; ++s) {
    if (s > 0 && blocked) keep_old();
    smooth(L, b, x, s == 0 ? Sweep::forward_from_zero : Sweep::forward, false, team);
  }
  team.rows(m, kParallelRows, [&](std::size_t i) { L.r[static_cast<Eigen::Index>(i)] = b[static_cast<Eigen::Index>(i)] - row_times(L.A, i, x); });
  const Level& C = levels_[level + 1];
  const CsrView R = view_of(L.R), P = view_of(L.P);
  team.rows(C.A.rows, kParallelRows, [&](std::size_t i) { C.b[static_cast<Eigen::Index>(i)] = row_times(R, i, L.r); });
  cycle(level + 1, C.b, C.x, false, team);
  // The correction, and the values the first backward sweep reads across blocks, in one pass.
  team.rows(m, kParallelRows, [&](std::size_t i) {
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    x[k] += row_times(P, i, C.x);
    if (blocked) L.old[k] = x[k];
  });
  double result = 0.0;
  for (int s = 0; s < options_.sweeps; ++s) {
    if (s > 0 && blocked) keep_old();
    const bool last = s + 1 == options_.sweeps;
    result = smooth(L, b, x, Sweep::backward, last && rz, team);
  }
  return result;
}

void AmgPreconditioner::size_scratch() {
  for (std::size_t l = 0; l < used_; ++l) {
    Level& L = levels_[l];
    const Eigen::Index m = static_cast<Eigen::Index>(L.A.rows);
    L.r.resize(m);
    L.old.resize(L.blocks > 1 ? m : 0);
    if (l > 0) {
      L.x.resize(m);
      L.b.resize(m);
    }
  }
}


double AmgPreconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  z.resize(r.size());
  double rz = 0.0;
  with_team(solve_threads(static_cast<std::size_t>(r.size())), [&](Team& team) {
    const double v = apply(r, z, team);
    if (team.lead()) rz = v;
  });
  return rz;
}

double AmgPreconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z, Team& team) const {
  assert(z.size() == r.size());
  return cycle(0, r, z, true, team);
}

// The whole solve is one team (core/parallel.hpp, Team): each loop below ends in a barrier, and
// the scalars (alpha, beta, the norms) are computed by every thread from the same partial sums.
CgSummary conjugate_gradient(const SparseRows& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, double tolerance,
                             int max_iterations, const AmgPreconditioner* preconditioner, CgWorkspace& w) {
  CgSummary summary;
  const std::size_t n = static_cast<std::size_t>(b.size());
  // Reductions sum one block per thread (at most kMaxBlocks, the team's partial arrays), in block
  // order: the same thread count gives the same bits.
  const std::size_t blocks = std::min(static_cast<std::size_t>(std::max(1, thread_count())), kMaxBlocks);
  w.r.resize(b.size());
  w.z.resize(b.size());
  w.p.resize(b.size());
  w.q.resize(b.size());
  if (x.size() != b.size()) x.setZero(b.size());  // no usable guess: start from zero
  if (preconditioner == nullptr) {
    w.inv_diag.resize(b.size());
    for_rows(n, [&](std::size_t i) {
      const double d = diagonal_of(A, static_cast<Eigen::Index>(i));
      w.inv_diag[static_cast<Eigen::Index>(i)] = d != 0.0 ? 1.0 / d : 1.0;
    });
  }
  with_team(solve_threads(n), [&](Team& team) {
    auto blocked_sum = [&](auto&& term) {
      return team.sum(n, blocks, kParallelRows, [&](std::size_t, std::size_t begin, std::size_t end) {
        double s = 0.0;
        for (std::size_t i = begin; i < end; ++i) s += term(static_cast<Eigen::Index>(i));
        return s;
      });
    };
    // z = M^-1 r; returns r.z (the V-cycle sums it in its last sweep, saving a pass over both).
    auto precondition = [&]() -> double {
      if (preconditioner) return preconditioner->apply(w.r, w.z, team);
      return blocked_sum([&](Eigen::Index i) {
        w.z[i] = w.r[i] * w.inv_diag[i];
        return w.r[i] * w.z[i];
      });
    };
    CgSummary local;
    const double b_norm2 = blocked_sum([&](Eigen::Index i) { return b[i] * b[i]; });
    if (b_norm2 == 0.0) {
      team.rows(n, kParallelRows, [&](std::size_t i) { x[static_cast<Eigen::Index>(i)] = 0.0; });
      local.converged = true;
      if (team.lead()) summary = local;
      return;
    }
    const double threshold2 = tolerance * tolerance * b_norm2;
    double r_norm2 = blocked_sum([&](Eigen::Index i) {
      w.r[i] = b[i] - row_times(A, i, x);
      return w.r[i] * w.r[i];
    });
    if (!(r_norm2 <= threshold2)) {  // a NaN residual iterates (and breaks down), it never passes
      double rz = precondition();
      team.rows(n, kParallelRows, [&](std::size_t i) { w.p[static_cast<Eigen::Index>(i)] = w.z[static_cast<Eigen::Index>(i)]; });
      for (int it = 1; it <= max_iterations; ++it) {
        const double pq = blocked_sum([&](Eigen::Index i) {
          w.q[i] = row_times(A, i, w.p);
          return w.p[i] * w.q[i];
        });
        if (!(pq > 0.0)) break;  // not positive definite along p: a breakdown the caller reports
        const double alpha = rz / pq;
        r_norm2 = blocked_sum([&](Eigen::Index i) {
          x[i] += alpha * w.p[i];
          w.r[i] -= alpha * w.q[i];
          return w.r[i] * w.r[i];
        });
        local.iterations = it;
        if (r_norm2 <= threshold2) {
          local.converged = true;
          break;
        }
        const double rz_new = precondition();
        const double beta = rz_new / rz;
        rz = rz_new;
        team.rows(n, kParallelRows, [&](std::size_t i) {
          const Eigen::Index k = static_cast<Eigen::Index>(i);
          w.p[k] = w.z[k] + beta * w.p[k];
        });
      }
    } else {
      local.converged = true;
    }
    local.residual = std::sqrt(r_norm2 / b_norm2);
    if (team.lead()) summary = local;
  });
  return summary;
}

}  // namespace slosh::engine
