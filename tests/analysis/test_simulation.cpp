#include <catch2/catch.hpp>

#include <cmath>

#include "analysis/simulation/closed_loop.hpp"
#include "analysis/simulation/simulation.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

// Documented bound for "tracks": after the gust has passed and the transient decayed, max ||e||
// over the last 10 % of a 20 s run stays below 1e-3 (the residual is the chattering of the
// integrated sign term, of order beta*h).
constexpr double kTracksBound = 1e-3;

TEST_CASE("the nominal bantam loop tracks with the convergent mu1 sign", "[analysis][simulation]") {
  const Scenario s = testing::bantam();
  const SimulationSettings settings;
  const SimulationResult r = simulate(s, s.theta_hat);
  REQUIRE(r.status == SimulationStatus::Completed);
  CHECK(r.summary.tail_max_error < kTracksBound);
  CHECK(r.summary.end_time == Approx(settings.horizon));
  // The series is sampled on the recording grid, ends at the horizon and is consistent.
  const TimeSeries& ts = r.series;
  REQUIRE(ts.samples() == std::lround(settings.horizon / settings.record_interval) + 1);
  CHECK(ts.t(ts.samples() - 1) == Approx(settings.horizon));
  CHECK(((ts.x - ts.xm) - ts.e).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(ts.e.row(0).norm() == Approx((s.x0 - s.xm0).norm()));
}

TEST_CASE("the mu1 sign printed in (16) does not track", "[analysis][simulation]") {
  const Scenario s = testing::bantam(Mu1Sign::Paper);
  const SimulationResult r = simulate(s, s.theta_hat);
  // Either it diverges or the error stays large: the sign term pushes e away from zero.
  const bool fails = r.status == SimulationStatus::Diverged || r.summary.tail_max_error > 100.0 * kTracksBound;
  CHECK(fails);
}

TEST_CASE("RK4 and Dormand-Prince 5(4) agree on the nominal loop", "[analysis][simulation]") {
  const Scenario s = testing::bantam();
  const SimulationOptions rk = testing::simulation_for(10.0);
  SimulationOptions dp = rk;
  dp.settings.integrator = Integrator::DormandPrince54;
  dp.settings.abs_tol = 1e-9;
  dp.settings.rel_tol = 1e-7;
  dp.settings.min_step = 1e-6;
  const SimulationResult a = simulate(s, s.theta_hat, rk), b = simulate(s, s.theta_hat, dp);
  REQUIRE(a.status == SimulationStatus::Completed);
  REQUIRE(b.status == SimulationStatus::Completed);
  REQUIRE(a.series.samples() == b.series.samples());
  const double scale = a.series.x.cwiseAbs().maxCoeff();
  CHECK((a.series.x - b.series.x).cwiseAbs().maxCoeff() < 2e-3 * scale);
  CHECK((a.series.t - b.series.t).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("a diverging trajectory is a result, not a crash", "[analysis][simulation]") {
  const Configuration c = testing::unstable_scalar();
  const Scenario& s = c.scenario;
  SimulationOptions o;
  o.settings = c.run.simulation;
  const SimulationResult r = simulate(s, s.theta_hat, o);
  CHECK(r.status == SimulationStatus::Diverged);
  CHECK_FALSE(r.message.empty());
  CHECK(r.summary.end_time < c.run.simulation.horizon);
  // Open loop, x grows like e^{8t} from 1 and passes the bound 1e4 at ln(1e4)/8 ≈ 1.15 s; the
  // controller opposes the growth, so divergence comes no earlier than that, and soon after.
  CHECK(r.summary.end_time > std::log(1e4) / 8.0);
  CHECK(r.summary.end_time < 3.0);
  CHECK(std::isinf(r.summary.final_error));
}

TEST_CASE("the closed-loop derivative is the model's right-hand side", "[analysis][closed_loop]") {
  // With θ* = θ̂, no clipping and no gust, u = u_d exactly (inverse identity), so
  // x' = A x + B K (μ0 − μ1).
  Scenario s = testing::bantam();
  s.gust.enabled = false;
  ClosedLoop loop(s, s.theta_hat);
  Eigen::VectorXd y = loop.initial_state();
  y.segment(2 * s.n(), s.n()) << 0.01, -0.02, 0.03;
  y.segment(3 * s.n(), s.n()) << 0.1, 0.05, -0.1;
  Eigen::VectorXd dy(y.size());
  loop.derivative(0.3, y, dy);
  REQUIRE_FALSE(loop.signals().clipped.any());
  const Eigen::VectorXd x = y.head(s.n()), xm = y.segment(s.n(), s.n());
  const Eigen::VectorXd e = x - xm;
  const Eigen::VectorXd mu0 = -((s.gains.k_s.array() + 1.0) *
                                (e - (s.x0 - s.xm0) + s.gains.gamma * y.segment(2 * s.n(), s.n())).array()).matrix();
  const Eigen::MatrixXd K = s.B_hat.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::VectorXd ud = K * (mu0 - y.segment(3 * s.n(), s.n()));
  CHECK((loop.signals().u - ud).norm() < 1e-10);
  CHECK((dy.head(s.n()) - (s.A * x + s.B * ud)).norm() < 1e-9);
  // μ1' = +β sgn(e).
  for (int i = 0; i < s.n(); ++i)
    CHECK(dy(3 * s.n() + i) == Approx(s.gains.beta(i) * ((e(i) > 0) - (e(i) < 0))));
}

TEST_CASE("other dimensions: a 2-state, 4-array loop tracks off-nominal parameters", "[analysis][simulation]") {
  const Scenario s = testing::small_2x4();
  SjaParameters theta = s.theta_hat;
  theta.theta1 = theta.theta1.cwiseProduct(Eigen::Vector4d(1.3, 0.7, 1.2, 0.8));
  theta.theta2 = theta.theta2.cwiseProduct(Eigen::Vector4d(0.75, 1.25, 1.1, 0.9));
  const SimulationResult r = simulate(s, theta);
  REQUIRE(r.status == SimulationStatus::Completed);
  CHECK(r.summary.tail_max_error < kTracksBound);
  CHECK(r.series.u.cols() == 4);
  CHECK(r.series.x.cols() == 2);
}

TEST_CASE("a configured allocation K replaces the pseudoinverse", "[analysis][closed_loop]") {
  // K = B̂⁺ + N Z with N spanning the null space of B̂ is another right inverse: the loop with
  // θ* = θ̂ then has the same X = I, but different array commands.
  Scenario s = testing::small_2x4();
  const Eigen::MatrixXd pinv = s.B_hat.completeOrthogonalDecomposition().pseudoInverse();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(s.B_hat);
  const Eigen::MatrixXd N = lu.kernel();
  Scenario other = s;
  other.controller.allocation = pinv + N * Eigen::MatrixXd::Constant(N.cols(), s.n(), 0.3);
  CHECK((s.B_hat * *other.controller.allocation - Eigen::MatrixXd::Identity(2, 2)).norm() < 1e-12);
  const SimulationResult a = simulate(s, s.theta_hat), b = simulate(other, other.theta_hat);
  CHECK(b.summary.tail_max_error < kTracksBound);
  CHECK((a.series.u - b.series.u).cwiseAbs().maxCoeff() > 1e-3);
}
