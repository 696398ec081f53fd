#pragma once
/// Renderings of the uncertainty-envelope results (analysis/box/envelope.hpp, analysis/box/design.hpp):
/// text tables, JSON and SVG figures.  Every number carries its guarantee label: "corners"
/// (exact for the minors), "optimized", "verified" (interval branch and bound; for β_required
/// rigorous over the parameter box and in time), "sampled" (count, seed).
/// Nothing here prints or writes files; the command line does.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/sampled_fields.hpp"

#include "analysis/box/certify_box.hpp"
#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// The box verdict of `sjacert certify` (analysis/box/certify_box.hpp).
using CertifyReport = BoxCertification;

/// The box verdict in the words every command uses (README "Verdicts"): "certified" when every
/// condition of Theorem 1 is proven over the box, "not_certified" when one is refuted (a proven
/// counterexample) or the controller's sign is the printed one, "undecided" otherwise.
std::string_view box_verdict(const BoxAnalysis& box);
/// One line: the verdict word in capitals and what holds, fails or is undecided.
std::string box_verdict_line(const BoxAnalysis& box);

nlohmann::json certify_json(const Scenario& scenario, const CertifyReport& report);
/// Sampled in certify_json: the β bound and what rests on it (p*_β, p*_cert and their
/// details, the β conditions).
SampledFields certify_sampled_fields();
std::string certify_text(const Scenario& scenario, const CertifyReport& report);

nlohmann::json envelope_json(const Scenario& scenario, const EnvelopeResult& result);
/// Sampled in envelope_json: the sampled fractions, the simulations and the β worst cases and
/// p*_β.
SampledFields envelope_sampled_fields();
std::string envelope_text(const Scenario& scenario, const EnvelopeResult& result);
/// (file name, SVG) pairs: worst ε vs p, β_required vs p, fractions vs p; p* and the preset's
/// box marked.
std::vector<std::pair<std::string, std::string>> envelope_figures(const Scenario& scenario,
                                                                  const EnvelopeResult& result);
/// One row per level.
std::string envelope_csv(const EnvelopeResult& result);

nlohmann::json design_json(const Scenario& scenario, const DesignResult& result);
/// Sampled in design_json: the Monte Carlo validation.
SampledFields design_sampled_fields();
std::string design_text(const Scenario& scenario, const DesignResult& result);

/// JSON of one p* result and of one worst case (shared by the three reports).
nlohmann::json p_star_json(const PStarResult& result);
nlohmann::json worst_case_json(const Scenario& scenario, const BoxWorstCase& worst);

}  // namespace sjacert
