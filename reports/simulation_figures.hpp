#pragma once
/// SVG figures of simulations in the layout of the paper's Figures 2–9.

#include <string>
#include <utility>
#include <vector>

#include "analysis/monte_carlo.hpp"
#include "analysis/simulation.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// (file name, SVG text) pairs.
using Figures = std::vector<std::pair<std::string, std::string>>;

/// Fig. 2: the SJA curve u(v) of array `array` for the nominal θ1 and θ1·(1 ± d) where d is
/// the scenario's θ1 deviation bound.
std::string sja_curve_figure(const Scenario& scenario, int array = 0);

/// Fig. 3: the vertical gust velocity (U_ds/2)(1 − cos(π s/H)) over time.
std::string gust_figure(const Scenario& scenario, double horizon);

/// Figs. 2–9 for one simulation.
Figures simulation_figures(const Scenario& scenario, const SimulationResult& result);

/// Figs. 2–9 for a Monte Carlo study: every case overlaid (Figs. 4–8), case 0 in Fig. 9.
Figures monte_carlo_figures(const Scenario& scenario, const MonteCarloResult& result);

}  // namespace sjacert
