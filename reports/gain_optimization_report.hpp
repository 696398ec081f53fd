#pragma once
/// Renderings of a gain optimization (analysis/optimization/gain_optimization.hpp): the before/after table,
/// JSON, the optimized gains as a TOML fragment that --config layers on top of the scenario,
/// and SVG figures.  Every number carries its guarantee: the gains are "optimized" (a local
/// optimum of a global-then-local search, no claim of global optimality), the costs "sampled"
/// (count, seed), the certificate conditions "exact" at the nominal point or "sampled" at the
/// corners, p* "verified".  Nothing here prints or writes files.

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/sampled_fields.hpp"

#include "analysis/optimization/gain_optimization.hpp"
#include "model/scenario.hpp"

namespace sjacert {

std::string gain_optimization_text(const Scenario& scenario, const GainOptimizationResult& result);

nlohmann::json gain_optimization_json(const Scenario& scenario, const GainOptimizationResult& result);
/// Sampled in gain_optimization_json: all of it (every number is a simulated cost or a minimiser
/// of one).
SampledFields gain_optimization_sampled_fields();

/// `[gains] k_s, beta, gamma` (and `[controller] epsilon_sat, allocation` when searched) with
/// the shortest decimals that read back to the same doubles, and comment lines saying where
/// they come from and what they are (optimized, not certified).
std::string gains_toml(const Scenario& scenario, const GainOptimizationResult& result);

/// (file name, SVG): validation_error.svg (‖e(t)‖ of the start's worst validation case, start
/// and best gains), validation_cases.svg (∫‖e‖² dt of every validation case, sorted, start and
/// best) and convergence.svg (best cost against evaluations).
std::vector<std::pair<std::string, std::string>> gain_optimization_figures(const Scenario& scenario,
                                                                           const GainOptimizationResult& result);

/// One line naming the search, for labels: "optimized (global CRS2 + local BOBYQA, 300 evaluations
/// of 32 training cases, seed 1; no claim of global optimality)".
std::string optimization_guarantee(const GainOptimizationResult& result);

}  // namespace sjacert
