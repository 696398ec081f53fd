#include "analysis/basin.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include <fmt/format.h>

#include "analysis/step_stability.hpp"
#include "model/validation.hpp"
#include "solvers/parallel_for.hpp"
#include "solvers/random_stream.hpp"

namespace sjacert {

namespace {

/// The smallest s tried below initial_radius before a direction counts as failing at the origin.
constexpr double kOriginFactor = 1e-6;
/// Expansion / contraction factor of the bracket search.
constexpr double kSearchFactor = 4.0;

}  // namespace

void BasinOptions::validate() const {
  require_at_least("", "directions", directions, 1.0);
  require_in("", "relative_tolerance", relative_tolerance, 0.0, 0.5, "must lie in (0, 0.5]");
  require_positive("", "initial_radius", initial_radius);
  require_finite("", "max_radius", max_radius);
  if (!(max_radius >= initial_radius))
    fail_constraint("", "max_radius", max_radius,
                    fmt::format("must be at least initial_radius = {}", format_value(initial_radius)));
  simulation.validate("");
  criterion.validate("", "");
  require_at_least("", "max_run_steps", static_cast<double>(max_run_steps), 1.0);
  require_at_least("", "stability_safety", stability_safety, 1.0);
  require_at_least("", "max_step_halvings", max_step_halvings, 0.0);
  require_at_least("", "threads", threads, 0.0);
}

BasinOptions basin_options(const RunSettings& run) {
  return basin_options(run.region, run.simulation, run.montecarlo.criterion);
}

BasinOptions basin_options(const RegionSettings& region, const SimulationSettings& simulation,
                           const ConvergenceCriterion& criterion) {
  BasinOptions o;
  o.directions = region.directions;
  o.seed = region.seed;
  o.relative_tolerance = region.relative_tolerance;
  o.initial_radius = region.initial_radius;
  o.max_radius = region.max_radius;
  o.max_run_steps = region.max_run_steps;
  o.simulation = simulation;
  o.criterion = criterion;
  return o;
}

StableStep stable_rk4_step(const Scenario& s, const SjaParameters& theta, double configured_step, double safety) {
  // The unclipped loop's linear part at this θ* (analysis/step_stability.hpp).
  const Eigen::VectorXd lambda = theta.theta1.cwiseQuotient(s.theta_hat.theta1);
  const Eigen::VectorXcd eig = closed_loop_linear_part(s, lambda).eigenvalues();
  StableStep out;
  out.spectral_radius = eig.cwiseAbs().maxCoeff();
  out.step = configured_step;
  auto stable = [&](double h) {
    for (Eigen::Index i = 0; i < eig.size(); ++i)
      if (eig(i).real() < 0.0 && rk4_amplification(safety * h * eig(i)) > 1.0) return false;
    return true;
  };
  while (!stable(out.step) && out.halvings < 40) {
    out.step *= 0.5;
    ++out.halvings;
  }
  return out;
}

Eigen::MatrixXd basin_directions(int n, int count, std::uint64_t seed) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, count);
  for (int k = 0; k < count; ++k) {
    if (k < 2 * n) {
      D(k / 2, k) = k % 2 == 0 ? 1.0 : -1.0;
      continue;
    }
    RandomStream stream(seed, static_cast<std::uint64_t>(k));
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; i += 2) {
      // Box–Muller; 1 − u ∈ (0, 1] keeps the logarithm finite.
      const double r = std::sqrt(-2.0 * std::log(1.0 - stream.uniform01()));
      const double a = 2.0 * std::numbers::pi * stream.uniform01();
      v(i) = r * std::cos(a);
      if (i + 1 < n) v(i + 1) = r * std::sin(a);
    }
    const double norm = v.norm();
    if (norm > 0.0) D.col(k) = v / norm;
    else D(0, k) = 1.0;
  }
  return D;
}

Scenario with_initial_error(const Scenario& scenario, const Eigen::VectorXd& e0) {
  Scenario s = scenario;
  s.x0 = scenario.xm0 + e0;
  return s;
}

BasinRun simulate_initial_error(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& e0,
                                const BasinOptions& o, double step) {
  SimulationOptions so;
  so.settings = o.simulation;
  if (so.settings.integrator == Integrator::Rk4) so.settings.step = step;
  so.recording = SeriesRecording::Off;
  so.tail_fraction = o.criterion.tail_fraction;
  BasinRun run;
  run.simulation = simulate(with_initial_error(scenario, e0), theta, so);
  run.converged = run.simulation.status == SimulationStatus::Completed &&
                  run.simulation.summary.tail_max_error < o.criterion.tolerance;
  return run;
}

