#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "analysis/simulation/failure_probability.hpp"
#include "model/input_error.hpp"

using namespace sjacert;
using Catch::Matchers::WithinRel;

namespace {

/// P(X ≤ k) for X ~ Binomial(N, p) by direct summation of the probability mass (each term from
/// lgamma, added smallest first): a second method, independent of the incomplete beta function.
double binomial_tail_by_sum(std::int64_t k, std::int64_t n, double p) {
  double sum = 0.0;
  for (std::int64_t i = k; i >= 0; --i) {
    const double log_term = std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(static_cast<double>(n - i) + 1.0) +
                            static_cast<double>(i) * std::log(p) + static_cast<double>(n - i) * std::log1p(-p);
    sum += std::exp(log_term);
  }
  return sum;
}

/// The Clopper–Pearson bound by bisection on the summed tail.
double bound_by_bisection(std::int64_t k, std::int64_t n, double alpha) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (binomial_tail_by_sum(k, n, mid) >= alpha ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

TEST_CASE("with no failures the bound is the closed form 1 - alpha^(1/N)", "[analysis][failure]") {
  for (const double confidence : {0.9, 0.95, 0.99}) {
    for (const std::int64_t n : {1, 2, 5, 20, 100, 1000, 100000}) {
      const FailureProbability f = failure_probability_bound(0, n, {confidence});
      const double closed = -std::expm1(std::log(1.0 - confidence) / static_cast<double>(n));
      CHECK(f.status == FailureBoundStatus::Bounded);
      CHECK_THAT(f.upper_bound, WithinRel(closed, 1e-12));
      CHECK(f.observed == 0.0);
    }
  }
  // The figure the paper's 20 converged cases leave: 13.9 %.
  const FailureProbability paper = failure_probability_bound(0, 20);
  CHECK(std::round(1000.0 * paper.upper_bound) == 139.0);
  CHECK_THAT(paper.message, Catch::Matchers::Contains("13.9 %"));
}

TEST_CASE("with k failures the bound agrees with a bisection on the summed binomial tail", "[analysis][failure]") {
  const struct { std::int64_t k, n; } cases[] = {{1, 20}, {2, 20}, {5, 20}, {19, 20}, {1, 1000}, {37, 1000}, {500, 1000}};
  for (const auto& c : cases) {
    const FailureProbability f = failure_probability_bound(c.k, c.n);
    CHECK_THAT(f.upper_bound, WithinRel(bound_by_bisection(c.k, c.n, 0.05), 1e-9));
    CHECK(f.upper_bound > f.observed);
    // The defining property: at the bound, at most k failures have probability alpha.
    CHECK_THAT(binomial_tail_by_sum(c.k, c.n, f.upper_bound), WithinRel(0.05, 1e-8));
  }
}

TEST_CASE("the binomial CDF agrees with the summed probability mass", "[analysis][failure]") {
  for (const double p : {1e-4, 0.01, 0.3, 0.5, 0.9}) {
    CHECK_THAT(binomial_cdf(3, 40, p), WithinRel(binomial_tail_by_sum(3, 40, p), 1e-12));
    CHECK_THAT(binomial_cdf(0, 7, p), WithinRel(std::pow(1.0 - p, 7.0), 1e-13));
  }
  CHECK(binomial_cdf(5, 5, 0.3) == 1.0);
}

TEST_CASE("the bound is monotone: more failures or fewer trials give a larger bound", "[analysis][failure]") {
  double previous = 0.0;
  for (std::int64_t k = 0; k <= 20; ++k) {
    const double b = failure_probability_bound(k, 20).upper_bound;
    CHECK(b > previous);
    previous = b;
  }
  CHECK(previous == 1.0);  // 20 of 20 failed
  CHECK(failure_probability_bound(1, 10).upper_bound > failure_probability_bound(1, 100).upper_bound);
}

TEST_CASE("no trials and invalid counts", "[analysis][failure]") {
  const FailureProbability none = failure_probability_bound(0, 0);
  CHECK(none.status == FailureBoundStatus::NoTrials);
  CHECK(none.upper_bound == 1.0);
  CHECK_THROWS_AS(failure_probability_bound(3, 2), InputError);
  CHECK_THROWS_AS(failure_probability_bound(-1, 2), InputError);
  CHECK_THROWS_AS(failure_probability_bound(0, 2, {1.0}), InputError);
}
