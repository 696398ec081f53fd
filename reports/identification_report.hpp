#pragma once
/// Renderings of an identification (analysis/identification/identification.hpp): text, JSON, the box as a
/// TOML fragment, and SVG figures.  Every number is labelled with its guarantee: the estimates
/// are optimized (least squares), the intervals are confidence intervals at the stated level
/// under the stated assumptions.  Nothing here prints or writes files.

#include <string>

#include <nlohmann/json.hpp>

#include "analysis/identification/identification.hpp"
#include "analysis/identification/identified_box.hpp"
#include "model/bench_data.hpp"
#include "model/scenario.hpp"
#include "reports/simulation_figures.hpp"

namespace sjacert {

/// What the estimates are, and the confidence and assumptions of the intervals, in sentences.
struct IdentificationGuarantee {
  std::string estimates;
  std::string intervals;
};
IdentificationGuarantee identification_guarantee(const IdentificationResult& result);

/// A null direction as text, e.g. "+0.707 theta2[1] -0.707 theta2[3]" (relative units,
/// components below 0.01 left out).
std::string null_direction_text(const NullDirection& direction);

/// JSON: {"arrays": [{"index", "theta1", "theta2", "theta1_std", "theta2_std", "correlation",
/// "theta1_interval", "theta2_interval", "outliers", ...}], "rms_residual", "level",
/// "solver": {"termination", "iterations", ...}, "identifiable", "null_space", "guarantee", ...}
nlohmann::json identification_json(const IdentificationResult& result);

/// A readable report: the table of estimates, identifiability, solver, guarantee.
std::string identification_text(const IdentificationResult& result);

/// The box as a TOML fragment for `--config`: [sja] theta1_hat, theta2_hat and [uncertainty]
/// source, theta{1,2}_deviation_{minus,plus}, numbers at full precision.
std::string identified_box_toml(const IdentifiedBox& box);

/// Bench: per array the data, the fitted curve u(v) and the curves at the interval ends (like
/// the paper's Fig. 2), identify_array<j>.svg.
Figures bench_identification_figures(const IdentificationResult& result, const BenchData& data);

/// Flight log: the recorded state against the fitted model (identify_state_x<i>.svg) and the
/// fitted SJA curves over the recorded voltages (identify_array<j>.svg).
Figures flight_identification_figures(const IdentificationResult& result, const Scenario& scenario);

}  // namespace sjacert
