#pragma once
/// What every certification of one scenario shares, built once (the model half of a model/data
/// split): the scenario as configured and in its state order, the allocation K, the N_d samples
/// (with the gust, and without it when asked) and their ζ blocks.  The evaluators of the point
/// conditions (Certifier, PointCertifier) and of the box (EnvelopeAnalyzer) are views of one: each
/// keeps it alive and makes its own workspaces per call, so several of them, on several threads,
/// share one set of samples.

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "analysis/certificate/disturbance_sampling.hpp"
#include "analysis/certificate/zeta.hpp"
#include "model/scenario.hpp"

namespace sjacert {

struct PreparedScenario {
  /// Builds everything from `scenario`: in_state_order(scenario), allocation_matrix of it, the
  /// samples of `sampling` and, with `without_gust`, those of `sampling` with the gust off.
  /// Throws InputError as those do (a rank-deficient B̂, a sampling window too large).
  PreparedScenario(const Scenario& scenario, const DisturbanceSamplingOptions& sampling, bool without_gust);
  PreparedScenario(const PreparedScenario&) = delete;
  PreparedScenario& operator=(const PreparedScenario&) = delete;

  Scenario configured;     ///< as given (what the simulations run)
  std::vector<int> order;  ///< the configured state order (analysis_order)
  Scenario ordered;        ///< in its state order (what is analysed)
  Eigen::MatrixXd K;       ///< the allocation, in the state order
  DisturbanceSamplingOptions sampling;
  DisturbanceSamples samples;  ///< of `sampling`
  ZetaBlocks blocks;           ///< of `samples`
  std::optional<DisturbanceSamples> samples_no_gust;  ///< with without_gust
  std::optional<ZetaBlocks> blocks_no_gust;
};

/// `o` with the gust on or off (include_gust).
DisturbanceSamplingOptions with_gust(DisturbanceSamplingOptions o, bool on);

/// A shared PreparedScenario (see above).
std::shared_ptr<const PreparedScenario> prepare_scenario(const Scenario& scenario,
                                                         const DisturbanceSamplingOptions& sampling = {},
                                                         bool without_gust = false);

}  // namespace sjacert
