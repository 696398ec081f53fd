#include "analysis/monte_carlo.hpp"

#include <cmath>
#include <fmt/format.h>

#include "analysis/batch_simulation.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/parallel_for.hpp"
#include "solvers/random_stream.hpp"

namespace sjacert {

namespace {

void check_bounds(const RelativeBounds& b, Eigen::Index m, std::string_view key) {
  if (b.minus.size() != m || b.plus.size() != m)
    throw InputError(std::string(key), fmt::format("expected {} entries (one per SJA array), got {}", m, b.minus.size()));
  for (Eigen::Index i = 0; i < m; ++i) {
    const std::string k = fmt::format("{}[{}]", key, i);
    if (!(b.minus(i) >= 0.0 && b.minus(i) < 1.0)) fail_constraint("", k, b.minus(i), "must lie in [0, 1)");
    require_non_negative("", k, b.plus(i));
  }
}

/// θ̂·r with r uniform on [1 − minus, 1 + plus]: r = 1 + w·(2u − 1) + c with half-width
/// w = (minus + plus)/2 and centre offset c = (plus − minus)/2.  For a symmetric box w = d
/// exactly and c = 0, so r = 1 + d(2u − 1) bit for bit.
double draw_ratio(double minus, double plus, RandomStream& stream) {
  const double w = 0.5 * (minus + plus), c = 0.5 * (plus - minus);
  return 1.0 + w * stream.uniform_symmetric() + c;
}

}  // namespace

DeviationBox scenario_deviation_box(const Scenario& s) { return {s.uncertainty.theta1, s.uncertainty.theta2}; }

void MonteCarloOptions::validate(const Scenario& s) const {
  settings.validate("");
  simulation.validate("");
  require_at_least("", "threads", threads, 0.0);
  if (box) {
    check_bounds(box->theta1, s.m(), "deviation (theta1)");
    check_bounds(box->theta2, s.m(), "deviation (theta2)");
  }
}

MonteCarloOptions monte_carlo_options(const RunSettings& run) {
  MonteCarloOptions o;
  o.settings = run.montecarlo;
  o.simulation = run.simulation;
  return o;
}

SjaParameters draw_case(const Scenario& s, const DeviationBox& box, std::uint64_t seed, std::uint64_t index) {
  RandomStream stream(seed, index);
  const Eigen::Index m = s.m();
  SjaParameters p{Eigen::VectorXd(m), Eigen::VectorXd(m)};
  for (Eigen::Index i = 0; i < m; ++i)
    p.theta1(i) = s.theta_hat.theta1(i) * draw_ratio(box.theta1.minus(i), box.theta1.plus(i), stream);
  for (Eigen::Index i = 0; i < m; ++i)
    p.theta2(i) = s.theta_hat.theta2(i) * draw_ratio(box.theta2.minus(i), box.theta2.plus(i), stream);
  return p;
}

MonteCarloResult run_monte_carlo(const Scenario& s, const MonteCarloOptions& options) {
  options.validate(s);
  const std::int64_t cases = options.settings.cases;
  MonteCarloResult result;
  result.total = cases;
  result.seed = options.settings.seed;
  result.box = options.box ? *options.box : scenario_deviation_box(s);
  result.criterion = options.settings.criterion;
  result.simulation = options.simulation;
  result.cases.resize(static_cast<std::size_t>(cases));

  auto describe = [&](MonteCarloCase& c, std::int64_t k, const SjaParameters& theta) {
    c.index = k;
    c.theta1_ratio = theta.theta1.cwiseQuotient(s.theta_hat.theta1);
    c.theta2_ratio = theta.theta2.cwiseQuotient(s.theta_hat.theta2);
    c.max_relative_deviation = std::max((c.theta1_ratio.array() - 1.0).abs().maxCoeff(),
                                        (c.theta2_ratio.array() - 1.0).abs().maxCoeff());
  };
  auto judge = [&](MonteCarloCase& c) {
    c.converged = c.simulation.status == SimulationStatus::Completed &&
                  c.simulation.summary.tail_max_error < result.criterion.tolerance;
  };

  if (options.simulation.integrator == Integrator::Rk4 && options.recording == SeriesRecording::Off) {
    // Summaries only, at a fixed step: the batched kernel, one case per SIMD lane, which gives
    // each case the numbers simulate() gives it (analysis/batch_simulation.hpp).
    std::vector<SjaParameters> thetas(static_cast<std::size_t>(cases));
    result.threads_used = parallel_for(
        cases,
        [&](std::int64_t k, int) {
          thetas[static_cast<std::size_t>(k)] = draw_case(s, result.box, result.seed, static_cast<std::uint64_t>(k));
        },
        {.threads = options.threads, .progress = {}});
    BatchSimulationOptions batch;
    batch.simulation = options.simulation;
    batch.tail_fraction = options.settings.criterion.tail_fraction;
    batch.threads = options.threads;
    batch.progress = options.progress;
    const BatchSimulationResult simulated = simulate_batch(s, thetas, batch);
    for (std::int64_t k = 0; k < cases; ++k) {
      const auto i = static_cast<std::size_t>(k);
      MonteCarloCase& c = result.cases[i];
      describe(c, k, thetas[i]);
      c.simulation = to_simulation_result(simulated.cases[i], thetas[i], options.simulation);
      judge(c);
    }
  } else {
    SimulationOptions sim_options;
    sim_options.settings = options.simulation;
    sim_options.recording = options.recording;
    sim_options.tail_fraction = options.settings.criterion.tail_fraction;

    ParallelForOptions po;
    po.threads = options.threads;
    po.progress = options.progress;
    result.threads_used = parallel_for(
        cases,
        [&](std::int64_t k, int) {
          MonteCarloCase& c = result.cases[static_cast<std::size_t>(k)];
          const SjaParameters theta = draw_case(s, result.box, result.seed, static_cast<std::uint64_t>(k));
          describe(c, k, theta);
          c.simulation = simulate(s, theta, sim_options);
          judge(c);
        },
        po);
  }

  double worst = -1.0;
  for (const MonteCarloCase& c : result.cases) {
    if (c.converged) ++result.converged;
    if (c.simulation.status == SimulationStatus::Diverged) ++result.diverged;
    if (c.simulation.summary.tail_max_error > worst) {
      worst = c.simulation.summary.tail_max_error;
      result.worst_index = c.index;
    }
  }
  return result;
}

MonteCarloWork estimate_work(const Scenario& scenario, const MonteCarloOptions& options) {
  MonteCarloWork w;
  const double cases = static_cast<double>(options.settings.cases);
  const SimulationSettings& sim = options.simulation;
  w.case_steps = cases * std::ceil(sim.horizon / sim.step);
  if (options.recording == SeriesRecording::Record) {
    // Per sample: t, x, x_m, e, f (n each), u_d, u, v (m each) as doubles, the clip flags as bytes.
    const double n = static_cast<double>(scenario.n()), m = static_cast<double>(scenario.m());
    const double samples = std::floor(sim.horizon / sim.record_interval) + 2.0;
    w.series_bytes = cases * samples * (8.0 * (1.0 + 4.0 * n + 3.0 * m) + m);
  }
  return w;
}

}  // namespace sjacert
