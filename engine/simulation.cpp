#include "engine/simulation.hpp"

#include "core/error.hpp"
#include "core/storage.hpp"
#include "core/timer.hpp"
#include "engine/operators.hpp"

#include <algorithm>
#include <cmath>

namespace slosh::engine {
namespace {
// The domain is the walls' bounding box widened by this many re on every side: a particle beyond
// it has left the tank (open tanks included: splashes above the rim stay within).
constexpr double kDomainMarginRe = 4.0;
// The most cells the neighbour search's grid may have: 2^27, 1 GB of cell offsets and the sort's
// fill (4 bytes each a cell), far beyond any tank this project models (the wine glass's grid has
// under a million) and within an int.
constexpr double kMostGridCells = 134217728.0;
}  // namespace

template <int D>
Simulation<D>::Simulation(Model<D> model, WallSet<D> walls, ParticleSet<D> particles, const geometry::Aabb* swept)
    : model_(std::move(model)), walls_(std::move(walls)), particles_(std::move(particles)),
      wall_model_(make_wall_model<D>(model_.options.wall_model)) {
  geometry::Aabb box = walls_.bounds();
  if (swept) { box.extend(swept->min); box.extend(swept->max); }
  const double margin = kDomainMarginRe * model_.re;
  Vec<D> lo = from3<D>(box.min), hi = from3<D>(box.max);
  for (const Vec<D>& p : particles_.position) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  domain_lo_ = lo - Vec<D>::Constant(margin);
  domain_hi_ = hi + Vec<D>::Constant(margin);
  {
    // The cell grid spans the domain; its cell count is an int, and its offsets take 4 bytes a cell.
    const Vec<D> per_axis = CellGrid<D>::cells_per_axis(domain_lo_, domain_hi_, model_.list_radius);
    const double cells = per_axis.prod();
    std::string dims;
    for (int a = 0; a < D; ++a) dims += fmt::format("{}{:.0f}", a ? " x " : "", per_axis[a]);
    if (!(cells <= kMostGridCells))
      throw InputError(fmt::format("the domain (the walls' bounds, what a moving wall sweeps, and the fluid) spans {} cells of the "
                                   "neighbour search, {:.3g} m each: more than {:.0f}. Look for a mesh in millimetres (give the wall "
                                   "scale = 0.001), a motion that carries the tank far away, or an l0 far too small for the tank",
                                   dims, model_.list_radius, kMostGridCells));
  }
  grid_.setup(domain_lo_, domain_hi_, model_.list_radius);
  contacts_.resize(particles_.size());
  if (particles_.id.size() != particles_.size()) {  // a set filled field by field: ids are the seed order
    particles_.id.resize(particles_.size());
    for (std::size_t i = 0; i < particles_.size(); ++i) particles_.id[i] = static_cast<std::uint32_t>(i);
  }
  contacts_.invalidate();
  query_walls(particles_.position);
  // The initial state's number density and free surface, as a step computes them, so that the
  // state at t = 0 (the run's first frame) carries its surface flags. The step recomputes both
  // before reading them: the run is the same.
  build_neighbours();
  wall_model_->build(model_, walls_, particles_.position, particles_.velocity, list_, contacts_, virtual_);
  number_density(model_, particles_.position, list_, &virtual_, particles_.number_density, count_);
  free_surface(model_, particles_.position, list_, &virtual_, &contacts_, particles_.number_density, count_, particles_.is_surface);
}

template <int D>
void Simulation<D>::query_walls(const std::vector<Vec<D>>& positions) {
  ScopedTimer t(times_.wall_queries);
  const WallQueryStats s = update_contacts(walls_, model_, positions, contacts_);
  query_totals_.queries += s.queries;
  query_totals_.skipped += s.skipped;
  query_totals_.reused += s.reused;
}

template <int D>
void Simulation<D>::build_neighbours() {
  ScopedTimer t(times_.neighbours);
  grid_.build(particles_.position);
  const std::vector<Vec<D>>& pos = particles_.position;
  build_neighbour_list(grid_, pos, model_.list_radius, list_,
                       [&](std::size_t i, std::size_t j) { return !separated_by_wall(pos, contacts_, i, j); });
}

namespace {
// Spreads the low 32 (2D) or 21 (3D) bits of v so that D codes interleave into one Morton key.
std::uint64_t spread_bits(std::uint64_t v, int dimension) {
  if (dimension == 2) {
    v &= 0xffffffffULL;
    v = (v | (v << 16)) & 0x0000ffff0000ffffULL;
    v = (v | (v << 8)) & 0x00ff00ff00ff00ffULL;
    v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0fULL;
    v = (v | (v << 2)) & 0x3333333333333333ULL;
    v = (v | (v << 1)) & 0x5555555555555555ULL;
    return v;
  }
  v &= 0x1fffffULL;
  v = (v | (v << 32)) & 0x1f00000000ffffULL;
  v = (v | (v << 16)) & 0x1f0000ff0000ffULL;
  v = (v | (v << 8)) & 0x100f00f00f00f00fULL;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}

template <class T>
void permute(std::vector<T>& field, const std::vector<std::uint32_t>& order, std::vector<T>& scratch) {
  scratch.resize(field.size());
  parallel_for(field.size(), [&](std::size_t i) { scratch[i] = field[order[i]]; });
  field.swap(scratch);
}
}  // namespace

template <int D>
void Simulation<D>::reorder() {
  ScopedTimer t(times_.reorder);
  const std::size_t n = particles_.size();
  auto& p = particles_;
  const double cell = model_.list_radius;
  const std::uint64_t max_cell = D == 2 ? 0xffffffffULL : 0x1fffffULL;
  sort_key_.resize(n);
  parallel_for(n, [&](std::size_t i) {
    std::uint64_t key = 0;
    for (int a = 0; a < D; ++a) {
      const double c = std::floor((p.position[i][a] - domain_lo_[a]) / cell);
      const std::uint64_t k = c <= 0.0 ? 0 : std::min<std::uint64_t>(static_cast<std::uint64_t>(c), max_cell);
      key |= spread_bits(k, D) << a;
    }
    sort_key_[i] = key;
  });
  order_.resize(n);
  for (std::size_t i = 0; i < n; ++i) order_[i] = static_cast<std::uint32_t>(i);
  // Ties (one cell) keep the seed order: the sort is a function of the state alone.
  std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    return sort_key_[a] != sort_key_[b] ? sort_key_[a] < sort_key_[b] : p.id[a] < p.id[b];
  });
  // The step's own work vectors are the scratch: at the sort, before the step writes them, they
  // hold nothing (a per-particle copy of positions and of pressures less, 32 bytes a particle in 3D).
  std::vector<Vec<D>>& scratch_vec = vec_a_;
  std::vector<double>& scratch_double = divergence_;
  list_.renumbered(order_);  // the next build sizes its blocks for the new numbering
  permute(p.position, order_, scratch_vec);
  permute(p.velocity, order_, scratch_vec);
  permute(p.pressure, order_, scratch_double);
  permute(p.number_density, order_, scratch_double);
  permute(p.type, order_, scratch_u8_);
  permute(p.is_surface, order_, scratch_u8_);
  permute(p.id, order_, scratch_u32_);
  // Wall contacts travel with their particles; their pool is laid out anew in the new order.
  contacts_.permute(order_, scratch_u8_);
  permute(contacts_.count, order_, scratch_u8_);
  permute(contacts_.clearance, order_, scratch_double);
  permute(contacts_.anchor, order_, scratch_vec);
  permute(contacts_.travel_at_anchor, order_, scratch_double);
  permute(contacts_.anchor_body, order_, scratch_vec);
  permute(contacts_.reach, order_, scratch_double);
  ppe_.forget_preconditioner();
}

