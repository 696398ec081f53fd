#include <catch2/catch.hpp>

#include <cmath>

#include "model/gust.hpp"

using namespace sjacert;

namespace {
Gust make_gust() {
  Gust g;
  g.enabled = true;
  g.U_ds = 8.0;
  g.H = 12.0;
  g.V0 = 30.0;
  g.onset = 0.7;
  g.direction = Eigen::Vector3d(1.5, -2.0, 0.25);
  return g;
}
}  // namespace

TEST_CASE("gust (4) vanishes outside s in [0, 2H] and peaks at s = H", "[model][gust]") {
  const Gust g = make_gust();
  const double t_peak = g.onset + g.H / g.V0;
  const double t_end = g.onset + 2.0 * g.H / g.V0;
  CHECK(gust_profile(g, g.onset - 1e-9).value == 0.0);
  CHECK(gust_profile(g, t_end + 1e-9).value == 0.0);
  CHECK(gust_profile(g, g.onset + 100.0).rate == 0.0);
  // Peak of g (1/V0)(U_ds/2)(1 − cos π) = g U_ds / V0.
  Eigen::VectorXd f(3);
  gust_force(g, t_peak, f);
  CHECK((f - g.direction * g.U_ds / g.V0).norm() < 1e-12);
  CHECK(gust_profile(g, t_peak).rate == Approx(0.0).margin(1e-12));
  CHECK(gust_duration(g) == Approx(2.0 * g.H / g.V0));
  Gust off = g;
  off.enabled = false;
  gust_force(off, t_peak, f);
  CHECK(f.norm() == 0.0);
}

TEST_CASE("gust derivatives match central finite differences with second-order error", "[model][gust]") {
  const Gust g = make_gust();
  for (double frac : {0.1, 0.33, 0.5, 0.8, 0.95}) {
    const double t = g.onset + frac * 2.0 * g.H / g.V0;
    double previous_error = 0.0;
    for (double h : {1e-3, 5e-4}) {
      const double fd_rate = (gust_profile(g, t + h).value - gust_profile(g, t - h).value) / (2 * h);
      const double fd_acc = (gust_profile(g, t + h).rate - gust_profile(g, t - h).rate) / (2 * h);
      const double scale = g.U_ds / g.V0 * std::pow(M_PI * g.V0 / g.H, 2);
      CHECK(std::abs(fd_rate - gust_profile(g, t).rate) < 1e-5 * scale);
      const double error = std::abs(fd_acc - gust_profile(g, t).acceleration);
      CHECK(error < 1e-4 * scale);
      if (previous_error > 1e-12) CHECK(error / previous_error == Approx(0.25).margin(0.05));
      previous_error = error;
    }
  }
}
