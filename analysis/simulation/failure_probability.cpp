#include "analysis/simulation/failure_probability.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

/// log(1/B(a, b)) for positive integers a, b: 1/B(a, b) = (a + b − 1)·C(a + b − 2, a − 1).
/// The binomial coefficient is summed term by term over the smaller index with log1p, so the
/// result is accurate to a few ulps times √terms; lgamma differences would lose about
/// log10(N) digits for large N (1 − α^{1/N} needs the front factor to full precision).
double log_inverse_beta(double a, double b) {
  const double n = a + b - 2.0;
  const double r = std::min(a, b) - 1.0;
  double log_choose = 0.0;
  for (double i = 1.0; i <= r; i += 1.0) log_choose += std::log1p((n - r) / i);
  return std::log(a + b - 1.0) + log_choose;
}

/// The continued fraction of I_x(a, b) (modified Lentz), valid for x < (a + 1)/(a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  // The fraction converges in O(√max(a, b)) terms; the cap leaves a wide margin.
  const int max_terms = 200 + static_cast<int>(20.0 * std::sqrt(a + b));
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= max_terms; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1.0) <= kEps) break;
  }
  return h;
}

/// I_x(a, b) for positive integers a, b, with y = 1 − x given separately (for x = 1 − p the
/// difference 1 − x would lose the relative precision of a small p) and log(1/B(a, b))
/// precomputed.
double regularized_beta(double a, double b, double x, double y, double log_inv_beta) {
  if (x <= 0.0) return 0.0;
  if (y <= 0.0) return 1.0;
  // log x and log y from whichever of x, y is small (log1p of the other is then exact).
  const double log_x = x > 0.5 ? std::log1p(-y) : std::log(x);
  const double log_y = y > 0.5 ? std::log1p(-x) : std::log(y);
  const double log_front = log_inv_beta + a * log_x + b * log_y;
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_front) * beta_continued_fraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * beta_continued_fraction(b, a, y) / b;
}

/// P(X ≤ k | p) = I_{1−p}(N − k, k + 1) with a = N − k, b = k + 1.
double binomial_cdf_beta(double a, double b, double p, double log_inv_beta) {
  return regularized_beta(a, b, 1.0 - p, p, log_inv_beta);
}

std::string percent(double p) { return fmt::format("{:.3g} %", 100.0 * p); }

}  // namespace

void FailureProbabilityOptions::validate() const {
  if (!(confidence > 0.0 && confidence < 1.0)) fail_constraint("", "confidence", confidence, "must lie in (0, 1)");
}

double binomial_cdf(std::int64_t k, std::int64_t trials, double p) {
  assert(trials >= 0 && k >= 0 && k <= trials && p >= 0.0 && p <= 1.0);
  if (k >= trials) return 1.0;
  // P(X ≤ k) = I_{1−p}(N − k, k + 1).
  const double a = static_cast<double>(trials - k), b = static_cast<double>(k + 1);
  return binomial_cdf_beta(a, b, p, log_inverse_beta(a, b));
}

FailureProbability failure_probability_bound(std::int64_t failures, std::int64_t trials,
                                             const FailureProbabilityOptions& options) {
  options.validate();
  if (trials < 0) fail_constraint("", "trials", static_cast<double>(trials), "must be >= 0");
  if (failures < 0 || failures > trials)
    fail_constraint("", "failures", std::to_string(failures), fmt::format("must lie in [0, trials = {}]", trials));
  FailureProbability r;
  r.failures = failures;
  r.trials = trials;
  r.confidence = options.confidence;
  if (trials == 0) {
    r.status = FailureBoundStatus::NoTrials;
    r.upper_bound = 1.0;
    r.message = "no cases were sampled: nothing bounds the failure probability";
    return r;
  }
  r.status = FailureBoundStatus::Bounded;
  r.observed = static_cast<double>(failures) / static_cast<double>(trials);
  const double alpha = 1.0 - options.confidence;
  if (failures == trials) {
    r.upper_bound = 1.0;
  } else {
    const double a = static_cast<double>(trials - failures), b = static_cast<double>(failures + 1);
    const double log_inv_beta = log_inverse_beta(a, b);
    // P(X ≤ k | p) − α decreases strictly from 1 − α > 0 at p = 0 to −α < 0 at p = 1.
    double lo = 0.0, hi = 1.0;
    for (;;) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (binomial_cdf_beta(a, b, mid, log_inv_beta) >= alpha ? lo : hi) = mid;
    }
    r.upper_bound = hi;  // the conservative end of the final bracket
  }
  r.message = fmt::format(
      "{} of {} cases failed; the failure probability is at most {} with {:g} % confidence (one-sided "
      "Clopper-Pearson bound; sampled evidence, not a proof)",
      failures, trials, percent(r.upper_bound), 100.0 * options.confidence);
  return r;
}

}  // namespace sjacert
