#pragma once
// Options structs (STYLE.md, point 4): every tunable with its unit and the paper's default.
// The scene parser fills these; the engine never sees TOML. validate() names the offending field.
#include <Eigen/Core>

#include <string>
#include <vector>

namespace slosh::engine {

enum class Divergence { lattice, gradient };    // eq. 24-25 or eq. 13
// The pressure the pressure gradient's differences are taken from: P_i (eq. 4, the paper) or the
// smallest P among i and its fluid neighbours (Koshizuka & Oka 1996).
enum class GradientReference { particle, neighbour_minimum };
enum class Laplacian { standard, refined };     // eq. 8 without or with the L_i correction
enum class PpeSolver { automatic, cg, bicgstab };
enum class Preconditioner { automatic, jacobi, incomplete_cholesky, incomplete_lu, amg };
enum class Packing { lattice, close_packed, automatic };
enum class InitialPressure { hydrostatic, zero };

// s, the shortest time step a scene may ask for (simulation.dt_max, and the output intervals, which
// cap the step): a million steps a simulated second. The number-density source of the
// pressure equation scales as 1/dt^2, and a user's dt cap a thousand times below the gravity-wave
// bound turned a tank at rest into a blown-up state; a floating-point interval near zero never let
// the output clock advance (an endless loop).
inline constexpr double kShortestStep = 1e-6;

struct FluidOptions {
  double density = 1000.0;              // kg/m^3
  double kinematic_viscosity = 1.0e-6;  // m^2/s
};

struct ModelOptions {
  // Resolution and time step.
  double l0 = 0.01;           // m, initial particle spacing
  double re_ratio = 2.1;      // re / l0 (paper: 2.1)
  double neighbour_skin = 0.5;  // extra neighbour-list radius, in l0; the list is exact while no particle moves skin/2
  double courant = 0.2;       // C in eq. 18
  // The packing whose number density n0, neighbour count N0 and lambda are the reference (eq. 5, 9,
  // 20). "lattice": the simple-cubic seeding lattice (the paper). "close_packed": the hexagonal (2D)
  // or face-centred cubic (3D) packing with the same volume l0^d per particle. A square lattice of
  // MPS particles is unstable: it rearranges towards the close packing within about two seconds, and
  // held at the square lattice's n0 that packing occupies 1.0 % less area (2D, re = 2.1 l0), so a
  // resting column loses 1 % of its height and its pressure gradient steepens by 3 % (measured, 2D
  // tank, l0 = 0.005 m). With the close-packed reference the settled column keeps its volume
  // (docs/decisions.md, "Reference packing"). In 3D the close-packed reference made the resting
  // tank's pressure swing by +-40 % (l0 = 0.02 m: 359 of 401 probe samples beyond 3 %, against 117
  // with the lattice), so "automatic" (the default) is close_packed in 2D and lattice in 3D.
  Packing reference_packing = Packing::automatic;
  // The lattice the fluid is seeded on. "lattice" (simple cubic) fills a box tank exactly; the
  // close packing starts at the reference density but leaves gaps of up to one spacing along walls
  // that its rows do not fit (1.5 % of the particles missing in the 2D tank at l0 = 0.01 m).
  Packing seed_packing = Packing::lattice;
  // s: the PPE's number-density source moves its target from the seed's n0 to the reference's over
  // this time (a smoothstep), starting at t = 0. The square seed is 1.3 % denser than the 2D
  // close-packed reference; held at the reference from the first step, the density term (rho/dt^2)
  // squeezed it in one step: the 90-degree tank's floor read 6.7 rho g h after step 1, the
  // 30-degree tank's 15.7 rho g h (l0 = 0.01 m). 0 (the default, as every validated figure was
  // measured): the reference from the first step. A ramp removes the spike, but the seed still has
  // to expand by 1.3 % and the tank rings as it does unless the ramp is slow (2 s: docs/validation.md,
  // "The stamp's fade and what is left of the jitter").
  double reference_ramp_time = 0.0;
  // Steps between sorts of the particles along a Morton (Z-order) curve of neighbour cells, so
  // that neighbours sit close in memory; 0 never sorts. Physical results do not depend on it
  // (tested to round-off); the order of sums does.
  int reorder_interval = 20;
  // Wall-query reuse, in l0: a near-wall particle that has moved less than this relative to its
  // wall since its last closest-point query keeps the primitives that query found and recomputes
  // its contacts on them alone (walls.hpp, update_contacts); 0 queries every time.
  double wall_reuse_distance = 0.1;
  double dt_max = 0.0;        // s, upper bound of dt; 0 = C l0 / sqrt(2 g H) with H the initial fluid height
  double viscous_dt_ratio = 0.125;  // dt <= ratio l0^2 / nu (explicit diffusion limit)

