#include "engine/options.hpp"

#include "core/error.hpp"

#include <cmath>

namespace slosh::engine {
namespace {
void require(bool ok, const char* field, const std::string& constraint, double value) {
  if (!ok) throw InputError(fmt::format("{} = {} is not allowed: {}", field, value, constraint));
}
}  // namespace

void validate(const ModelOptions& m, const FluidOptions& f) {
  auto finite = [](double v) { return std::isfinite(v); };
  require(finite(m.l0) && m.l0 > 0.0, "simulation.l0", "the particle spacing must be a positive length in metres", m.l0);
  require(finite(m.re_ratio) && m.re_ratio > 1.0 && m.re_ratio <= 5.0, "model.re_ratio", "re/l0 must lie in (1, 5]; the paper uses 2.1", m.re_ratio);
  require(finite(m.neighbour_skin) && m.neighbour_skin >= 0.0 && m.neighbour_skin <= 2.0, "model.neighbour_skin", "must lie in [0, 2] (units of l0)", m.neighbour_skin);
  require(finite(m.wall_reuse_distance) && m.wall_reuse_distance >= 0.0 && m.wall_reuse_distance <= 0.5, "model.wall_reuse_distance",
          "must lie in [0, 0.5] (units of l0; 0 queries the walls every time)", m.wall_reuse_distance);
  require(finite(m.reference_ramp_time) && m.reference_ramp_time >= 0.0, "model.reference_ramp_time",
          "must be >= 0 s (0 holds the reference density from the first step)", m.reference_ramp_time);
  require(m.reorder_interval >= 0, "model.reorder_interval", "must be >= 0 (steps between particle sorts; 0 never sorts)", m.reorder_interval);
  require(finite(m.courant) && m.courant > 0.0 && m.courant <= 1.0, "model.courant", "the Courant number must lie in (0, 1]; the paper uses 0.2", m.courant);
  require(finite(m.dt_max) && (m.dt_max == 0.0 || m.dt_max >= kShortestStep), "simulation.dt_max",
          fmt::format("must be 0 (the gravity-wave bound) or at least {} s", kShortestStep), m.dt_max);
  require(finite(m.viscous_dt_ratio) && m.viscous_dt_ratio > 0.0, "model.viscous_dt_ratio", "must be > 0", m.viscous_dt_ratio);
  require(finite(m.gamma) && m.gamma >= 0.0 && m.gamma <= 1.0, "model.gamma", "the source blending must lie in [0, 1]; the paper uses 0.01..0.05", m.gamma);
  require(finite(m.ppe_tolerance) && m.ppe_tolerance > 0.0 && m.ppe_tolerance < 1.0, "model.ppe_tolerance", "must lie in (0, 1)", m.ppe_tolerance);
  require(m.amg_reuse_steps >= 1, "model.amg_reuse_steps", "must be >= 1 (1 rebuilds the AMG hierarchy every step)", m.amg_reuse_steps);
  require(m.ppe_max_iterations > 0, "model.ppe_max_iterations", "must be positive", m.ppe_max_iterations);
  require(finite(m.beta1) && m.beta1 > 0.0 && m.beta1 <= 1.0, "model.beta1", "must lie in (0, 1]", m.beta1);
  require(finite(m.beta2) && m.beta2 > 0.0 && m.beta2 <= 1.0, "model.beta2", "must lie in (0, 1]", m.beta2);
  require(finite(m.surface_asymmetry) && m.surface_asymmetry >= 0.0 && m.surface_asymmetry < 1.0, "model.surface_asymmetry", "must lie in [0, 1)", m.surface_asymmetry);
  require(finite(m.sparse_surface) && m.sparse_surface >= 0.0 && m.sparse_surface <= m.beta1, "model.sparse_surface", "must lie in [0, beta1]", m.sparse_surface);
  require(finite(m.collision_distance) && m.collision_distance > 0.0 && m.collision_distance < 1.0, "model.collision_distance", "must lie in (0, 1) (units of l0)", m.collision_distance);
  require(finite(m.collision_b) && m.collision_b >= 0.0 && m.collision_b <= 1.0, "model.collision_b", "must lie in [0, 1]; the paper uses 0.1", m.collision_b);
  require(finite(m.av_alpha) && m.av_alpha >= 0.0, "model.av_alpha", "must be >= 0; the paper uses 0.01", m.av_alpha);
  require(finite(m.av_sound_speed) && m.av_sound_speed >= 0.0, "model.av_sound_speed", "must be >= 0 m/s (0 = 10 sqrt(gH))", m.av_sound_speed);
  require(finite(m.gradient_fallback_ratio) && m.gradient_fallback_ratio >= 0.0 && m.gradient_fallback_ratio < 1.0, "model.gradient_fallback_ratio", "must lie in [0, 1)", m.gradient_fallback_ratio);
  require(finite(m.wall_guard_distance) && m.wall_guard_distance > 0.0 && m.wall_guard_distance < 0.5, "model.wall_guard_distance", "must lie in (0, 0.5) (units of l0)", m.wall_guard_distance);
  require(finite(f.density) && f.density > 0.0, "fluid.density", "must be a positive density in kg/m^3", f.density);
  require(finite(f.kinematic_viscosity) && f.kinematic_viscosity >= 0.0, "fluid.viscosity", "the kinematic viscosity must be >= 0 m^2/s", f.kinematic_viscosity);
  if (m.stamp != "paper" && m.stamp != "layered")
    throw InputError(fmt::format("model.stamp = \"{}\" is unknown; use \"paper\" or \"layered\"", m.stamp));
}

}  // namespace slosh::engine
