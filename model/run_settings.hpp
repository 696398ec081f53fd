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
#include <vector>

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

/// The attraction-region study ([region], analysis/region_sweep.hpp): an optional
/// state-dependent disturbance bound for the Lyapunov argument, and how the simulated basin
/// and the parameter box are searched.
struct RegionSettings {
  /// Coefficients c0, c1, ... of ρ_f(s) = Σ_k c_k s^k, a bound ‖ḟ(x,t) − ḟ(x_m,t)‖ ≤ ρ_f(‖z‖)‖z‖
  /// of a disturbance that depends on the state (nonnegative, so ρ_f is nondecreasing).  The
  /// paper's gust depends on t only: ρ_f = 0.
  std::vector<double> rho_f{0.0};
  int directions = 16;               ///< basin search directions: the ± axes, then random ones
  std::uint64_t seed = 1;            ///< random direction k and box sample k use stream (seed, k)
  double relative_tolerance = 0.02;  ///< basin bisection stops at (upper − lower) ≤ this·upper
  double initial_radius = 0.1;       ///< first ‖e(0)‖ tried along a direction (state units)
  double max_radius = 1e3;           ///< search limit of the basin along a direction
  int box_samples = 256;             ///< uniform points of the parameter box beside its vertices
  /// RK4 steps one basin simulation may take.  At large k_s the stable step is small; a scale
  /// whose stable step needs more steps over the horizon is not simulated (and says so).
  std::int64_t max_run_steps = 40'000;

  void validate(std::string_view where) const;
};

struct RunSettings {
  SimulationSettings simulation;
  MonteCarloSettings montecarlo;
  RegionSettings region;

  void validate(std::string_view where) const;
};

}  // namespace sjacert
