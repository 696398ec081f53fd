#pragma once
/// The worst case found by search (`sjacert falsify`): an adversarial search, NLopt's global
/// CRS2 then a BOBYQA polish (solvers/global_minimize.hpp), over the true SJA parameters in the
/// box, the gust (onset, amplitude up to a factor of U_ds, gradient distance), the initial
/// error within a box around x0 and the reference amplitude, that maximises one measure of a
/// simulated run.  Every evaluation is one simulation with the configured integration.
///
/// A search finds cases; it proves nothing.  The value is a lower bound on the worst case over
/// the searched set (label "optimized": local search from a global start, no optimality
/// guarantee), to be compared with a Monte Carlo study's worst (a sample of the θ box alone).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/configuration.hpp"
#include "model/scenario.hpp"

namespace sjacert {

enum class FalsifyMeasure { TailError, TrackingIntegral, PeakU, PeakV, ClippedTime };
inline constexpr std::array<std::pair<FalsifyMeasure, std::string_view>, 5> kFalsifyMeasureNames{
    {{FalsifyMeasure::TailError, "tail_error"},
     {FalsifyMeasure::TrackingIntegral, "tracking_integral"},
     {FalsifyMeasure::PeakU, "peak_u"},
     {FalsifyMeasure::PeakV, "peak_v"},
     {FalsifyMeasure::ClippedTime, "clipped_time"}}};
constexpr const auto& enum_names(FalsifyMeasure) { return kFalsifyMeasureNames; }

/// The measure of one run: max ‖e‖ over the tail, ∫‖e‖² dt, peak |u| (deg), peak v, or the
/// time the guard (6) clipped (s).  A run that did not complete has +∞ tail error and ∫‖e‖² dt.
double run_measure(FalsifyMeasure measure, const SimulationResult& run);

struct FalsifyOptions {
  FalsifyMeasure measure = FalsifyMeasure::TailError;
  int budget = 200;              ///< simulations of the search, at least 3
  std::uint64_t seed = 1;        ///< NLopt's generator (CRS2)
  std::optional<DeviationBox> box;  ///< the θ box searched; nullopt: the scenario's
  /// The gust (when the scenario has one): onset in [0, T/2], amplitude in [0, gust_factor·U_ds],
  /// gradient distance in [H/2, 2H].  0 keeps the configured gust.
  double gust_factor = 1.5;
  /// Half-width of the box of initial errors x0 + d, |d_i| ≤ initial_error (state units); 0:
  /// the configured x0.
  double initial_error = 0.0;
  /// The reference amplitude within [1 − a, 1 + a] times the configured one; 0: as configured.
  double reference_factor = 0.0;
  SimulationSettings simulation;   ///< how every run is integrated
  double tail_fraction = 0.1;      ///< the tail of the tail error
  /// Throws InputError naming the option.
  void validate(const Scenario& scenario) const;
};

/// The options of a configuration's run settings (integration, the Monte Carlo tail, seed).
FalsifyOptions falsify_options(const RunSettings& run);

/// One searched variable and its value at the worst case.
struct FalsifyVariable {
  std::string name;   ///< "theta1_ratio[2]", "gust.onset", "x0[1]", ...
  double lower = 0.0, upper = 0.0;
  double value = 0.0;
};

struct FalsifyResult {
  FalsifyMeasure measure = FalsifyMeasure::TailError;
  double value = 0.0;           ///< the measure of the worst case found
  double nominal_value = 0.0;   ///< the measure at the configured scenario (θ = θ̂), the first point
  int simulations = 0;          ///< simulations of the search (the nominal one included)
  std::vector<FalsifyVariable> variables;
  bool gust_searched = false, initial_searched = false, reference_searched = false;
  int unstable_runs = 0;        ///< runs at an RK4 step outside the stability region (no credit)
  Scenario worst;               ///< the scenario of the worst case (θ, gust, x0, reference set)
  SimulationResult worst_run;   ///< its simulation, with the time series
  bool worst_converged = false; ///< the worst case converges by the Monte Carlo criterion
  std::string search_status;    ///< NLopt's outcome
  std::vector<double> history;  ///< the best value after each simulation
  std::string guarantee;
  std::string message;
};

FalsifyResult falsify(const Scenario& scenario, const FalsifyOptions& options,
                      const ConvergenceCriterion& criterion);

}  // namespace sjacert
