#pragma once
/// Renderings of a CertificationResult: a readable text report and the JSON document of
/// `sjacert analyze --json`.  Every condition carries its value, pass/fail, margin and the kind
/// of guarantee behind the number.  Nothing here prints.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/certification.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Scenario-specific caveats (e.g. the suspected misprint of B[3][3] in the bantam preset).
std::vector<std::string> certification_warnings(const Scenario& scenario);

/// The kind of guarantee behind ζ (sampled grid, exact amplitude, tail bound), one sentence.
std::string zeta_guarantee(const CertificationResult& result, const ZetaBound& zeta);

/// JSON: {"decomposition": {...}, "dominance": {...}, "beta": {...}, "ks": {...}, "certified", ...}
/// with matrices as arrays of rows and non-finite numbers as null.
nlohmann::json certification_json(const Scenario& scenario, const CertificationResult& result);

/// Readable report: matrices, then each condition with value, pass/fail, margin, guarantee.
std::string certification_text(const Scenario& scenario, const CertificationResult& result);

}  // namespace sjacert
