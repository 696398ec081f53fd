#include "solvers/residual_whiteness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sjacert {

namespace {

/// ln C(n, k), 0 ≤ k ≤ n.
double log_choose(int n, int k) {
  return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0);
}

/// ln P(R = r | n₊ = a, n₋ = b), both positive (the distribution in the header); −inf when r
/// is impossible.
double log_runs_probability(int r, int a, int b) {
  const double total = log_choose(a + b, a);
  const double none = -std::numeric_limits<double>::infinity();
  if (r < 2) return none;
  if (r % 2 == 0) {
    const int s = r / 2;
    if (s - 1 > a - 1 || s - 1 > b - 1) return none;
    return std::log(2.0) + log_choose(a - 1, s - 1) + log_choose(b - 1, s - 1) - total;
  }
  const int s = (r - 1) / 2;
  // C(a−1, s)·C(b−1, s−1) + C(a−1, s−1)·C(b−1, s), either term possibly impossible.
  double terms[2] = {none, none};
  if (s <= a - 1 && s - 1 <= b - 1 && s >= 1) terms[0] = log_choose(a - 1, s) + log_choose(b - 1, s - 1);
  if (s - 1 <= a - 1 && s <= b - 1 && s >= 1) terms[1] = log_choose(a - 1, s - 1) + log_choose(b - 1, s);
  const double hi = std::max(terms[0], terms[1]);
  if (hi == none) return none;
  return hi + std::log(std::exp(terms[0] - hi) + std::exp(terms[1] - hi)) - total;
}

}  // namespace

Lag1AutocorrelationTest lag1_autocorrelation_test(const std::vector<Eigen::VectorXd>& series) {
  Lag1AutocorrelationTest t;
  double s = 0.0, s2 = 0.0, energy = 0.0;
  for (const Eigen::VectorXd& r : series) {
    energy += r.squaredNorm();
    for (Eigen::Index k = 0; k + 1 < r.size(); ++k) {
      const double p = r(k) * r(k + 1);
      s += p;
      s2 += p * p;
      ++t.pairs;
    }
  }
  if (energy > 0.0) t.correlation = s / energy;
  if (s2 > 0.0 && std::isfinite(s2)) {
    t.z = s / std::sqrt(s2);
    t.p_value = std::erfc(std::fabs(t.z) / std::sqrt(2.0));
  }
  return t;
}

double lag1_critical_z(double level) {
  // erfc(z/√2) decreases from 1 at z = 0; bisect to the spacing of doubles.
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

RunsTest runs_test(const std::vector<double>& ordered) {
  RunsTest t;
  int previous = 0;
  for (double r : ordered) {
    const int sign = r > 0.0 ? 1 : r < 0.0 ? -1 : 0;
    if (sign == 0) continue;
    (sign > 0 ? t.positive : t.negative)++;
    if (sign != previous) ++t.runs;
    previous = sign;
  }
  const int a = t.positive, b = t.negative, N = a + b;
  if (a == 0 || b == 0) {
    t.expected = N > 0 ? 1.0 : 0.0;
    return t;
  }
  t.expected = 1.0 + 2.0 * a * b / N;
  // P(R ≤ R_obs), the terms summed relative to the largest (each alone may underflow).
  std::vector<double> logs;
  for (int r = 2; r <= t.runs; ++r) logs.push_back(log_runs_probability(r, a, b));
  const double hi = logs.empty() ? -std::numeric_limits<double>::infinity() : *std::max_element(logs.begin(), logs.end());
  double sum = 0.0;
  for (double l : logs) sum += std::exp(l - hi);
  t.p_value = std::min(1.0, std::exp(hi + std::log(sum)));
  return t;
}

}  // namespace sjacert
