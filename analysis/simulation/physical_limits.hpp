#pragma once
/// The peaks of simulations against the physical limits of the arrays (sja.u_limit and
/// sja.v_limit): the virtual deflection |u_i| and the voltage v_i each array can deliver.
///
/// Every simulation records the share of each limit it used, max over the arrays and the run of
/// |u_i(t)|/u_limit_i and v_i(t)/v_limit_i (SimulationSummary::u_limit_use, v_limit_use), at
/// every integration step.  Above 1 the run asked an array for more than it can give: the
/// closed loop simulated (and certified) is then not the aircraft's.  A check of a set of runs
/// is sampled: it says what these runs did, not what every parameter point does.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/scenario.hpp"

namespace sjacert {

enum class LimitsStatus {
  NotSet,    ///< the scenario sets neither limit
  Within,    ///< every run stayed within every limit that is set
  Exceeded,  ///< some run exceeded a limit
};
inline constexpr std::array<std::pair<LimitsStatus, std::string_view>, 3> kLimitsStatusNames{
    {{LimitsStatus::NotSet, "not_set"}, {LimitsStatus::Within, "within"}, {LimitsStatus::Exceeded, "exceeded"}}};
constexpr const auto& enum_names(LimitsStatus) { return kLimitsStatusNames; }

struct LimitsCheck {
  LimitsStatus status = LimitsStatus::NotSet;
  bool u_set = false, v_set = false;
  std::int64_t runs = 0;      ///< runs checked
  std::int64_t exceeded = 0;  ///< runs above 1 on some limit that is set
  double u_use = 0.0;         ///< the largest share of u_limit used by any run (0 when not set)
  double v_use = 0.0;         ///< the largest share of v_limit used
  std::int64_t u_worst = -1;  ///< the index of the run that used u_use (-1: none)
  std::int64_t v_worst = -1;
  double peak_u = 0.0;        ///< the largest |u| of any run, deg
  double peak_v = 0.0;        ///< the largest v of any run, V
  std::string message;        ///< one line, with what the check rests on
};

/// Whether one run's peaks are within the scenario's limits (true when none is set).
bool within_limits(const Scenario& scenario, const SimulationSummary& summary);

/// The check of the runs `summaries`, run k having the index indices[k] (the Monte Carlo case
/// index; indices may be empty, then k).  `what` names the runs in the message ("cases").
LimitsCheck check_limits(const Scenario& scenario, std::span<const SimulationSummary> summaries,
                         std::span<const std::int64_t> indices, std::string_view what);

/// The check of a Monte Carlo study's cases, indexed by case.
LimitsCheck check_limits(const Scenario& scenario, const MonteCarloResult& study);

}  // namespace sjacert
