#pragma once
// One enhanced PNU-MPS time step (section 2.5 of the paper) over the model, the state and a
// workspace that grows only when the particle count grows:
//   1. dt from the Courant condition (eq. 18), bounded by dt_max and the viscous limit;
//   2. cell list and neighbour list at r^n (one list for every operator in the step);
//   3. explicit stage (eq. 11): u* = u^n + dt (nu lap u + g), r* = r^n + dt u*;
//   4. collision model at r* (eq. 21);
//   5. walls at r*: contacts, virtual points (G-StoP or another registered model);
//   6. n*, free surface (eq. 19-20), divergence (eq. 13 or 24-25), PPE (eq. 12);
//   7. correction (eq. 14-17) with the artificial viscosity (eq. 22-23);
//   8. penetration guard and state check (NaN, particles outside the domain).
#include "engine/neighbours.hpp"
#include "engine/particles.hpp"
#include "engine/ppe.hpp"
#include "engine/walls.hpp"

#include <memory>
#include <string>

namespace slosh::engine {

struct PhaseTimes {  // s, accumulated over the run
  double neighbours = 0, wall_queries = 0, wall_terms = 0, explicit_terms = 0, collision = 0;
  double reorder = 0;
  double operators = 0, ppe_assembly = 0, ppe_setup = 0, ppe_solve = 0, correction = 0, guard = 0, checks = 0;
  double total() const {
    return reorder + neighbours + wall_queries + wall_terms + explicit_terms + collision + operators + ppe_assembly + ppe_setup + ppe_solve +
           correction + guard + checks;
  }
};

// What set a step: the Courant condition (the fluid's, or a moving wall's travel, kWallStepReach),
// Model::dt_max, the viscous bound, or the caller's limit
// (the runner's output intervals: a step no longer than the probe and frame intervals, so each
// interval has its sample).
enum class DtBound { courant, maximum, viscous, output };

// A Courant step below this fraction of Model::dt_gravity_wave (C l0 / sqrt(2 g H)) means the
// fastest particle moves 10^4 times faster than a tank's gravity wave: no flow a tank holds, but a
// blown-up state (a tank filled to its lid, fluid seeded inside a solid). Such a run would crawl on
// with ever smaller steps and never reach its end time; it is stopped instead (the runner exits 3
// with its output readable up to there). Measured against the gravity-wave step, not dt_max,
// which a scene may set as it likes; and on the Courant step alone (a viscous step is set by the
// fluid's viscosity, not by a blow-up).
inline constexpr double kCollapsedDtRatio = 1e-4;
// The most a moving wall's point may travel in one step, in spacings (a Courant condition on the
// wall). The fluid's Courant bound holds each particle to C l0 a step, but a wall that starts or
// jumps faster than the fluid moves (a motion with no ramp) is not in it: a 0.2 m tank jumping to
// 20 m/s moved 2.9 l0 in its first step at the gravity-wave step, and a particle left the domain
// 30 ms later. Half a spacing is a choice: the particles next to the wall see it move by less than
// their spacing in a step, and a wall moving with its fluid (C l0 = 0.2 l0 a step) is well within
// it. That it leaves tanks starting with their fluid alone is measured, not argued (the box's
// corners above the water of a rolling tank move faster than any particle): the accelerating tank,
// the roll and the wine glass give byte-identical probes with and without it. The step is scaled
// once by reach / travel: exact for a translation, up to 3.5 % over for a wall turning 52 degrees
// in the step; a wall whose position itself jumps (no step is short enough) is refused at load
// (engine/motion.cpp, a late-starting sinusoid without a ramp).
inline constexpr double kWallStepReach = 0.5;

struct StepReport {
  double dt = 0;
  DtBound bound = DtBound::maximum;
  PpeResult ppe;
  std::size_t surface_particles = 0;
  std::size_t gradient_fallbacks = 0;
  std::size_t collisions = 0;
  GuardStats guard;
  std::size_t lost = 0;       // particles that left the domain this step
  std::size_t nonfinite = 0;  // particles whose state became NaN or infinite this step
  std::string problem;        // first bad particle, when lost > 0; or why the time step collapsed
  bool collapsed = false;     // the Courant step fell below kCollapsedDtRatio of dt_gravity_wave: the step was not taken
  bool list_rebuilt = false;  // the Verlet bound forced a second neighbour build in the step
};

template <int D>
class Simulation {
 public:
  // swept: the box that moving walls sweep over the run (the domain covers it); null for walls at rest.
  Simulation(Model<D> model, WallSet<D> walls, ParticleSet<D> particles, const geometry::Aabb* swept = nullptr);

  // Advances by one step of at most dt_limit (s; the runner passes its output intervals). The
  // runner does not shorten the last step to land on the end time: the number-density source
  // scales as 1/dt^2, so a short step spikes P.
  StepReport step(double dt_limit);

  double time() const { return time_; }
  std::size_t steps() const { return steps_; }
  const Model<D>& model() const { return model_; }
  const WallSet<D>& walls() const { return walls_; }
  const ParticleSet<D>& particles() const { return particles_; }
  ParticleSet<D>& particles() { return particles_; }
  const PhaseTimes& phase_times() const { return times_; }
  // Forgets the phase times so far (the constructor's wall queries and initial surface): the
  // runner's phases then cover its stepping loop alone, which its wall time measures.
  void clear_phase_times() { times_ = PhaseTimes{}; }
  const WallQueryStats& wall_query_totals() const { return query_totals_; }
  const WallContacts<D>& contacts() const { return contacts_; }

 private:
  void query_walls(const std::vector<Vec<D>>& positions);
  void build_neighbours();
  void reorder();  // sorts the particles along a Morton curve of list-radius cells
  void check_state(StepReport& report) const;

  Model<D> model_;
  WallSet<D> walls_;
  ParticleSet<D> particles_;
  std::unique_ptr<WallModel<D>> wall_model_;
  PressureSolver<D> ppe_;
  double time_ = 0.0;
  std::size_t steps_ = 0;
  PhaseTimes times_;
  WallQueryStats query_totals_;
  Vec<D> domain_lo_, domain_hi_;

  // Workspace (STYLE.md, point 1).
  CellGrid<D> grid_;
  NeighbourList list_;
  WallContacts<D> contacts_;
  VirtualPoints<D> virtual_;
  std::vector<Vec<D>> old_position_, mid_position_, vec_a_, vec_b_, L_;
  std::vector<Mat<D>> C_;
  std::vector<double> divergence_;
  std::vector<int> count_;
  std::vector<std::uint64_t> sort_key_;
  std::vector<std::uint32_t> order_, scratch_u32_;
  std::vector<std::uint8_t> scratch_u8_;
};

}  // namespace slosh::engine
