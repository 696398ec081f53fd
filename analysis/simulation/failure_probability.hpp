#pragma once
/// An upper confidence bound on the failure probability of a sampled study (Monte Carlo):
/// k failures in N independent cases.
///
/// One-sided Clopper–Pearson (exact binomial) bound at confidence 1 − α: the largest p whose
/// binomial distribution still makes at most k failures at least as likely as α,
///     p_U = sup { p : P(X ≤ k | N, p) ≥ α },   X ~ Binomial(N, p),
/// equivalently p_U = the (1 − α) quantile of Beta(k + 1, N − k), and p_U = 1 when k = N.
/// With no failures it has the closed form p_U = 1 − α^{1/N} (20 of 20 converged: 13.9 % at
/// 95 %).  The bound is conservative (coverage ≥ 1 − α for every p) and says nothing about
/// parameter points the study did not draw from: it is sampled evidence, never a proof.
///
/// Computation.  P(X ≤ k) = I_{1−p}(N − k, k + 1), the regularized incomplete beta function,
/// evaluated by its continued fraction (modified Lentz; about 1e-15 relative), decreases
/// strictly in p; p_U is found by bisection on [0, 1] down to adjacent doubles, so it is
/// deterministic and needs no starting point.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace sjacert {

struct FailureProbabilityOptions {
  /// 1 − α of the one-sided bound; 95 % is the convention of reliability demonstrations.
  double confidence = 0.95;

  /// Throws InputError "confidence = <value>: must lie in (0, 1)".
  void validate() const;
};

enum class FailureBoundStatus {
  Bounded,   ///< N > 0: upper_bound is the Clopper–Pearson bound
  NoTrials,  ///< N = 0: nothing was sampled, the bound is the trivial 1
};
inline constexpr std::array<std::pair<FailureBoundStatus, std::string_view>, 2> kFailureBoundStatusNames{
    {{FailureBoundStatus::Bounded, "bounded"}, {FailureBoundStatus::NoTrials, "no_trials"}}};
constexpr const auto& enum_names(FailureBoundStatus) { return kFailureBoundStatusNames; }

struct FailureProbability {
  FailureBoundStatus status = FailureBoundStatus::NoTrials;
  std::string message;          ///< "0 of 20 cases failed; failure probability <= 13.9 % ..."
  std::int64_t failures = 0;    ///< k
  std::int64_t trials = 0;      ///< N
  double confidence = 0.95;     ///< 1 − α
  double observed = 0.0;        ///< k / N (0 when N = 0)
  double upper_bound = 1.0;     ///< p_U
};

/// The one-sided Clopper–Pearson upper bound for `failures` out of `trials`.  Throws
/// InputError for negative counts, failures > trials, or an invalid confidence.
FailureProbability failure_probability_bound(std::int64_t failures, std::int64_t trials,
                                             const FailureProbabilityOptions& options = {});

/// P(X ≤ k) for X ~ Binomial(N, p), through the regularized incomplete beta function
/// (exposed for tests; 0 ≤ k ≤ N, 0 ≤ p ≤ 1).
double binomial_cdf(std::int64_t k, std::int64_t trials, double p);

}  // namespace sjacert
