#include <catch2/catch.hpp>

#include "model/sja_actuator.hpp"

using namespace sjacert;

TEST_CASE("robust inverse (5) inverts the SJA model (2) when the estimates are exact", "[model][sja]") {
  // Any positive parameters and any unclipped u_d: u(v(u_d)) = u_d.
  const double theta1_values[] = {0.5, 7.0, 31.0};
  const double theta2_values[] = {2.0, 9.5, 14.0};
  for (double th1 : theta1_values)
    for (double th2 : theta2_values)
      for (double ud : {-40.0, -3.0, 0.0, 0.5 * (th2 - 1.0), th2 - 1.25}) {  // all below θ̂2 − ε, ε = 1
        const GuardedCommand guarded = sja_guard(ud, th2, 1.0);
        REQUIRE_FALSE(guarded.clipped);
        const double v = sja_inverse(th1, th2, guarded.u_d);
        REQUIRE(v > 0.0);
        CHECK(sja_deflection(th1, th2, v) == Approx(ud).margin(1e-12));
      }
}

TEST_CASE("guard (6) clips u_d at theta2_hat - epsilon and bounds v", "[model][sja]") {
  const double th1 = 10.0, th2 = 5.0, eps = 0.5;
  const GuardedCommand g = sja_guard(100.0, th2, eps);
  CHECK(g.clipped);
  CHECK(g.u_d == Approx(th2 - eps));
  // The voltage at the ceiling is θ̂1/ε, the largest the inverse can command.
  CHECK(sja_inverse(th1, th2, g.u_d) == Approx(th1 / eps));
}

TEST_CASE("the inverse with wrong theta1 scales the deflection change by lambda = theta1*/theta1_hat",
          "[model][sja]") {
  // docs/paper-notes.md §1: u = c + λ u_d with λ = θ1*/θ̂1 and c = θ2* − λ θ̂2.
  const double th1_hat = 20.0, th2_hat = 10.0, th1 = 26.0, th2 = 8.0;
  const double lambda = th1 / th1_hat, c = th2 - lambda * th2_hat;
  for (double ud : {-10.0, -1.0, 0.0, 4.0, 8.5}) {
    const double v = sja_inverse(th1_hat, th2_hat, ud);
    CHECK(sja_deflection(th1, th2, v) == Approx(c + lambda * ud).margin(1e-12));
  }
}

TEST_CASE("the division-free deflection equals (2) driven through the inverse (5)", "[model][sja]") {
  // u = θ2* − θ1*/v with v = θ̂1/(θ̂2 − u_d) is θ2* − (θ1*/θ̂1)(θ̂2 − u_d); the two roundings
  // differ, so agreement is to a few ulps of the terms, not to the bit.
  const double theta1_hat[] = {30.0, 17.0, 4.0}, theta2_hat[] = {14.0, 9.0, 3.0};
  for (int i = 0; i < 3; ++i)
    for (double ratio1 : {0.6, 1.0, 1.4})
      for (double ratio2 : {0.7, 1.2})
        for (double ud : {-40.0, -1.0, 0.0, theta2_hat[i] - 1.0}) {
          const double th1 = ratio1 * theta1_hat[i], th2 = ratio2 * theta2_hat[i];
          const double v = sja_inverse(theta1_hat[i], theta2_hat[i], ud);
          const double scale = th2 + th1 / v;  // the size of the terms that cancel
          CHECK(sja_deflection_through_inverse(th1 / theta1_hat[i], th2, theta2_hat[i], ud) ==
                Approx(sja_deflection(th1, th2, v)).margin(4e-16 * scale).epsilon(0));
        }
}
