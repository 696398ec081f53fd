#pragma once
/// Renderings of the attraction-region sweep (analysis/region/region_sweep.hpp): a text table, JSON,
/// CSV and SVG figures.  Every number carries its guarantee: "certified" (the Lyapunov
/// argument with the guard, exact for V(0) over the ball; ζ by proven bounds in time), "sampled" (the
/// box: vertices and uniform points with the seed; the basin: directions, seed, bisection
/// tolerance and the Monte Carlo criterion), "exact" (the scaling windows of the tests).
/// Nothing here prints or writes files; the command line does.

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/sampled_fields.hpp"

#include "analysis/region/region_sweep.hpp"
#include "model/scenario.hpp"

namespace sjacert {

nlohmann::json region_json(const Scenario& scenario, const RegionSweepResult& result);
/// Sampled in region_json: what rests on ζ (β_required and the margin's β), on the guard's
/// signal bound (the sine reference and the gust go through the C library) or on the basin
/// simulations; S, T, ε, ρ2, the (46) and W margins, the scales and the exact scaling windows
/// are reproduced bit for bit.
SampledFields region_sampled_fields();
std::string region_text(const Scenario& scenario, const RegionSweepResult& result);
/// One row per scale.
std::string region_csv(const RegionSweepResult& result);
/// (file name, SVG): radii against c (log-log, the c where each test starts to pass marked)
/// and the per-direction basin radii against c.
std::vector<std::pair<std::string, std::string>> region_figures(const Scenario& scenario,
                                                                const RegionSweepResult& result);

}  // namespace sjacert
