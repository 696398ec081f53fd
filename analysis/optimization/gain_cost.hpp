#pragma once
/// The robust tracking cost of one controller tuning over a set of Monte Carlo cases (issue 9),
/// as defined on OptimizeSettings (model/run_settings.hpp): q-quantiles over the cases of
/// ∫‖e‖² dt, peak |u|, peak v and the time clipped by the guard (6), each relative to the start
/// gains, weighted and summed.  A pure function of a MonteCarloResult, so that the optimizer,
/// the validation and any later check compute the same number from the same simulations.
///
/// Never NaN: a case that diverged (or used up its step budget, or ran with an RK4 step outside
/// the stability region of its loop) costs failure_cost·(2 − t_end/T) in the tracking term —
/// finite, and larger the earlier it failed, so that an optimizer is led out of unstable regions.

#include <cstdint>
#include <vector>

#include "analysis/simulation/monte_carlo.hpp"
#include "model/run_settings.hpp"

namespace sjacert {

/// The q-quantile of `values` with linear interpolation between order statistics (Hyndman–Fan
/// type 7): with the sorted values v_0 ≤ … ≤ v_{N−1} and h = (N − 1)q, v_⌊h⌋ + (h − ⌊h⌋)
/// (v_⌊h⌋+1 − v_⌊h⌋); q = 1 is the maximum.  +∞ entries are allowed (a fraction weight on an
/// infinite neighbour gives +∞).  Empty input: NaN.
double quantile(std::vector<double> values, double q);

/// ∫‖e‖² dt of one simulated case over [0, t_end] (rms_error² · t_end, the summary's left
/// rectangle rule); +∞ when the simulation did not complete, or ran at an unstable RK4 step.
double tracking_integral(const SimulationResult& simulation);

/// The reference values that make the cost dimensionless: the q-quantiles of ∫‖e‖² dt, peak |u|
/// and peak v over the completed cases of the start gains; 1 (in the quantity's own units)
/// where that quantile is not a positive finite number (then `defaulted` says which).
struct CostScales {
  double tracking = 1.0;  ///< (state unit)²·s
  double peak_u = 1.0;    ///< deg
  double peak_v = 1.0;    ///< v
  std::vector<const char*> defaulted;  ///< names of the scales set to 1
};

CostScales cost_scales(const MonteCarloResult& start, const OptimizeSettings& settings);

/// The cost of one case set and the figures behind it.
struct CaseSetCost {
  double cost = 0.0;      ///< weighted sum of the four terms
  double tracking = 0.0;  ///< Q_q(per-case tracking term), dimensionless
  double effort = 0.0;    ///< Q_q(peak |u|) / u_ref
  double voltage = 0.0;   ///< Q_q(peak v) / v_ref
  double clipped = 0.0;   ///< Q_q(clipped fraction of the horizon)

  // Dimensional figures (for tables; sampled over the set).
  double tracking_integral = 0.0;        ///< Q_q(∫‖e‖² dt) (+∞ when enough cases failed)
  double worst_tracking_integral = 0.0;  ///< max over the cases
  double peak_u = 0.0;          ///< max over the cases, deg
  double peak_v = 0.0;          ///< max over the cases
  double clipped_time = 0.0;    ///< max over the cases, s
  /// The largest shares of the physical limits used (SimulationSummary::u_limit_use, v_limit_use;
  /// 0 when the limit is not set) and the cases above 1 on either.
  double u_limit_use = 0.0;
  double v_limit_use = 0.0;
  std::int64_t limits_exceeded = 0;
  double worst_tail_error = 0.0;  ///< max over the cases of max ‖e‖ on the tail (+∞ if one failed)
  std::int64_t worst_index = -1;  ///< the case with the largest ∫‖e‖² dt

  std::int64_t converged = 0;
  std::int64_t failed = 0;  ///< diverged, out of steps, or run at an unstable RK4 step
  std::int64_t unstable_step = 0;  ///< run with an RK4 step outside the stability region (counted in failed)
  std::int64_t total = 0;
  std::uint64_t seed = 0;
  double quantile = 0.0;    ///< q
  std::vector<double> integrals;  ///< ∫‖e‖² dt per case, in case order
};

/// The cost of a study with the given scales (cost_scales of the start on the training set).
CaseSetCost case_set_cost(const MonteCarloResult& study, const OptimizeSettings& settings, const CostScales& scales);

}  // namespace sjacert
