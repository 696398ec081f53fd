#pragma once
/// Monte Carlo over the uncertain SJA parameters (the paper's 20-case study, section 4).
///
/// Case k draws, per array i, θ1_i* = θ̂1_i·r1_i and θ2_i* = θ̂2_i·r2_i with each ratio r
/// uniform on its relative bounds [1 − minus_i, 1 + plus_i] (the box of the scenario, or the
/// one given), from RandomStream(seed, k) alone: results are bit-identical for any thread count
/// and scheduling, and any case can be replayed alone (draw_case).

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "analysis/simulation.hpp"
#include "model/configuration.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// The parameter box a study draws from.
struct DeviationBox {
  RelativeBounds theta1, theta2;
};

/// The box of a scenario's [uncertainty] section.
DeviationBox scenario_deviation_box(const Scenario& scenario);

struct MonteCarloOptions {
  MonteCarloSettings settings;        ///< cases, seed, convergence criterion
  SimulationSettings simulation;      ///< how each case is integrated
  std::optional<DeviationBox> box;    ///< nullopt: the scenario's uncertainty box
  int threads = 0;                    ///< 0: every hardware thread
  SeriesRecording recording = SeriesRecording::Off;  ///< keep each case's time series (figures, CSV)
  /// Called after each finished case with (finished, total); from any worker, never concurrently.
  std::function<void(std::int64_t, std::int64_t)> progress;

  /// Throws InputError naming the field for the first violated constraint.
  void validate(const Scenario& scenario) const;
};

/// Options of the run settings of a configuration.
MonteCarloOptions monte_carlo_options(const RunSettings& run);

/// The true parameters of case `index` (the same draw the Monte Carlo makes).
SjaParameters draw_case(const Scenario& scenario, const DeviationBox& box, std::uint64_t seed,
                        std::uint64_t index);

struct MonteCarloCase {
  std::int64_t index = 0;
  SimulationResult simulation;
  Eigen::VectorXd theta1_ratio;  ///< θ1*/θ̂1 per array
  Eigen::VectorXd theta2_ratio;  ///< θ2*/θ̂2 per array
  double max_relative_deviation = 0.0;  ///< max over arrays of |θ*/θ̂ − 1|
  bool converged = false;
};

struct MonteCarloResult {
  std::vector<MonteCarloCase> cases;
  std::int64_t converged = 0;
  std::int64_t diverged = 0;  ///< simulations stopped by the divergence test
  std::int64_t total = 0;
  std::int64_t worst_index = -1;  ///< the case with the largest tail error
  std::uint64_t seed = 0;
  int threads_used = 0;
  DeviationBox box;
  ConvergenceCriterion criterion;
  SimulationSettings simulation;  ///< how every case was integrated
};

/// Runs the study in parallel.  Throws InputError for invalid options.
MonteCarloResult run_monte_carlo(const Scenario& scenario, const MonteCarloOptions& options);

/// What a study will cost, known before it runs: the integration steps over all cases (fixed
/// steps for RK4; the initial-step count, a nominal figure, for DP5(4)) and the bytes of the
/// recorded time series that are kept in memory (0 unless options.recording == Record).
struct MonteCarloWork {
  double case_steps = 0.0;
  double series_bytes = 0.0;
};
MonteCarloWork estimate_work(const Scenario& scenario, const MonteCarloOptions& options);

/// The most series memory a study may keep (bytes); a larger one is refused before it starts.
inline constexpr double kMaxSeriesBytes = 4e9;
/// Studies of more case-steps than this are announced before they start.
inline constexpr double kLargeStudyCaseSteps = 1e10;

}  // namespace sjacert
