#include "analysis/box/envelope.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "model/allocation.hpp"
#include "model/input_error.hpp"
#include "model/state_order.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/interval_ldu.hpp"

namespace sjacert {

void require_box_analysis_size(const Scenario& scenario) {
  if (scenario.n() > kMaxIntervalStates || scenario.m() > kMaxIntervalParameters || scenario.m() > kMaxBranchDimension)
    throw InputError(scenario.source + ": plant.B",
                     fmt::format("{} states and {} arrays: the rigorous box analysis supports n <= {} states and m <= {} "
                                 "arrays",
                                 scenario.n(), scenario.m(), kMaxIntervalStates,
                                 std::min(kMaxIntervalParameters, kMaxBranchDimension)));
}

EnvelopeAnalyzer::EnvelopeAnalyzer(const Scenario& scenario, const DisturbanceSamplingOptions& sampling)
    : configured_(scenario),
      scenario_(in_state_order(scenario)),
      K_(allocation_matrix(scenario_)),
      samples_(sample_disturbances(scenario_, sampling)),
      zeta_blocks_(samples_) {
  require_box_analysis_size(scenario);
  beta_min_ = scenario.gains.beta.size() ? scenario.gains.beta.minCoeff() : 0.0;
}

}  // namespace sjacert
