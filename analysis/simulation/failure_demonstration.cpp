#include "analysis/simulation/failure_demonstration.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert {

std::int64_t cases_to_demonstrate(double target, double confidence) {
  // log1p keeps ln(1 − P) accurate for a small P.
  const double n = std::log1p(-confidence) / std::log1p(-target);
  return static_cast<std::int64_t>(std::min(std::floor(n), 9e18)) + 1;
}

std::vector<std::int64_t> demonstration_rounds(std::int64_t needed) {
  std::vector<std::int64_t> rounds;
  std::int64_t n = std::min(needed, std::max<std::int64_t>(64, needed / 16));
  while (true) {
    rounds.push_back(n);
    if (n == needed) return rounds;
    n = n > needed / 2 ? needed : 2 * n;
  }
}

void FailureDemonstrationOptions::validate(const Scenario& scenario) const {
  if (!(target > 0.0 && target < 1.0)) fail_constraint("", "target", target, "must lie in (0, 1)");
  if (!(confidence > 0.0 && confidence < 1.0)) fail_constraint("", "confidence", confidence, "must lie in (0, 1)");
  const double needed = std::log1p(-confidence) / std::log1p(-target);
  if (!(needed < static_cast<double>(MonteCarloSettings::kMaxCases)))
    fail_constraint("", "target", target,
                    fmt::format("at {:g} % confidence needs about {:.3g} failure-free cases, more than the {} one run "
                                "holds: run it as shards and merge them",
                                100.0 * confidence, needed, MonteCarloSettings::kMaxCases));
  MonteCarloOptions probe = monte_carlo;
  probe.settings.cases = 1;
  probe.validate(scenario);
}

FailureDemonstration demonstrate_failure_probability(const Scenario& s, const FailureDemonstrationOptions& options) {
  options.validate(s);
  FailureDemonstration d;
  d.target = options.target;
  d.cases_needed = cases_to_demonstrate(options.target, options.confidence);
  MonteCarloOptions mo = options.monte_carlo;
  mo.settings.cases = d.cases_needed;
  std::int64_t done = 0;
  const auto progress = options.monte_carlo.progress;
  for (const std::int64_t end : demonstration_rounds(d.cases_needed)) {
    mo.range = CaseRange{done, end - done};
    if (progress) mo.progress = [&, base = done](std::int64_t k, std::int64_t) { progress(base + k, d.cases_needed); };
    MonteCarloResult round = run_monte_carlo(s, mo);
    if (d.rounds == 0) d.study = std::move(round);
    else {
      for (MonteCarloCase& c : round.cases) d.study.cases.push_back(std::move(c));
      d.study.threads_used = round.threads_used;
    }
    ++d.rounds;
    done = end;
    tally_cases(d.study);
    if (d.study.converged < d.study.total) break;
  }
  const std::int64_t failures = d.study.total - d.study.converged;
  d.bound = d.study.failure_probability({.confidence = options.confidence});
  d.status = failures == 0 && d.study.total == d.cases_needed ? DemonstrationStatus::Demonstrated
                                                               : DemonstrationStatus::FailureFound;
  d.message = d.status == DemonstrationStatus::Demonstrated
                  ? fmt::format("demonstrated: 0 failures in {} cases, failure probability <= {:.3g} < {:g} at {:g} % "
                                "confidence ({} rounds)",
                                d.study.total, d.bound.upper_bound, options.target, 100.0 * options.confidence, d.rounds)
                  : fmt::format("not demonstrated: {} failure(s) in the first {} cases (of the {} needed); "
                                "failure probability <= {:.3g} at {:g} % confidence, target {:g}",
                                failures, d.study.total, d.cases_needed, d.bound.upper_bound,
                                100.0 * options.confidence, options.target);
  return d;
}

}  // namespace sjacert
