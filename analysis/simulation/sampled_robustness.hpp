#pragma once
/// How slow and how late the flight computer may be (`sjacert robustness`): the largest sample
/// period and the largest transport delay (analysis/simulation/sampled_data.hpp) at which every
/// case of a small Monte Carlo set still converges.
///
/// Each search holds the other setting at its configured value.  It starts at the RK4 step and
/// doubles until a case fails (or the search limit is reached), then bisects between the last
/// value at which every case converged and the first at which one did not.  The result is
/// sampled twice over: over the cases (count and seed), and over the values probed.  It assumes
/// that convergence is monotone in the searched value; a window of failure below the reported
/// value, between two probes, is not looked for.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "analysis/simulation/monte_carlo.hpp"
#include "model/scenario.hpp"

namespace sjacert {

struct SampledRobustnessOptions {
  /// The cases (settings.cases is replaced by `cases`), seed, criterion and integration.
  MonteCarloOptions monte_carlo;
  std::int64_t cases = 20;
  double period_limit = 0.0;  ///< the search's upper end for the sample period, s; 0: the horizon / 10
  double delay_limit = 0.0;   ///< for the delay, s; 0: the horizon / 10
  int bisections = 10;        ///< after the bracket: the value is within 2⁻ᵇ of the bracket

  /// Throws InputError naming the option for the first violated constraint.
  void validate(const Scenario& scenario) const;
};

/// One probe: every case simulated at one value.
struct RobustnessProbe {
  std::string parameter;       ///< "sample_period" or "delay"
  double value = 0.0;          ///< s
  std::int64_t converged = 0;  ///< of `cases`
  std::int64_t cases = 0;
  bool all() const { return converged == cases; }
};

/// The search over one setting.
struct RobustnessSearch {
  std::string parameter;
  /// The largest value probed at which every case converged (0 when even the smallest probe
  /// failed and the value with the setting at 0 is the only one that passed; NaN when no value
  /// passed, not even 0).
  double largest_passing = 0.0;
  /// The smallest value probed at which some case did not converge (NaN: none up to the limit,
  /// and largest_passing is the limit, a lower bound only).
  double smallest_failing = 0.0;
  double limit = 0.0;
  /// sampled_spectral_radius of the linear part at θ̂ at largest_passing (NaN when not
  /// computed): at or above 1 the linear part is unstable there, and the cases converged over the
  /// horizon only, from a small start.
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();
  bool bracketed() const;
};

struct SampledRobustnessResult {
  RobustnessSearch period;  ///< the sample period, the delay as configured
  RobustnessSearch delay;   ///< the delay, the sample period as configured
  double configured_sample_period = 0.0;
  double configured_delay = 0.0;
  std::int64_t configured_converged = 0;  ///< cases converging with the configured implementation
  std::int64_t cases = 0;
  std::uint64_t seed = 0;
  std::vector<RobustnessProbe> probes;  ///< in the order run
  std::string guarantee;
  bool configured_converges() const { return configured_converged == cases; }
};

SampledRobustnessResult sampled_robustness(const Scenario& scenario, const SampledRobustnessOptions& options);

}  // namespace sjacert
