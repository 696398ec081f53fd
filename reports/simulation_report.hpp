#pragma once
/// Renderings of simulation and Monte Carlo results: text tables, JSON and CSV.
/// Nothing here prints or writes files; the command line does.

#include <functional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "reports/sampled_fields.hpp"

#include "analysis/simulation/failure_probability.hpp"
#include "analysis/simulation/failure_demonstration.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/physical_limits.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/scenario.hpp"

namespace sjacert {

nlohmann::json simulation_json(const Scenario& scenario, const SimulationResult& result);
std::string simulation_text(const Scenario& scenario, const SimulationResult& result);

nlohmann::json monte_carlo_json(const Scenario& scenario, const MonteCarloResult& result);
/// Sampled in monte_carlo_json: all of it.
SampledFields monte_carlo_sampled_fields();
/// monte_carlo_json without "cases", and one case's entry of "cases".
nlohmann::json monte_carlo_summary_json(const Scenario& scenario, const MonteCarloResult& result);
nlohmann::json monte_carlo_case_json(const Scenario& scenario, const MonteCarloResult& result, const MonteCarloCase& c);
/// JSON Lines, written line by line to `line` (no document of every case is built): first the
/// study (monte_carlo_summary_json with header_extra's keys and "case_lines", the number of
/// lines that follow), then one line per case (monte_carlo_case_json), in case order.
void write_monte_carlo_jsonl(const Scenario& scenario, const MonteCarloResult& result,
                             const nlohmann::json& header_extra, const std::function<void(const std::string&)>& line);
/// `replay_options`: the configuration options that the printed replay command of the worst
/// case repeats (" --preset bantam --config my.toml", as the study was given them), so that the
/// command reproduces the case.
std::string monte_carlo_text(const Scenario& scenario, const MonteCarloResult& result,
                             std::string_view replay_options = {});

/// A check of peaks against the physical limits (status, shares used, worst runs, guarantee).
nlohmann::json limits_json(const LimitsCheck& check);

/// One CSV table of a time series: t, x_i, xm_i, e_i, u_d_j, u_j, v_j, f_i, clipped_j.
std::string time_series_csv(const TimeSeries& series);

/// One row per Monte Carlo case with its drawn parameters and summary.
std::string monte_carlo_cases_csv(const MonteCarloResult& result);
/// Its header line and one case's row (for writing it row by row).
std::string monte_carlo_cases_csv_header(const MonteCarloResult& result);
std::string monte_carlo_case_csv_row(const MonteCarloResult& result, const MonteCarloCase& c);

/// {"failures", "trials", "observed", "confidence", "upper_bound", "method", "guarantee", "message"}.
nlohmann::json failure_probability_json(const MonteCarloResult& result);
/// The verdict of `montecarlo --target-pfail` (the cases themselves are in monte_carlo_json).
nlohmann::json failure_demonstration_json(const FailureDemonstration& demonstration);

/// A sentence stating the convergence criterion and the kind of guarantee (sampled).
std::string monte_carlo_guarantee(const MonteCarloResult& result);

}  // namespace sjacert
