#include "reports/state_order_report.hpp"

#include <fmt/format.h>

#include "model/state_order.hpp"

namespace sjacert {

std::string state_order_line(const Scenario& s, std::string_view indent) {
  if (!has_state_order(s)) return "";
  return fmt::format("{}state order: {} (controller.state_order: analysis state i is state order[i]; the S*T "
                     "factorization and everything computed from it are in this order)\n",
                     indent, fmt::join(*s.controller.state_order, ", "));
}

void add_state_order(nlohmann::json& j, const Scenario& s) {
  if (has_state_order(s)) j["state_order"] = *s.controller.state_order;
}

}  // namespace sjacert
