#pragma once
/// Renderings of `sjacert margins`: the classical margins of the loop's linear part, text and JSON.

#include <string>

#include <nlohmann/json.hpp>

#include "analysis/simulation/loop_margins.hpp"
#include "model/scenario.hpp"

namespace sjacert {

nlohmann::json margins_json(const Scenario& scenario, const LoopMarginsResult& result);
std::string margins_text(const Scenario& scenario, const LoopMarginsResult& result);

}  // namespace sjacert
