#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "analysis/simulation/closed_loop.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/simulation.hpp"
#include "analysis/simulation/step_stability.hpp"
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

TEST_CASE("the eigenvalues from J's block-triangular form are those of J", "[analysis][step]") {
  Scenario s = testing::bantam();
  s.gains.k_s = Eigen::Vector3d(5.0, 40.0, 700.0);
  Eigen::VectorXd lambda(s.m());
  lambda << 1.3, 0.7, 1.1, 0.9, 1.2, 0.8;
  auto sorted = [](Eigen::VectorXcd v) {
    std::vector<std::complex<double>> x(v.data(), v.data() + v.size());
    std::sort(x.begin(), x.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
    return x;
  };
  const auto block = sorted(closed_loop_eigenvalues(s, lambda));
  const auto full = sorted(closed_loop_linear_part(s, lambda).eigenvalues());
  REQUIRE(block.size() == full.size());
  double scale = 0.0;
  for (auto z : full) scale = std::max(scale, std::abs(z));
  for (std::size_t i = 0; i < full.size(); ++i) CHECK(std::abs(block[i] - full[i]) <= 1e-9 * scale);
}

TEST_CASE("a run at a step outside the stability region never counts as converged", "[analysis][step]") {
  // k_s = 5000 at the default 1 ms step: the guard (6) clips for (nearly) the whole horizon and
  // the clipped loop chatters along a small error, so each case's tail error is below the
  // convergence tolerance; but the step is outside RK4's stability region of every case's linear
  // part, so the numbers are RK4's, not the loop's.
  Scenario s = testing::bantam();
  s.gains.k_s = Eigen::VectorXd::Constant(3, 5000.0);
  MonteCarloOptions mo;
  mo.settings.cases = 5;
  mo.settings.seed = 1;
  mo.simulation.horizon = 20.0;
  mo.threads = 1;
  REQUIRE(check_rk4_step(s, mo.simulation).status == StepStability::Unstable);
  const MonteCarloResult r = run_monte_carlo(s, mo);
  CHECK(r.converged == 0);
  CHECK(r.unstable_step == 5);
  int small_tail = 0;
  for (const MonteCarloCase& c : r.cases) {
    INFO("case " << c.index);
    CHECK(c.simulation.step_stability == StepStability::Unstable);
    CHECK_FALSE(c.converged);
    if (c.simulation.status == SimulationStatus::Completed &&
        c.simulation.summary.tail_max_error < mo.settings.criterion.tolerance)
      ++small_tail;
    CHECK(c.simulation.summary.clipped_time > 0.9 * mo.simulation.horizon);
    // Independently: RK4's amplification |R(hλ)| at this case's λ, from the eigenvalues of the full
    // 4n×4n J, exceeds 1 for a decaying mode.
    const Eigen::VectorXcd eig = closed_loop_linear_part(s, c.theta1_ratio).eigenvalues();
    double worst = 0.0;
    for (Eigen::Index i = 0; i < eig.size(); ++i)
      if (eig(i).real() < 0.0) worst = std::max(worst, rk4_amplification(mo.simulation.step * eig(i)));
    CHECK(worst > 1.0);
    // Replayed alone, by either path, the case says the same.
    SimulationOptions so;
    so.settings = mo.simulation;
    so.recording = SeriesRecording::Off;
    CHECK(simulate(s, c.simulation.theta, so).step_stability == StepStability::Unstable);
  }
  CHECK(small_tail >= 4);  // what used to be reported as converged
}

TEST_CASE("each run checks the step it takes at its own parameters", "[analysis][step]") {
  Scenario s = testing::bantam();
  s.gains.k_s = Eigen::VectorXd::Constant(3, 5000.0);
  SimulationSettings settings;
  settings.horizon = 2.0;
  const StepStabilityResult box = check_rk4_step(s, settings);
  REQUIRE(box.status == StepStability::Unstable);
  // At the largest stable step of the nominal point the nominal run is stable and the run at
  // the box corner where the stable step is smallest is not.
  const double h_nominal = max_stable_rk4_step(closed_loop_eigenvalues(s, Eigen::VectorXd::Ones(s.m())));
  REQUIRE(box.max_stable_step < h_nominal);
  settings.step = 2.0 / std::ceil(2.0 / (0.99 * h_nominal));  // a whole number of steps: the run takes this step
  REQUIRE(settings.step > box.max_stable_step);
  CHECK(rk4_run_step(settings) == Approx(settings.step).epsilon(1e-12));
  const RunStepCheck check(s, settings);
  SjaParameters worst = s.theta_hat;
  worst.theta1 = s.theta_hat.theta1.cwiseProduct(box.worst_lambda);
  CHECK(check(s.theta_hat) == StepStability::Stable);
  CHECK(check(worst) == StepStability::Unstable);
  SimulationSettings dp = settings;
  dp.integrator = Integrator::DormandPrince54;
  CHECK(RunStepCheck(s, dp)(worst) == StepStability::NotFixedStep);
}
