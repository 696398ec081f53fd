#include "analysis/simulation/sampled_robustness.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "analysis/simulation/sampled_data.hpp"
#include "analysis/simulation/step_stability.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Prober {
  const Scenario& scenario;
  const SampledRobustnessOptions& options;
  SampledRobustnessResult& result;

  std::int64_t converged_at(double period, double delay, const char* parameter, double value) {
    Scenario s = scenario;
    s.controller.sample_period = period;
    s.controller.delay = delay;
    MonteCarloOptions mo = options.monte_carlo;
    mo.settings.cases = options.cases;
    mo.range.reset();
    mo.recording = SeriesRecording::Off;
    mo.progress = {};
    const MonteCarloResult r = run_monte_carlo(s, mo);
    if (parameter) result.probes.push_back({parameter, value, r.converged, r.total});
    return r.converged;
  }

  /// The search of the file comment over `value` (the other setting fixed by `at`).
  template <class At>
  RobustnessSearch search(const char* parameter, double start, double limit, At at) {
    RobustnessSearch s;
    s.parameter = parameter;
    s.limit = limit;
    auto passes = [&](double v) {
      const auto [period, delay] = at(v);
      return converged_at(period, delay, parameter, v) == options.cases;
    };
    double lo = kNaN, hi = kNaN;
    if (!passes(0.0)) {
      s.largest_passing = kNaN;
      s.smallest_failing = 0.0;
      return s;
    }
    lo = 0.0;
    for (double v = std::min(start, limit);; v = std::min(2.0 * v, limit)) {
      if (!passes(v)) {
        hi = v;
        break;
      }
      lo = v;
      if (v >= limit) break;
    }
    if (std::isnan(hi)) {
      s.largest_passing = lo;
      s.smallest_failing = kNaN;
      return s;
    }
    for (int i = 0; i < options.bisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      (passes(mid) ? lo : hi) = mid;
    }
    s.largest_passing = lo;
    s.smallest_failing = hi;
    return s;
  }
};

}  // namespace

bool RobustnessSearch::bracketed() const { return !std::isnan(smallest_failing) && !std::isnan(largest_passing); }

void SampledRobustnessOptions::validate(const Scenario& scenario) const {
  MonteCarloOptions mo = monte_carlo;
  mo.settings.cases = cases;
  mo.range.reset();
  mo.validate(scenario);
  require_at_least("", "cases", static_cast<double>(cases), 1.0);
  require_non_negative("", "period_limit", period_limit);
  require_non_negative("", "delay_limit", delay_limit);
  require_in("", "bisections", bisections, 0.0, 60.0, "must lie in [0, 60]");
}

SampledRobustnessResult sampled_robustness(const Scenario& scenario, const SampledRobustnessOptions& options) {
  options.validate(scenario);
  SampledRobustnessResult r;
  r.cases = options.cases;
  r.seed = options.monte_carlo.settings.seed;
  r.configured_sample_period = scenario.controller.sample_period;
  r.configured_delay = scenario.controller.delay;
  const SimulationSettings& sim = options.monte_carlo.simulation;
  const double step = rk4_run_step(sim);
  const double period_limit = options.period_limit > 0.0 ? options.period_limit : 0.1 * sim.horizon;
  const double delay_limit = options.delay_limit > 0.0 ? options.delay_limit : 0.1 * sim.horizon;
  Prober p{scenario, options, r};
  r.configured_converged =
      p.converged_at(scenario.controller.sample_period, scenario.controller.delay, nullptr, 0.0);
  r.period = p.search("sample_period", step, period_limit,
                      [&](double v) { return std::pair{v, scenario.controller.delay}; });
  r.delay = p.search("delay", step, delay_limit,
                     [&](double v) { return std::pair{scenario.controller.sample_period, v}; });
  // The linear part at θ̂ at each largest value (the computer at the RK4 step when T_s = 0).
  const Eigen::VectorXd nominal = Eigen::VectorXd::Ones(scenario.m());
  auto radius = [&](double period, double delay) {
    if (std::isnan(period) || std::isnan(delay)) return kNaN;
    return sampled_spectral_radius(scenario, nominal, period > 0.0 ? period : step, delay);
  };
  r.period.spectral_radius = radius(r.period.largest_passing, scenario.controller.delay);
  r.delay.spectral_radius = radius(scenario.controller.sample_period, r.delay.largest_passing);
  r.guarantee = fmt::format(
      "sampled ({} cases, seed {} (Monte Carlo draws); values probed by doubling from the RK4 step {:g} s, then {} "
      "bisections): a case or a value between the probes may fail, and a run converges over its horizon only (a "
      "slowly growing mode can pass); nothing is proven",
      r.cases, r.seed, step, options.bisections);
  return r;
}

}  // namespace sjacert
