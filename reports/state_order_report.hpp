#pragma once
/// How a report names the state order its certificate is stated in (controller.state_order,
/// model/state_order.hpp).  Without a state order (or with the identity) nothing is added, so
/// the reports of such scenarios are what they were before the key existed.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "model/scenario.hpp"

namespace sjacert {

/// "<indent>state order: 2, 0, 1 (controller.state_order: ...)\n", or "" without a state order.
std::string state_order_line(const Scenario& scenario, std::string_view indent = "");

/// Sets j["state_order"] to the scenario's state order when it has one.
void add_state_order(nlohmann::json& j, const Scenario& scenario);

}  // namespace sjacert
