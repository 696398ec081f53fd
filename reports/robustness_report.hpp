#pragma once
/// Renderings of `sjacert robustness`: the largest sample period and delay, text and JSON.

#include <string>

#include <nlohmann/json.hpp>

#include "reports/sampled_fields.hpp"

#include "analysis/simulation/sampled_robustness.hpp"
#include "model/scenario.hpp"

namespace sjacert {

nlohmann::json robustness_json(const Scenario& scenario, const SampledRobustnessResult& result);
/// Sampled in robustness_json: all of it (simulated cases decide every probe).
SampledFields robustness_sampled_fields();
std::string robustness_text(const Scenario& scenario, const SampledRobustnessResult& result);

}  // namespace sjacert
