#pragma once
/// Renderings of `sjacert falsify`: the text summary, the JSON document and the TOML layer of
/// the worst case found (its replay).  Nothing here prints or writes files; the command line does.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "reports/sampled_fields.hpp"

#include "analysis/optimization/falsification.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// The TOML layer that makes the searched configuration the worst case: [sja] theta1 and
/// theta2, and [gust], [initial] and [reference] when they were searched.
std::string falsify_worst_layer(const Scenario& searched, const FalsifyResult& result);

/// `replay`: the command that replays the worst case (the configuration options of the search
/// and --config of the layer).
nlohmann::json falsify_json(const Scenario& searched, const FalsifyOptions& options, const FalsifyResult& result,
                            std::string_view replay);
/// Sampled in falsify_json: all of it (every number is a simulated measure, a point a search
/// chose or the worst case's simulation).
SampledFields falsify_sampled_fields();
std::string falsify_text(const Scenario& searched, const FalsifyOptions& options, const FalsifyResult& result,
                         std::string_view replay);

}  // namespace sjacert
