#include "solvers/student_t.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace sjacert {

namespace {

/// Continued fraction of I_x(a, b) (Numerical Recipes, betacf), converging for
/// x < (a + 1)/(a + b + 2) in O(√max(a, b)) terms; the budget allows twenty times that.
double beta_continued_fraction(double a, double b, double x) {
  const int kMaxTerms = 300 + static_cast<int>(20.0 * std::sqrt(std::max(a, b)));
  constexpr double kEps = 1e-16;
  constexpr double kTiny = 1e-300;  // guards the Lentz denominators against zero
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxTerms; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return h;
}

}  // namespace

namespace {

/// ln Γ(a + b) − ln Γ(a).  For large a the difference of two lgamma values of size a·ln a
/// cancels catastrophically (ν = 1e9 loses nine digits), so there the asymptotic series
///   b ln a + Σ_k (−1)^k (B_k(b) − B_k) / (k (k − 1) a^{k−1}),   k = 2, 3, 4
/// (B_k the Bernoulli polynomials) is used; its truncation error is O(a⁻⁴) < 1e-16 for a > 1e4.
double log_gamma_ratio(double a, double b) {
  if (a < 1e4) return std::lgamma(a + b) - std::lgamma(a);
  const double b2 = b * b - b;                       // B_2(b) − B_2
  const double b3 = b * b * b - 1.5 * b * b + 0.5 * b;  // B_3(b) − B_3
  const double b4 = b2 * b2;                         // B_4(b) − B_4 = b²(b − 1)²
  return b * std::log(a) + b2 / (2.0 * a) - b3 / (6.0 * a * a) + b4 / (12.0 * a * a * a);
}

/// I_x(a, b) with 1 − x given separately (y = 1 − x), so that x close to 1 keeps its precision.
double incomplete_beta(double a, double b, double x, double y) {
  if (x <= 0.0) return 0.0;
  if (y <= 0.0) return 1.0;
  // ln[Γ(a+b)/(Γ(a)Γ(b))] with the large argument's ratio taken accurately.
  const double log_beta_inv = a >= b ? log_gamma_ratio(a, b) - std::lgamma(b) : log_gamma_ratio(b, a) - std::lgamma(a);
  // ln x and ln y from the smaller of the two, which carries the precision (a·ln x with
  // a = ν/2 large and x near 1 would otherwise amplify the rounding of x).
  const double log_x = x > 0.5 ? std::log1p(-y) : std::log(x);
  const double log_y = y > 0.5 ? std::log1p(-x) : std::log(y);
  const double front = std::exp(log_beta_inv + a * log_x + b * log_y);
  // The continued fraction converges for x below (a+1)/(a+b+2); above, use the symmetry
  // I_x(a, b) = 1 − I_{1−x}(b, a).
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, y) / b;
}

/// P(T > t) for t ≥ 0: ½ I_{ν/(ν+t²)}(ν/2, ½), with 1 − x = t²/(ν + t²) exact.
double upper_tail(double t, double dof) {
  if (std::isinf(t)) return 0.0;
  const double d = dof + t * t;
  const double x = dof / d, y = t * t / d;
  // incomplete_beta evaluates the continued fraction directly (tail accurate to its relative
  // precision) for t² above about 3, and through the complement only where the tail is large.
  return 0.5 * incomplete_beta(0.5 * dof, 0.5, x, y);
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x) {
  assert(a > 0.0 && b > 0.0 && x >= 0.0 && x <= 1.0);
  return incomplete_beta(a, b, x, 1.0 - x);
}

double student_t_cdf(double t, double dof) {
  assert(dof > 0.0);
  const double tail = upper_tail(std::fabs(t), dof);
  return t >= 0.0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double dof) {
  assert(p > 0.0 && p < 1.0 && dof > 0.0);
  if (p == 0.5) return 0.0;
  // Solve P(T > t) = min(p, 1 − p) for t ≥ 0 on the tail itself, which keeps its relative
  // precision far out (the CDF near 1 does not), then use the symmetry.
  const double target = std::min(p, 1.0 - p);
  double lo = 0.0, hi = 1.0;
  while (upper_tail(hi, dof) > target) {
    lo = hi;
    hi *= 2.0;
    if (!std::isfinite(hi)) return p > 0.5 ? hi : -hi;
  }
  // Bisection until the bracket is one ulp wide (about 60 halvings).
  for (int i = 0; i < 2200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (upper_tail(mid, dof) > target ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  return p > 0.5 ? t : -t;
}

}  // namespace sjacert
