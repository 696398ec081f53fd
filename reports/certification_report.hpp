#pragma once
/// Renderings of a CertificationResult: a readable text report and the JSON document of
/// `sjacert analyze --json`.  Every condition carries its value, pass/fail, margin and the kind
/// of guarantee behind the number.  Nothing here prints.

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/sampled_fields.hpp"

#include "analysis/certificate/certification.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Scenario-specific caveats (e.g. the suspected misprint of B[3][3] in the bantam preset).
std::vector<std::string> certification_warnings(const Scenario& scenario);

/// The kind of guarantee behind ζ (sampled grid, exact amplitude, tail bound), one sentence.
std::string zeta_guarantee(const CertificationResult& result, const ZetaBound& zeta);

/// JSON: {"decomposition": {...}, "dominance": {...}, "beta": {...}, "ks": {...}, "certified", ...}
/// with matrices as arrays of rows and non-finite numbers as null.
/// The point verdict in the words every command uses (README "Verdicts"): "certified" (every
/// condition of Theorem 1 holds at the point), "undecided" (only (33) fails, and β_min lies
/// between the proven lower and upper bounds of β_required), "not_certified" otherwise.
std::string_view point_verdict(const CertificationResult& result);

nlohmann::json certification_json(const Scenario& scenario, const CertificationResult& result);
/// Sampled in certification_json: the β bound (33), which rests on ζ's time samples.
SampledFields certification_sampled_fields();

/// Readable report: matrices, then each condition with value, pass/fail, margin, guarantee.
std::string certification_text(const Scenario& scenario, const CertificationResult& result);

}  // namespace sjacert
