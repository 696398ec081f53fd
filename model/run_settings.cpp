#include "model/run_settings.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/validation.hpp"

namespace sjacert {

void SimulationSettings::validate(std::string_view where) const {
  require_positive(where, "simulation.horizon", horizon);
  require_positive(where, "simulation.step", step);
  require_positive(where, "simulation.abs_tol", abs_tol);
  require_positive(where, "simulation.rel_tol", rel_tol);
  require_positive(where, "simulation.min_step", min_step);
  require_positive(where, "simulation.record_interval", record_interval);
  require_positive(where, "simulation.divergence_bound", divergence_bound);
  require_at_least(where, "simulation.max_steps", static_cast<double>(max_steps), 1.0);
  if (step > horizon)
    fail_constraint(where, "simulation.step", step,
                    fmt::format("must not exceed simulation.horizon = {}", format_value(horizon)));
  // The fixed-step count is ceil(horizon/step); compare in double before any integer cast.
  const double fixed_steps = std::ceil(horizon / step);
  if (integrator == Integrator::Rk4 && !(fixed_steps <= static_cast<double>(max_steps)))
    fail_constraint(where, "simulation.step", step,
                    fmt::format("needs {} steps for simulation.horizon = {}, more than simulation.max_steps = {}",
                                format_value(fixed_steps), format_value(horizon), max_steps));
  if (integrator == Integrator::DormandPrince54 && !(min_step <= step))
    fail_constraint(where, "simulation.min_step", min_step,
                    fmt::format("must not exceed simulation.step = {}", format_value(step)));
  const double records = std::ceil(horizon / record_interval);
  if (!(records <= static_cast<double>(max_steps)))
    fail_constraint(where, "simulation.record_interval", record_interval,
                    fmt::format("gives {} samples for simulation.horizon = {}, more than simulation.max_steps = {}",
                                format_value(records), format_value(horizon), max_steps));
}

void MonteCarloSettings::validate(std::string_view where) const {
  require_at_least(where, "montecarlo.cases", static_cast<double>(cases), 1.0);
  require_in(where, "montecarlo.tail_fraction", criterion.tail_fraction, 0.0, 1.0, "must lie in (0, 1]");
  require_positive(where, "montecarlo.converged_tolerance", criterion.tolerance);
}

void RegionSettings::validate(std::string_view where) const {
  if (rho_f.empty()) fail_constraint(where, "region.rho_f", "[]", "needs at least one coefficient ([0.0] for none)");
  for (std::size_t k = 0; k < rho_f.size(); ++k) {
    const std::string key = fmt::format("region.rho_f[{}]", k);
    require_finite(where, key, rho_f[k]);
    require_non_negative(where, key, rho_f[k]);
  }
  require_at_least(where, "region.directions", directions, 1.0);
  require_in(where, "region.relative_tolerance", relative_tolerance, 0.0, 0.5, "must lie in (0, 0.5]");
  require_positive(where, "region.initial_radius", initial_radius);
  require_finite(where, "region.max_radius", max_radius);
  if (!(max_radius >= initial_radius))
    fail_constraint(where, "region.max_radius", max_radius,
                    fmt::format("must be at least region.initial_radius = {}", format_value(initial_radius)));
  require_at_least(where, "region.box_samples", box_samples, 0.0);
  require_at_least(where, "region.max_run_steps", static_cast<double>(max_run_steps), 1.0);
}

void RunSettings::validate(std::string_view where) const {
  simulation.validate(where);
  montecarlo.validate(where);
  region.validate(where);
}

}  // namespace sjacert
