#pragma once
/// Settings of a run, apart from the physical scenario: how a closed loop is integrated
/// ([simulation]) and how a Monte Carlo study is drawn and judged ([montecarlo]).  A
/// configuration file may carry both sections beside the scenario (model/configuration.hpp);
/// the defaults below are the only place they are stated.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace sjacert {

enum class Integrator { Rk4, DormandPrince54 };
inline constexpr std::array<std::pair<Integrator, std::string_view>, 2> kIntegratorNames{
    {{Integrator::Rk4, "rk4"}, {Integrator::DormandPrince54, "dp54"}}};
constexpr const auto& enum_names(Integrator) { return kIntegratorNames; }

/// Integration of one closed-loop simulation.
struct SimulationSettings {
  double horizon = 20.0;           ///< s
  Integrator integrator = Integrator::Rk4;
  double step = 1e-3;              ///< s, RK4 step and DP5(4) initial step
  double abs_tol = 1e-8;           ///< DP5(4)
  double rel_tol = 1e-6;           ///< DP5(4)
  double min_step = 1e-7;          ///< s, DP5(4): below this a step is forced (and counted)
  double record_interval = 1e-2;   ///< s between recorded samples of the time series
  double divergence_bound = 1e6;   ///< a state component beyond this counts as divergence
  /// Budget of integration steps.  A 20 s run at the default step takes 2·10⁴; the budget
  /// only stops runaway work (a tiny step or min_step), and the result says it stopped there.
  std::int64_t max_steps = 10'000'000;

  /// Throws InputError "where: simulation.<field> = <value>: <constraint>" for the first
  /// violated constraint (positive, finite values; step ≤ horizon; the fixed-step count
  /// horizon/step within max_steps).
  void validate(std::string_view where) const;
};

/// When one simulated case counts as converged.
struct ConvergenceCriterion {
  double tail_fraction = 0.1;  ///< the "tail" is the last fraction of the horizon
  double tolerance = 1e-2;     ///< converged iff max ‖e‖ over the tail is below this
};

/// A Monte Carlo study: how many cases, from which seed, judged how.
struct MonteCarloSettings {
  std::int64_t cases = 20;
  std::uint64_t seed = 1;
  ConvergenceCriterion criterion;

  void validate(std::string_view where) const;
};

struct RunSettings {
  SimulationSettings simulation;
  MonteCarloSettings montecarlo;

  void validate(std::string_view where) const;
};

}  // namespace sjacert
