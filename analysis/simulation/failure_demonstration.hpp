#pragma once
/// A reliability demonstration: a Monte Carlo study run in rounds until its one-sided
/// Clopper–Pearson bound on the failure probability (analysis/simulation/failure_probability.hpp) is
/// below a target, or a failure is found.
///
/// With no failure in N cases the bound is 1 − α^{1/N}, below the target P exactly when
/// N > ln α / ln(1 − P); the demonstration needs N* = ⌊ln α / ln(1 − P)⌋ + 1 failure-free cases
/// (the rule of three: about 3/P at 95 %).  Rounds grow geometrically (1/16 of N*, at least 64
/// cases, doubling) so that a failure stops the study early; round r runs cases
/// [N_{r−1}, N_r) of the same study, so the cases are those of a plain run of N_r cases, bit
/// for bit, whatever the rounds, threads or ranks.  A case fails when it does not converge.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "analysis/simulation/failure_probability.hpp"
#include "analysis/simulation/monte_carlo.hpp"

namespace sjacert {

struct FailureDemonstrationOptions {
  MonteCarloOptions monte_carlo;  ///< settings.cases is ignored: the rounds decide it
  double target = 1e-3;           ///< P: the failure probability to demonstrate
  double confidence = 0.95;       ///< 1 − α of the bound

  /// Throws InputError for a target or confidence outside (0, 1), or a demonstration that
  /// needs more cases than one run holds (MonteCarloSettings::kMaxCases).
  void validate(const Scenario& scenario) const;
};

enum class DemonstrationStatus {
  Demonstrated,  ///< N* cases, none failed: the bound is below the target
  FailureFound,  ///< a case failed before N* were run (the study stops at the round's end)
};
inline constexpr std::array<std::pair<DemonstrationStatus, std::string_view>, 2> kDemonstrationStatusNames{
    {{DemonstrationStatus::Demonstrated, "demonstrated"}, {DemonstrationStatus::FailureFound, "failure_found"}}};
constexpr const auto& enum_names(DemonstrationStatus) { return kDemonstrationStatusNames; }

struct FailureDemonstration {
  DemonstrationStatus status = DemonstrationStatus::FailureFound;
  std::string message;
  MonteCarloResult study;       ///< every case run (cases 0 .. study.total − 1)
  FailureProbability bound;     ///< of the cases run, at the confidence asked for
  std::int64_t cases_needed = 0;  ///< N*
  std::int64_t rounds = 0;
  double target = 0.0;
};

/// The failure-free cases needed: N* = ⌊ln(1 − confidence) / ln(1 − target)⌋ + 1.
std::int64_t cases_to_demonstrate(double target, double confidence);

/// The round boundaries N_1 < N_2 < … = N* (see above).
std::vector<std::int64_t> demonstration_rounds(std::int64_t cases_needed);

/// Runs the rounds.  `options.monte_carlo.progress` is called per case with (cases done, N*).
FailureDemonstration demonstrate_failure_probability(const Scenario& scenario,
                                                     const FailureDemonstrationOptions& options);

}  // namespace sjacert