template <int D>
StepReport Simulation<D>::step(double dt_limit) {
  StepReport report;
  const std::size_t n = particles_.size();
  auto& pos = particles_.position;
  auto& vel = particles_.velocity;
  const ModelOptions& o = model_.options;
  const double rho = model_.fluid.density, nu = model_.fluid.kinematic_viscosity;

  // 1. Time step (eq. 18) with its bounds.
  const double vmax = std::sqrt(parallel_reduce(n, 0.0, [&](std::size_t i) { return vel[i].squaredNorm(); },
                                                [](double a, double b) { return std::max(a, b); }));
  double dt = model_.dt_max;
  report.bound = DtBound::maximum;
  if (vmax > 0.0 && o.courant * model_.l0 / vmax < dt) { dt = o.courant * model_.l0 / vmax; report.bound = DtBound::courant; }
  if (nu > 0.0 && o.viscosity && o.viscous_dt_ratio * model_.l0 * model_.l0 / nu < dt) {
    dt = o.viscous_dt_ratio * model_.l0 * model_.l0 / nu;
    report.bound = DtBound::viscous;
  }
  // A moving wall may travel at most kWallStepReach l0 in the step (counted as the Courant bound).
  if (walls_.any_moving()) {
    const double reach = kWallStepReach * model_.l0, move = walls_.largest_move(time_, time_ + dt);
    if (move > reach) { dt *= reach / move; report.bound = DtBound::courant; }
  }
  if (dt_limit < dt) { dt = dt_limit; report.bound = DtBound::output; }
  report.dt = dt;
  if (vmax > 0.0 && o.courant * model_.l0 / vmax < kCollapsedDtRatio * model_.dt_gravity_wave) {
    report.collapsed = true;
    report.problem = fmt::format("the time step fell to {:.3g} s ({:.1e} of C l0 / sqrt(2 g H) = {:.3g} s) in step {} (t = {:.6f} s): the "
                                 "fastest particle moves at {:.3g} m/s. The state has blown up; look for fluid seeded where it cannot be "
                                 "(a tank filled to its lid, fluid inside a solid wall) or for a motion the tank cannot follow",
                                 dt, dt / model_.dt_gravity_wave, model_.dt_gravity_wave, steps_ + 1, time_, vmax);
    return report;
  }

  // 2. Neighbours at r^n (every few steps after sorting the particles along the curve); wall
  // contacts at r^n come from the end of the previous step.
  if (o.reorder_interval > 0 && steps_ % static_cast<std::size_t>(o.reorder_interval) == 0) reorder();
  build_neighbours();
  old_position_ = pos;  // r^n: where the list was built, and where the guards start from
  const Vec<D> g = model_.gravity;
  const std::vector<Vec<D>>* Lp = nullptr;
  const std::vector<Mat<D>>* Cp = nullptr;

  // 3. Explicit stage.
  {
    const bool viscous = o.viscosity && nu > 0.0;
    if (viscous) {
      {
        ScopedTimer t(times_.wall_terms);
        wall_model_->build(model_, walls_, pos, vel, list_, contacts_, virtual_);
      }
      ScopedTimer t(times_.explicit_terms);
      if (o.viscous_laplacian == Laplacian::refined) {
        correction_matrices(model_, pos, list_, &virtual_, C_);
        laplacian_correction_vectors(model_, pos, list_, &virtual_, L_);
        Lp = &L_;
        Cp = &C_;
      }
      vector_laplacian(model_, pos, list_, &virtual_, Lp, Cp, vel, vec_a_);
    }
    ScopedTimer t(times_.explicit_terms);
    parallel_for(n, [&](std::size_t i) {
      Vec<D> acc = g;
      if (viscous) acc += nu * vec_a_[i];
      vel[i] += dt * acc;
      pos[i] += dt * vel[i];
    });
  }

  // 4. Collision model at r*.
  if (o.collision) {
    ScopedTimer t(times_.collision);
    report.collisions = collision_velocity_change(model_, walls_, dt, pos, old_position_, vel, list_, contacts_, vec_b_);
    parallel_for(n, [&](std::size_t i) {
      vel[i] += vec_b_[i];
      pos[i] += dt * vec_b_[i];
    });
  }

  // 5. Walls at r*: moving walls go to their pose at t + dt; guard the explicit move, then
  // contacts and virtual points.
  if (walls_.any_moving()) walls_.set_time(time_ + dt);
  {
    ScopedTimer t(times_.guard);
    const GuardStats gs = stop_crossings(walls_, model_, contacts_, old_position_, pos, vel);
    report.guard.crossings_stopped += gs.crossings_stopped;
    report.guard.reverted += gs.reverted;
  }
  query_walls(pos);
  {
    // The neighbour list stays exact while nobody moved more than half the skin since its build at
    // r^n. It is read once a step, here, so the positions at r^n serve (a rebuild below is at r*
    // and needs no check: the list is used at r* alone after it).
    const double moved = std::sqrt(parallel_reduce(n, 0.0, [&](std::size_t i) { return (pos[i] - old_position_[i]).squaredNorm(); },
                                                   [](double a, double b) { return std::max(a, b); }));
    if (moved > 0.5 * o.neighbour_skin * model_.l0) {
      build_neighbours();
      report.list_rebuilt = true;
    }
  }
  {
    ScopedTimer t(times_.wall_terms);
    wall_model_->build(model_, walls_, pos, vel, list_, contacts_, virtual_);
  }

  // 6. Number density, free surface, divergence, PPE.
  {
    ScopedTimer t(times_.operators);
    number_density(model_, pos, list_, &virtual_, particles_.number_density, count_);
    report.surface_particles = free_surface(model_, pos, list_, &virtual_, &contacts_, particles_.number_density, count_, particles_.is_surface);
    report.gradient_fallbacks = correction_matrices(model_, pos, list_, &virtual_, C_);
    Lp = nullptr;
    Cp = nullptr;
    if (o.ppe_laplacian == Laplacian::refined) {
      laplacian_correction_vectors(model_, pos, list_, &virtual_, L_);
      Lp = &L_;
      Cp = &C_;
    }
    divergence(model_, o.divergence, pos, list_, &virtual_, C_, vel, divergence_);
  }
  {
    const double ramp = o.reference_ramp_time;
    const double s = ramp > 0.0 ? smoothstep((time_ + dt) / ramp) : 1.0;
    model_.source_n0 = model_.seed_n0 + (model_.n0 - model_.seed_n0) * s;
  }
  report.ppe = ppe_.solve(model_, dt, pos, list_, virtual_, particles_.is_surface, particles_.number_density,
                          divergence_, Lp, Cp, particles_.pressure);
  times_.ppe_assembly += report.ppe.assembly_seconds;
  times_.ppe_setup += report.ppe.setup_seconds;
  times_.ppe_solve += report.ppe.solve_seconds - report.ppe.setup_seconds;

  // 7. Correction: u^c = -(dt/rho) (grad P + grad Q); u^{n+1} = u* + u^c; r^{n+1} = r* + dt u^c.
  {
    ScopedTimer t(times_.correction);
    gradient(model_, pos, list_, &virtual_, C_, particles_.pressure, vec_a_, o.gradient_reference);
    const bool av = o.artificial_viscosity && o.av_alpha > 0.0;
    if (av) artificial_viscosity_gradient(model_, pos, list_, &virtual_, C_, vel, vec_b_);
    mid_position_ = pos;
    parallel_for(n, [&](std::size_t i) {
      Vec<D> grad = vec_a_[i];
      if (av) grad += vec_b_[i];
      const Vec<D> uc = (-dt / rho) * grad;
      vel[i] += uc;
      pos[i] += dt * uc;
    });
  }

  // 8. Guard the correction move, contacts at r^{n+1} (kept for the next step), state check.
  {
    ScopedTimer t(times_.guard);
    const GuardStats gs = stop_crossings(walls_, model_, contacts_, mid_position_, pos, vel);
    report.guard.crossings_stopped += gs.crossings_stopped;
    report.guard.reverted += gs.reverted;
  }
  query_walls(pos);
  {
    ScopedTimer t(times_.guard);
    const GuardStats gs = keep_clearance(walls_, model_, old_position_, pos, vel, contacts_);
    report.guard.pushed_out += gs.pushed_out;
    report.guard.reverted += gs.reverted;
  }
  {
    ScopedTimer t(times_.checks);
    check_state(report);
  }
  time_ += dt;
  ++steps_;
  return report;
}

