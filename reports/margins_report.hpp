#pragma once
/// Renderings of `sjacert margins`: the classical margins of the loop's linear part, text and JSON.

#include <string>

#include <nlohmann/json.hpp>

#include "reports/sampled_fields.hpp"

#include "analysis/simulation/loop_margins.hpp"
#include "model/scenario.hpp"

namespace sjacert {

nlohmann::json margins_json(const Scenario& scenario, const LoopMarginsResult& result);
/// Sampled in margins_json: what is read off the frequency response on its grid (log-spaced
/// through the C library's exp); λ and the eigenvalues' abscissa are reproduced bit for bit.
SampledFields margins_sampled_fields();
std::string margins_text(const Scenario& scenario, const LoopMarginsResult& result);

}  // namespace sjacert
