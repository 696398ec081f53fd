#include <catch2/catch.hpp>

#include "analysis/monte_carlo.hpp"
#include "model/input_error.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

TEST_CASE("Monte Carlo results are identical for 1 and 2 threads", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam(Mu1Sign::Convergent, 6.0);
  MonteCarloOptions o = monte_carlo_options(s);
  o.cases = 6;
  o.seed = 12345;
  o.keep_series = false;
  o.threads = 1;
  const MonteCarloResult a = run_monte_carlo(s, o);
  o.threads = 2;
  const MonteCarloResult b = run_monte_carlo(s, o);
  REQUIRE(a.cases.size() == b.cases.size());
  for (std::size_t k = 0; k < a.cases.size(); ++k) {
    CHECK(a.cases[k].simulation.theta.theta1 == b.cases[k].simulation.theta.theta1);
    CHECK(a.cases[k].simulation.theta.theta2 == b.cases[k].simulation.theta.theta2);
    // Bit-identical, not merely close.
    CHECK(a.cases[k].simulation.summary.final_error == b.cases[k].simulation.summary.final_error);
    CHECK(a.cases[k].simulation.summary.rms_error == b.cases[k].simulation.summary.rms_error);
  }
  CHECK(a.converged == b.converged);
}

TEST_CASE("each case is replayable alone from (seed, index)", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam(Mu1Sign::Convergent, 4.0);
  MonteCarloOptions o = monte_carlo_options(s);
  o.cases = 5;
  o.seed = 7;
  o.keep_series = false;
  const MonteCarloResult r = run_monte_carlo(s, o);
  const SjaParameters theta = draw_case(s, o.theta1_deviation, o.theta2_deviation, 7, 3);
  CHECK(theta.theta1 == r.cases[3].simulation.theta.theta1);
  SimulationOptions so;
  so.record_series = false;
  so.tail_fraction = o.tail_fraction;
  CHECK(simulate(s, theta, so).summary.final_error == r.cases[3].simulation.summary.final_error);
}

TEST_CASE("draws are uniform within the deviation box", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam();
  const Eigen::VectorXd d1 = Eigen::VectorXd::Constant(s.m(), 0.2), d2 = Eigen::VectorXd::Constant(s.m(), 0.1);
  double sum = 0.0, sum_sq = 0.0;
  const int N = 4000;
  for (int k = 0; k < N; ++k) {
    const SjaParameters p = draw_case(s, d1, d2, 99, static_cast<std::uint64_t>(k));
    const Eigen::ArrayXd r1 = p.theta1.cwiseQuotient(s.theta_hat.theta1).array() - 1.0;
    const Eigen::ArrayXd r2 = p.theta2.cwiseQuotient(s.theta_hat.theta2).array() - 1.0;
    REQUIRE(r1.abs().maxCoeff() <= 0.2);
    REQUIRE(r2.abs().maxCoeff() <= 0.1);
    sum += r1(0);
    sum_sq += r1(0) * r1(0);
  }
  // U(−0.2, 0.2): mean 0, variance 0.4²/12; 4000 samples give a standard error of ~0.0018.
  CHECK(sum / N == Approx(0.0).margin(0.008));
  CHECK(sum_sq / N == Approx(0.16 / 12.0).epsilon(0.08));
  // Different seeds give different draws.
  CHECK(draw_case(s, d1, d2, 1, 0).theta1 != draw_case(s, d1, d2, 2, 0).theta1);
}

TEST_CASE("invalid Monte Carlo options are input errors", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam();
  MonteCarloOptions o = monte_carlo_options(s);
  o.cases = 0;
  CHECK_THROWS_AS(run_monte_carlo(s, o), InputError);
  o.cases = 2;
  o.theta1_deviation = Eigen::VectorXd::Constant(2, 0.1);
  CHECK_THROWS_AS(run_monte_carlo(s, o), InputError);
}