template <int D>
void Simulation<D>::check_state(StepReport& report) const {
  const auto& pos = particles_.position;
  const auto& vel = particles_.velocity;
  auto finite = [&](std::size_t i) { return pos[i].allFinite() && vel[i].allFinite() && std::isfinite(particles_.pressure[i]); };
  auto inside = [&](std::size_t i) {
    return (pos[i].array() >= domain_lo_.array()).all() && (pos[i].array() <= domain_hi_.array()).all();
  };
  using Counts = std::pair<std::size_t, std::size_t>;  // (left the domain, non-finite)
  const Counts bad = parallel_reduce(pos.size(), Counts{0, 0}, [&](std::size_t i) -> Counts {
    if (!finite(i)) return {0, 1};
    return {inside(i) ? 0 : 1, 0};
  }, [](Counts a, Counts b) { return Counts{a.first + b.first, a.second + b.second}; });
  report.lost = bad.first;
  report.nonfinite = bad.second;
  if (bad.first + bad.second == 0) return;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (finite(i) && inside(i)) continue;
    report.problem = fmt::format("particle {} at ({}) with velocity ({}) m/s and pressure {} Pa {} in step {} (t = {:.6f} s){}", particles_.id[i],
                                 fmt::join(pos[i].data(), pos[i].data() + D, ", "), fmt::join(vel[i].data(), vel[i].data() + D, ", "),
                                 particles_.pressure[i], finite(i) ? "left the domain" : "became non-finite", steps_ + 1, time_,
                                 report.ppe.converged ? "" : "; the pressure solve did not converge in this step");
    break;
  }
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace slosh::engine
