#pragma once
// Pressure Poisson equation, eq. 12 with the sign of NOTES.md:
//   <lap P>_i = (1 - gamma) (rho/dt) div u*_i - gamma (rho/dt^2) (n*_i - n0)/n0,
// with P = 0 on free-surface particles (Dirichlet) and the wall's virtual points entering through
// their pressures P_k = P_source + offset (Neumann for G-StoP: a known value, moved to the right).
// The matrix is assembled as A = -lap (positive definite for the standard Laplacian), in
// compressed rows reused from step to step, and solved with CG (symmetric) or Eigen's BiCGSTAB,
// both preconditioned by AMG by default and warm-started from the previous pressure.
#include "engine/amg.hpp"
#include "engine/model.hpp"
#include "engine/neighbours.hpp"
#include "engine/walls.hpp"

#include <Eigen/SparseCore>

#include <cstdint>
#include <vector>

namespace slosh::engine {

struct PpeResult {
  std::size_t unknowns = 0;
  int iterations = 0;
  double residual = 0.0;  // relative residual |Ax - b| / |b| reported by the solver
  bool converged = true;
  bool symmetric = true;  // CG was eligible (standard Laplacian, self-sourced wall points)
  bool used_cg = false;
  bool retried = false;  // the first solve failed and was repeated with an incomplete factorisation
  int amg_levels = 0;    // multigrid levels, when AMG preconditioned the solve
  double setup_seconds = 0.0;  // preconditioner setup (AMG hierarchy), part of solve_seconds
  double assembly_seconds = 0.0;
  double solve_seconds = 0.0;
};

template <int D>
class PressureSolver {
 public:
  // pressure: in, the initial guess (previous step); out, P^{n+1} (surface particles 0).
  PpeResult solve(const Model<D>& model, double dt, const std::vector<Vec<D>>& pos, const NeighbourList& list,
                  const VirtualPoints<D>& walls, const std::vector<std::uint8_t>& is_surface,
                  const std::vector<double>& number_density, const std::vector<double>& divergence,
                  const std::vector<Vec<D>>* L, const std::vector<Mat<D>>* C, std::vector<double>& pressure);

  // The particles were permuted (Simulation::reorder): the next solve builds its AMG hierarchy
  // anew, as memory indices no longer name the same particles.
  void forget_preconditioner() { amg_stale_ = true; }

  // The last assembled system, for tests.
  const Eigen::SparseMatrix<double, Eigen::RowMajor>& matrix() const { return A_; }
  const Eigen::VectorXd& rhs() const { return b_; }
  // The particle of each row of matrix() (the unknowns, in particle order).
  const std::vector<int>& unknown_particles() const { return particle_of_; }

 private:
  Eigen::SparseMatrix<double, Eigen::RowMajor> A_;
  Eigen::SparseMatrix<double, Eigen::RowMajor> symmetric_part_;  // (A + A^T) / 2, BiCGSTAB's AMG is built on it
  Eigen::VectorXd b_, x_, guess_;  // guess_: x_ at entry, kept for a retry (a member: no allocation a step)
  std::vector<int> row_of_;  // particle -> row, -1 on the free surface
  std::vector<int> particle_of_;
  std::vector<int> lengths_;  // row offsets of the compressed matrix, kept between steps
  AmgPreconditioner amg_;
  // The unknowns (particle of each row) of the AMG hierarchy's fine level, the steps since its last
  // full build, and that build's CG iterations. A step whose unknowns differ maps the rows that
  // stay onto the hierarchy's (amg_old_row_: row -> the hierarchy's row, or -1).
  std::vector<int> amg_particles_;
  std::vector<int> amg_old_row_;
  int amg_age_ = 0;
  int amg_build_iterations_ = 0;
  bool amg_stale_ = true;
  CgWorkspace cg_work_;
};

}  // namespace slosh::engine
