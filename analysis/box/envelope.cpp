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
    : EnvelopeAnalyzer(prepare_scenario(scenario, sampling)) {}

EnvelopeAnalyzer::EnvelopeAnalyzer(std::shared_ptr<const PreparedScenario> prepared)
    : prepared_(std::move(prepared)),
      configured_(prepared_->configured),
      scenario_(prepared_->ordered),
      K_(prepared_->K),
      samples_(prepared_->samples),
      zeta_blocks_(prepared_->blocks) {
  require_box_analysis_size(configured_);
  beta_min_ = configured_.gains.beta.size() ? configured_.gains.beta.minCoeff() : 0.0;
}

}  // namespace sjacert
