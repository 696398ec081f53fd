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
  if (integrator != Integrator::DormandPrince54 && !(fixed_steps <= static_cast<double>(max_steps)))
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

void ConvergenceCriterion::validate(std::string_view where, std::string_view prefix) const {
  require_in(where, fmt::format("{}tail_fraction", prefix), tail_fraction, 0.0, 1.0, "must lie in (0, 1]");
  require_positive(where, fmt::format("{}converged_tolerance", prefix), tolerance);
}

void MonteCarloSettings::validate(std::string_view where) const {
  require_at_least(where, "montecarlo.cases", static_cast<double>(cases), 1.0);
  if (cases > kMaxCases)
    fail_constraint(where, "montecarlo.cases", std::to_string(cases),
                    fmt::format("at most {} cases per run (one summary per case is kept in memory); split a larger "
                                "study by seed",
                                kMaxCases));
  criterion.validate(where, "montecarlo.");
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

namespace {

enum class Zero { Allowed, Excluded };

/// [min, max] finite, min ≤ max, min > 0 (or ≥ 0 where zero is allowed).
void require_bounds(std::string_view where, std::string_view key, const GainBounds& b, Zero zero,
                    std::string_view why = "") {
  const std::string value = fmt::format("[{}, {}]", format_value(b.min), format_value(b.max));
  if (!(std::isfinite(b.min) && std::isfinite(b.max))) fail_constraint(where, key, value, "must be finite");
  if (!(b.min <= b.max)) fail_constraint(where, key, value, "the minimum must not exceed the maximum");
  if (zero == Zero::Allowed ? !(b.min >= 0.0) : !(b.min > 0.0))
    fail_constraint(where, key, value,
                    fmt::format("the minimum must be {}{}", zero == Zero::Allowed ? ">= 0" : "> 0", why));
}

void require_deviation(std::string_view where, std::string_view key, const std::optional<double>& d) {
  if (d && !(*d >= 0.0 && *d < 1.0)) fail_constraint(where, key, *d, "must lie in [0, 1)");
}

}  // namespace

void OptimizeSettings::validate(std::string_view where) const {
  const Zero gains = scale == GainScale::Log ? Zero::Excluded : Zero::Allowed;
  const std::string_view why = scale == GainScale::Log ? " (log scale)" : "";
  if (k_s) require_bounds(where, "optimize.k_s_bounds", *k_s, gains, why);
  if (beta) require_bounds(where, "optimize.beta_bounds", *beta, gains, why);
  if (gamma) require_bounds(where, "optimize.gamma_bounds", *gamma, Zero::Excluded);
  require_finite(where, "optimize.bound_factor", bound_factor);
  require_at_least(where, "optimize.bound_factor", bound_factor, 1.0);
  if (vary_epsilon_sat) require_bounds(where, "optimize.epsilon_sat_bounds", epsilon_sat, Zero::Excluded);
  require_positive(where, "optimize.allocation_bound", allocation_bound);
  require_in(where, "optimize.quantile", quantile, 0.0, 1.0, "must lie in (0, 1]");
  for (const auto& [key, w] : {std::pair{"optimize.weight_tracking", weight_tracking},
                               std::pair{"optimize.weight_peak_u", weight_peak_u},
                               std::pair{"optimize.weight_peak_v", weight_peak_v},
                               std::pair{"optimize.weight_clipped", weight_clipped}})
    require_non_negative(where, key, w);
  if (!(weight_tracking + weight_peak_u + weight_peak_v + weight_clipped > 0.0))
    fail_constraint(where, "optimize.weight_tracking", weight_tracking, "at least one weight must be positive");
  require_positive(where, "optimize.failure_cost", failure_cost);
  require_non_negative(where, "optimize.unconverged_cost", unconverged_cost);
  if (v_max) require_positive(where, "optimize.v_max", *v_max);
  if (min_p_star) require_in(where, "optimize.min_p_star", *min_p_star, 0.0, 0.95, "must lie in (0, 0.95]");
  require_at_least(where, "optimize.train_cases", static_cast<double>(train_cases), 1.0);
  require_at_least(where, "optimize.validate_cases", static_cast<double>(validate_cases), 1.0);
  if (validate_seed == train_seed)
    fail_constraint(where, "optimize.validate_seed", std::to_string(validate_seed),
                    fmt::format("must differ from optimize.train_seed = {} (the validation set must be independent)",
                                train_seed));
  require_deviation(where, "optimize.train_deviation", train_deviation);
  require_deviation(where, "optimize.validate_deviation", validate_deviation);
}

void RunSettings::validate(std::string_view where) const {
  simulation.validate(where);
  montecarlo.validate(where);
  region.validate(where);
  optimize.validate(where);
}

}  // namespace sjacert
