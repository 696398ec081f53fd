#include <catch2/catch.hpp>

#include <cmath>

#include "analysis/closed_loop.hpp"
#include "analysis/simulation.hpp"
#include "analysis/step_stability.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

TEST_CASE("RK4's stability interval on the negative real axis is (-2.7853, 0]", "[analysis][step]") {
  // The classical value: R(x) = 1 + x + x²/2 + x³/6 + x⁴/24 = −1 has its root at x ≈ −2.785293563.
  CHECK(rk4_amplification(std::complex<double>(-2.7852, 0.0)) < 1.0);
  CHECK(rk4_amplification(std::complex<double>(-2.7854, 0.0)) > 1.0);
  // On the imaginary axis RK4 is stable up to |y| = 2√2.
  CHECK(rk4_amplification(std::complex<double>(0.0, 2.0 * std::sqrt(2.0) - 1e-6)) <= 1.0);
  CHECK(rk4_amplification(std::complex<double>(0.0, 2.0 * std::sqrt(2.0) + 1e-3)) > 1.0);
}

TEST_CASE("the linear part J is the Jacobian of the closed loop where the guard and sgn(e) are inactive",
          "[analysis][step]") {
  Scenario s = testing::bantam();
  s.gust.enabled = false;
  s.reference.input.kind = ReferenceInput::Kind::Zero;
  SjaParameters theta = s.theta_hat;
  Eigen::VectorXd lambda(s.m());
  lambda << 1.2, 0.8, 1.1, 0.9, 1.3, 0.7;
  theta.theta1 = s.theta_hat.theta1.cwiseProduct(lambda);
  ClosedLoop loop(s, theta);
  const Eigen::Index N = loop.state_size(), n = s.n();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(N);
  y.head(n) << 0.02, -0.01, 0.015;  // e ≠ 0: sgn(e) is constant nearby
  y.segment(n, n) << 0.003, 0.002, -0.001;
  y.segment(2 * n, n) << 0.001, 0.002, -0.003;
  y.segment(3 * n, n) << 0.01, -0.02, 0.005;
  // Central differences: exact for the affine right-hand side up to rounding.
  Eigen::MatrixXd fd(N, N);
  Eigen::VectorXd fp(N), fm(N);
  const double h = 1e-7;
  for (Eigen::Index j = 0; j < N; ++j) {
    Eigen::VectorXd yp = y, ym = y;
    yp(j) += h;
    ym(j) -= h;
    loop.derivative(0.5, yp, fp);
    REQUIRE_FALSE(loop.signals().clipped.any());
    loop.derivative(0.5, ym, fm);
    fd.col(j) = (fp - fm) / (2.0 * h);
  }
  const Eigen::MatrixXd J = closed_loop_linear_part(s, lambda);
  CHECK((J - fd).cwiseAbs().maxCoeff() < 1e-5 * J.cwiseAbs().maxCoeff());
}

TEST_CASE("a step outside RK4's stability region is found before the run, and the run confirms it",
          "[analysis][step]") {
  // High gains: the fixed 1 ms step cannot follow the fastest closed-loop mode.
  Scenario s = testing::bantam();
  s.gains.k_s = Eigen::VectorXd::Constant(3, 20000.0);
  s.gains.beta = Eigen::VectorXd::Constant(3, 5000.0);
  SimulationOptions o = testing::simulation_for(2.0);
  o.recording = SeriesRecording::Off;
  const StepStabilityResult bad = check_rk4_step(s, o.settings);
  CHECK(bad.status == StepStability::Unstable);
  CHECK(bad.max_stable_step < o.settings.step);
  CHECK(simulate(s, s.theta_hat, o).status == SimulationStatus::Diverged);
  // At 90 % of the largest stable step the same loop is integrated without divergence.
  o.settings.step = 0.9 * bad.max_stable_step;
  const StepStabilityResult good = check_rk4_step(s, o.settings);
  CHECK(good.status == StepStability::Stable);
  CHECK(simulate(s, s.theta_hat, o).status == SimulationStatus::Completed);
}

TEST_CASE("the paper's gains at the default step are inside the stability region", "[analysis][step]") {
  const Scenario s = testing::bantam();
  const StepStabilityResult r = check_rk4_step(s, SimulationSettings{});
  CHECK(r.status == StepStability::Stable);
  CHECK(r.points == 1 + 64);  // the nominal point and the 2^6 corners
  SimulationSettings dp;
  dp.integrator = Integrator::DormandPrince54;
  CHECK(check_rk4_step(s, dp).status == StepStability::NotFixedStep);
}
