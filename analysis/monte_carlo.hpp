#pragma once
/// Monte Carlo over the uncertain SJA parameters (the paper's 20-case study, section 4).
///
/// Case k draws θ1_i* = θ̂1_i (1 + d1_i U), θ2_i* = θ̂2_i (1 + d2_i U), U uniform on [−1, 1],
/// from a generator seeded by (seed, k) only: results are bit-identical for any thread count
/// and scheduling, and any case can be replayed alone.

#include <cstdint>
#include <functional>
#include <vector>

#include "analysis/simulation.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Defaults are the scenario file's defaults (MonteCarloSettings); monte_carlo_options()
/// fills the options from a scenario.
struct MonteCarloOptions {
  int cases = MonteCarloSettings{}.cases;
  std::uint64_t seed = MonteCarloSettings{}.seed;
  Eigen::VectorXd theta1_deviation;  ///< per array; empty: the scenario's uncertainty box
  Eigen::VectorXd theta2_deviation;
  int threads = 0;                   ///< 0: every hardware thread
  bool keep_series = true;           ///< keep each case's time series (for figures and CSV)
  double tail_fraction = MonteCarloSettings{}.tail_fraction;
  double converged_tolerance = MonteCarloSettings{}.converged_tolerance;
  /// Called after each finished case with (finished, total); may be called from any worker
  /// thread, but never concurrently.
  std::function<void(int, int)> progress;
};

/// Options from the scenario's [montecarlo] and [uncertainty] sections.
MonteCarloOptions monte_carlo_options(const Scenario& scenario);

/// The true parameters of case `index` (the same draw the Monte Carlo makes).
SjaParameters draw_case(const Scenario& scenario, const Eigen::VectorXd& theta1_deviation,
                        const Eigen::VectorXd& theta2_deviation, std::uint64_t seed,
                        std::uint64_t index);

struct MonteCarloCase {
  int index = 0;
  SimulationResult simulation;
  Eigen::VectorXd theta1_ratio;  ///< θ1*/θ̂1 per array
  Eigen::VectorXd theta2_ratio;  ///< θ2*/θ̂2 per array
  double max_relative_deviation = 0.0;  ///< max over arrays of |θ*/θ̂ − 1|
  bool converged = false;
};

struct MonteCarloResult {
  std::vector<MonteCarloCase> cases;
  int converged = 0;
  int diverged = 0;  ///< simulations stopped by the divergence test
  int total = 0;
  int worst_index = -1;  ///< the case with the largest tail error
  std::uint64_t seed = 0;
  int threads_used = 0;
  Eigen::VectorXd theta1_deviation, theta2_deviation;
  double tail_fraction = MonteCarloSettings{}.tail_fraction;
  double converged_tolerance = MonteCarloSettings{}.converged_tolerance;
};

/// Runs the study in parallel.  Throws InputError for invalid options (cases < 1,
/// deviation sizes or values out of range).
MonteCarloResult run_monte_carlo(const Scenario& scenario, const MonteCarloOptions& options);

}  // namespace sjacert