BasinDirection search_direction(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& d,
                                const BasinOptions& o, double step) {
  BasinDirection out;
  out.direction = d;
  const bool rk4 = o.simulation.integrator == Integrator::Rk4;
  double h = step;
  for (int attempt = 0;; ++attempt) {
    auto converges = [&](double s, double hh) {
      ++out.simulations;
      return simulate_initial_error(scenario, theta, s * d, o, hh).converged;
    };
    double lo = 0.0, hi = std::numeric_limits<double>::infinity();
    out.status = BasinDirectionStatus::Bracketed;
    double s = o.initial_radius;
    if (converges(s, h)) {
      lo = s;
      while (true) {
        if (s >= o.max_radius) {
          out.status = BasinDirectionStatus::BeyondLimit;
          break;
        }
        s = std::min(kSearchFactor * s, o.max_radius);
        if (converges(s, h)) {
          lo = s;
        } else {
          hi = s;
          break;
        }
      }
    } else {
      hi = s;
      const double s_min = o.initial_radius * kOriginFactor;
      while (true) {
        s /= kSearchFactor;
        if (s < s_min) {
          out.status = BasinDirectionStatus::FailsNearOrigin;
          break;
        }
        if (converges(s, h)) {
          lo = s;
          break;
        }
        hi = s;
      }
    }
    if (out.status == BasinDirectionStatus::Bracketed) {
      while (hi - lo > o.relative_tolerance * hi) {
        const double mid = std::sqrt(lo * hi);
        if (!(mid > lo && mid < hi)) break;  // adjacent doubles
        (converges(mid, h) ? lo : hi) = mid;
      }
    }
    out.radius = lo;
    out.failing = hi;
    out.step = rk4 ? h : o.simulation.step;
    out.step_halvings = attempt;
    // A failure caused by the step is not a basin boundary: re-run the failing end with half
    // the step; if it converges there, search again with that step.
    if (!rk4 || std::isinf(hi)) {
      out.confirmed = false;
      return out;
    }
    const bool may_halve = attempt < o.max_step_halvings && run_steps(o.simulation, 0.5 * h) <= o.max_run_steps;
    if (may_halve && converges(hi, 0.5 * h)) {
      h *= 0.5;
      continue;
    }
    out.confirmed = may_halve;
    return out;
  }
}

std::int64_t run_steps(const SimulationSettings& simulation, double step) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(simulation.horizon / step - 1e-9)));
}

BasinResult skipped_basin(const SjaParameters& theta, const StableStep& step, const BasinOptions& o) {
  BasinResult r;
  r.status = BasinStatus::NotSimulated;
  r.theta = theta;
  r.step = step;
  r.seed = o.seed;
  r.relative_tolerance = o.relative_tolerance;
  r.max_radius = o.max_radius;
  r.min_radius = std::numeric_limits<double>::quiet_NaN();
  r.message = fmt::format(
      "not simulated: the stable RK4 step {:.3g} s (spectral radius {:.4g} 1/s) needs {} steps per run, more than "
      "region.max_run_steps = {}",
      step.step, step.spectral_radius, run_steps(o.simulation, step.step), o.max_run_steps);
  return r;
}

BasinResult summarize_basin(const SjaParameters& theta, std::vector<BasinDirection> directions, const StableStep& step,
                            const BasinOptions& o) {
  BasinResult r;
  r.theta = theta;
  r.directions = std::move(directions);
  r.step = step;
  r.seed = o.seed;
  r.relative_tolerance = o.relative_tolerance;
  r.max_radius = o.max_radius;
  r.min_radius = std::numeric_limits<double>::infinity();
  bool all_beyond = !r.directions.empty();
  for (std::size_t k = 0; k < r.directions.size(); ++k) {
    const BasinDirection& d = r.directions[k];
    r.simulations += d.simulations;
    if (o.simulation.integrator == Integrator::Rk4 && std::isfinite(d.failing) && !d.confirmed) ++r.unconfirmed;
    if (d.status == BasinDirectionStatus::FailsNearOrigin) r.status = BasinStatus::OriginFails;
    all_beyond = all_beyond && d.status == BasinDirectionStatus::BeyondLimit;
    if (d.radius < r.min_radius) {
      r.min_radius = d.radius;
      r.min_direction = static_cast<int>(k);
    }
  }
  r.min_beyond_limit = all_beyond;
  if (r.directions.empty()) r.min_radius = 0.0;
  if (r.status == BasinStatus::OriginFails)
    r.message = fmt::format("the loop does not converge near e(0) = 0 along direction {} (sampled)", r.min_direction);
  else if (all_beyond)
    r.message = fmt::format("every one of {} directions converges up to the search limit {:g} (sampled)",
                            r.directions.size(), o.max_radius);
  else
    r.message = fmt::format("smallest radius {:.4g} along direction {} of {} (bisected to relative {:g}; sampled)",
                            r.min_radius, r.min_direction, r.directions.size(), o.relative_tolerance);
  if (r.unconfirmed > 0)
    r.message += fmt::format("; {} failing end(s) not confirmed with half the step (budget region.max_run_steps): "
                             "those boundaries may be the step's",
                             r.unconfirmed);
  return r;
}

BasinResult simulated_basin(const Scenario& scenario, const SjaParameters& theta, const BasinOptions& o) {
  o.validate();
  const StableStep step = o.simulation.integrator == Integrator::Rk4
                              ? stable_rk4_step(scenario, theta, o.simulation.step, o.stability_safety)
                              : StableStep{o.simulation.step, 0.0, 0};
  if (o.simulation.integrator == Integrator::Rk4 && run_steps(o.simulation, step.step) > o.max_run_steps)
    return skipped_basin(theta, step, o);
  const Eigen::MatrixXd D = basin_directions(scenario.n(), o.directions, o.seed);
  std::vector<BasinDirection> dirs(static_cast<std::size_t>(o.directions));
  ParallelForOptions po;
  po.threads = o.threads;
  po.progress = o.progress;
  parallel_for(
      o.directions,
      [&](std::int64_t k, int) {
        dirs[static_cast<std::size_t>(k)] = search_direction(scenario, theta, D.col(k), o, step.step);
      },
      po);
  return summarize_basin(theta, std::move(dirs), step, o);
}

}  // namespace sjacert
