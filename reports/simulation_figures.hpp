#pragma once
/// SVG figures of simulations in the layout of the paper's Figures 2–9.
///
/// A study of up to MonteCarloFigureOptions::trace_limit cases draws every trace, as the paper
/// does; a larger one draws, per signal, the median, the 5–95 % band and the min–max band of
/// the cases that completed, plus the cases with the largest tail error and every diverged case
/// (up to a few) on top, so that a figure stays small and readable for any number of cases.
/// A diverged trace ends with a note "case k diverged at t = …"; the voltage figures mark the
/// guard limit θ̂1_i/ε_sat of each array (the largest v the guard (6) lets through).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// (file name, SVG text) pairs.
using Figures = std::vector<std::pair<std::string, std::string>>;

struct MonteCarloFigureOptions {
  /// Up to this many cases every trace is drawn; above it, percentile bands.  A few dozen
  /// traces are what a reader can still tell apart.
  std::int64_t trace_limit = 40;
  int worst_cases = 3;      ///< band mode: the cases with the largest tail error drawn on top
  int diverged_notes = 4;   ///< diverged traces drawn (band mode) or annotated (trace mode)
};

/// Fig. 2: the SJA curve u(v) of array `array` for the nominal θ1 and θ1·(1 ± d) where d is
/// the scenario's θ1 deviation bound.
std::string sja_curve_figure(const Scenario& scenario, int array = 0);

/// Fig. 3: the vertical gust velocity (U_ds/2)(1 − cos(π s/H)) over time.
std::string gust_figure(const Scenario& scenario, double horizon);

/// Figs. 2–9 for one simulation.
Figures simulation_figures(const Scenario& scenario, const SimulationResult& result);

/// Figs. 2–9 for a Monte Carlo study (cases with a recorded series): every trace or bands
/// (see the file comment) in Figs. 4–8, case 0 in Fig. 9.
Figures monte_carlo_figures(const Scenario& scenario, const MonteCarloResult& result,
                            const MonteCarloFigureOptions& options = {});

/// The data of the band figures: one row per recorded time, for ||e||, each e_i, u_j and v_j the
/// min, 5 %, median, 95 % and max over the completed cases (linear interpolation between
/// order statistics).  Empty when no case has a recorded series.
std::string monte_carlo_bands_csv(const MonteCarloResult& result);

}  // namespace sjacert
