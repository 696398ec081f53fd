#include "analysis/certificate/prepared_scenario.hpp"

#include "model/allocation.hpp"
#include "model/state_order.hpp"

namespace sjacert {

DisturbanceSamplingOptions with_gust(DisturbanceSamplingOptions o, bool on) {
  o.include_gust = on;
  return o;
}

PreparedScenario::PreparedScenario(const Scenario& scenario, const DisturbanceSamplingOptions& sampling_options,
                                   bool without_gust)
    : configured(scenario),
      order(analysis_order(scenario)),
      ordered(in_state_order(scenario)),
      K(allocation_matrix(ordered)),
      sampling(sampling_options),
      samples(sample_disturbances(ordered, sampling)),
      blocks(samples) {
  if (without_gust) {
    samples_no_gust.emplace(sample_disturbances(ordered, with_gust(sampling, false)));
    blocks_no_gust.emplace(*samples_no_gust);
  }
}

std::shared_ptr<const PreparedScenario> prepare_scenario(const Scenario& scenario,
                                                         const DisturbanceSamplingOptions& sampling,
                                                         bool without_gust) {
  return std::make_shared<const PreparedScenario>(scenario, sampling, without_gust);
}

}  // namespace sjacert