  // Physics terms; a term switched off costs nothing.
  bool viscosity = true;
  bool collision = true;
  bool artificial_viscosity = true;

  // Pressure Poisson equation (eq. 12).
  double gamma = 0.01;  // blending of the number-density source, 0.01 < gamma < 0.05 (Lee et al. 2011)
  Divergence divergence = Divergence::lattice;
  // The pressure gradient (eq. 4) sums (P_j - P_ref) r_ij w_ij / r_ij^2 with C_i. "particle": P_ref =
  // P_i (the paper). "neighbour_minimum" (the default): P_ref = min(P_i, P_j over the fluid
  // neighbours), the original MPS choice (Koshizuka & Oka 1996). Every pair then repels, the more
  // the closer (w/r grows as r falls); with P_i nothing parts a pair at one pressure (P_j - P_i = 0)
  // and the kernel's slope is zero at r = 0, so particles paired up at the collision distance and
  // the collision model kicked several hundred of them every step: white noise in every pressure
  // (the 30-degree tank's bottom probe 0.81 % rms from step to step, l0 = 0.01 m; 0.38 % with the
  // minimum). The added term (P_i - P_ref) C_i sum r_ij w_ij / r_ij^2 vanishes on a complete,
  // symmetric neighbourhood, so a linear field's gradient stays exact there (docs/decisions.md,
  // "Pairing and the gradient's reference pressure").
  GradientReference gradient_reference = GradientReference::neighbour_minimum;
  Laplacian ppe_laplacian = Laplacian::standard;
  Laplacian viscous_laplacian = Laplacian::standard;
  PpeSolver solver = PpeSolver::automatic;
  // automatic: smoothed-aggregation AMG for both solvers (CG, 2D tank, 38,400 unknowns: 11
  // iterations per step against Jacobi's 554, PPE 4.8x faster, engine/amg.hpp; BiCGSTAB on the
  // V-cycle of the matrix's symmetric part: docs/validation.md, "ERP's solve with AMG"). A failed
  // solve is retried with incomplete Cholesky (CG) or incomplete LU (BiCGSTAB; with Jacobi it broke
  // down on the ERP matrix of the 2D tank at l0 = 0.01 m: 800 iterations, then NaN).
  Preconditioner preconditioner = Preconditioner::automatic;
  // Steps an AMG hierarchy is kept (until the particles' memory order changes): the steps between
  // set up only the fine level's smoother for the new matrix (AmgPreconditioner::refresh), and where
  // particles joined or left the free surface also carry the fine rows over by particle
  // (AmgPreconditioner::remap). 1 rebuilds every step. A kept hierarchy that needs more than
  // kAmgRebuildIterationRatio times the iterations of its full build is rebuilt at the next step
  // (ppe.cpp).
  int amg_reuse_steps = 10;
  double ppe_tolerance = 1e-8;   // relative residual |Ax - b| / |b|
  int ppe_max_iterations = 2000;
  bool clamp_negative_pressure = true;  // P < 0 set to 0 after the solve (PNU-MPS practice, avoids tensile instability)

  // Free surface (eq. 19-20): surface when n_i < beta1 n0 and N_i < beta2 N0, and the neighbours
  // sit on one side: |sum r_ij w_ij| >= surface_asymmetry times its value on a flat lattice
  // surface (Khayyer, Gotoh & Shao 2009). The last test keeps a sparse patch inside the fluid, whose
  // neighbours surround it, off the free surface (0 disables it).
  double beta1 = 0.97;
  double beta2 = 0.85;
  double surface_asymmetry = 0.2;
  double sparse_surface = 0.8;  // n_i < sparse_surface n0 is surface whatever its asymmetry (spray, droplets)

  // Collision model (eq. 21).
  double collision_distance = 0.85;  // in l0
  double collision_b = 0.1;          // restitution-like reconstruction parameter b

  // Artificial viscosity (eq. 22-23).
  double av_alpha = 0.01;
  double av_sound_speed = 0.0;  // m/s; 0 = 10 sqrt(g H)

  // Corrected gradient (eq. 4-7): fall back to the plain MPS gradient when the smallest eigenvalue of
  // the moment matrix is below this fraction of its full-support value n0/d.
  double gradient_fallback_ratio = 0.2;

  // Walls.
  std::string wall_model = "gstop";  // registry name
  std::string stamp = "layered";     // G-StoP stamp: "layered" (lattice continued behind the wall) or "paper" (eq. 32)
  double wall_guard_distance = 0.1;  // in l0: no particle comes closer to a wall than this
};

// Throws InputError naming the field and the constraint it breaks.
void validate(const ModelOptions& m, const FluidOptions& f);

}  // namespace slosh::engine
