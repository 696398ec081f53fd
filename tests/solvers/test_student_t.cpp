#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "solvers/student_t.hpp"

using namespace sjacert;

namespace {
/// Student t density, for an independent CDF by quadrature.
double density(double t, double nu) {
  return std::exp(std::lgamma(0.5 * (nu + 1)) - std::lgamma(0.5 * nu)) / std::sqrt(nu * std::numbers::pi) *
         std::pow(1.0 + t * t / nu, -0.5 * (nu + 1));
}
/// ∫_0^t density by composite Simpson with 2000 panels.
double simpson(double t, double nu) {
  const int n = 2000;
  const double h = t / n;
  double s = density(0.0, nu) + density(t, nu);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * density(i * h, nu);
  return s * h / 3.0;
}
}  // namespace

TEST_CASE("incomplete beta: closed forms and the symmetry I_x(a,b) = 1 - I_{1-x}(b,a)", "[student_t]") {
  for (double x : {0.01, 0.2, 0.5, 0.8, 0.99}) {
    CHECK(regularized_incomplete_beta(1.0, 1.0, x) == Approx(x).epsilon(1e-13));
    CHECK(regularized_incomplete_beta(3.0, 1.0, x) == Approx(std::pow(x, 3.0)).epsilon(1e-13));
    CHECK(regularized_incomplete_beta(1.0, 2.5, x) == Approx(1.0 - std::pow(1.0 - x, 2.5)).epsilon(1e-13));
    for (double a : {0.5, 2.0, 9.0})
      for (double b : {0.5, 3.0, 40.0})
        CHECK(regularized_incomplete_beta(a, b, x) ==
              Approx(1.0 - regularized_incomplete_beta(b, a, 1.0 - x)).margin(1e-13));
  }
}

TEST_CASE("t with 1 and 2 degrees of freedom matches its closed forms", "[student_t]") {
  for (double p : {0.001, 0.025, 0.3, 0.5, 0.7, 0.975, 0.999}) {
    // ν = 1 (Cauchy): F(t) = 1/2 + atan(t)/π.
    CHECK(student_t_quantile(p, 1.0) == Approx(std::tan(std::numbers::pi * (p - 0.5))).epsilon(1e-11).margin(1e-12));
    // ν = 2: F(t) = 1/2 + t / (2 sqrt(2 + t²)), so t = (2p − 1)/sqrt(2p(1 − p)).
    CHECK(student_t_quantile(p, 2.0) == Approx((2 * p - 1) / std::sqrt(2 * p * (1 - p))).epsilon(1e-11).margin(1e-12));
  }
  for (double t : {-30.0, -2.0, 0.0, 0.4, 5.0})
    CHECK(student_t_cdf(t, 1.0) == Approx(0.5 + std::atan(t) / std::numbers::pi).epsilon(1e-13));
}

TEST_CASE("t CDF agrees with quadrature of the density and tends to the normal", "[student_t]") {
  for (double nu : {3.0, 7.5, 18.0, 198.0})
    for (double t : {0.3, 1.0, 2.1, 4.0})
      CHECK(student_t_cdf(t, nu) - 0.5 == Approx(simpson(t, nu)).epsilon(1e-10));
  // F_ν(t) = Φ(t) − φ(t)(t³ + t)/(4ν) + O(ν⁻²): the normal limit with its first correction.
  for (double nu : {1e5, 1e6})
    for (double x : {-2.5, -1.0, 0.5, 1.96, 3.0}) {
      const double phi = std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi);
      const double expansion = 0.5 * std::erfc(-x / std::sqrt(2.0)) - phi * (x * x * x + x) / (4.0 * nu);
      CHECK(student_t_cdf(x, nu) == Approx(expansion).epsilon(1e-8));
    }
}

TEST_CASE("t quantile inverts the CDF", "[student_t]") {
  for (double nu : {1.0, 3.0, 18.0, 1000.0})
    for (double p : {1e-6, 0.01, 0.2, 0.6, 0.975, 0.9995}) {
      const double t = student_t_quantile(p, nu);
      CHECK(student_t_cdf(t, nu) == Approx(p).epsilon(1e-12));
      // 1 − p is rounded: relative to the tail p that is 1e-16/p, hence the looser tolerance.
      CHECK(student_t_quantile(1.0 - p, nu) == Approx(-t).epsilon(1e-9));
    }
}
