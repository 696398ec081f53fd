// The exponential integrator of the closed loop (analysis/simulation/linear_split.hpp with
// solvers/exponential_integrator.hpp): its linear parts against a perturbation Jacobian of the
// right-hand side, exactness on the affine loop against expm, second order on a smooth loop,
// agreement with RK4, and the stiff, chattering and clipping regimes.
#include <catch2/catch.hpp>

#include <cmath>

#include "analysis/simulation/closed_loop.hpp"
#include "analysis/simulation/linear_split.hpp"
#include "analysis/simulation/simulation.hpp"
#include "analysis/simulation/step_stability.hpp"
#include "model/allocation.hpp"
#include "solvers/matrix_exponential.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// Bantam without the gust; β = 0 removes the sign term of (16), leaving a loop that is affine
/// in the state while the guard does not clip.
Scenario smooth_bantam() {
  Scenario s = testing::bantam();
  s.gust.enabled = false;
  s.gains.beta.setZero();
  return s;
}

SimulationOptions options(Integrator integrator, double step, double horizon) {
  SimulationOptions o = testing::simulation_for(horizon);
  o.settings.integrator = integrator;
  o.settings.step = step;
  o.settings.record_interval = horizon;
  o.recording = SeriesRecording::Record;
  return o;
}

/// The state at the horizon: x(T) and x_m(T) from the last recorded sample.
Eigen::VectorXd final_state(const SimulationResult& r) {
  const Eigen::Index k = r.series.samples() - 1;
  Eigen::VectorXd out(2 * r.series.x.cols());
  out << r.series.x.row(k).transpose(), r.series.xm.row(k).transpose();
  return out;
}

double final_difference(const SimulationResult& a, const SimulationResult& b) {
  return (final_state(a) - final_state(b)).cwiseAbs().maxCoeff();
}

/// The Jacobian of the closed loop's right-hand side by central differences.
Eigen::MatrixXd perturbation_jacobian(ClosedLoop& loop, double t, const Eigen::VectorXd& y) {
  const Eigen::Index N = y.size();
  Eigen::MatrixXd J(N, N);
  Eigen::VectorXd yp = y, ym = y, fp(N), fm(N);
  for (Eigen::Index i = 0; i < N; ++i) {
    const double d = 1e-6 * (1.0 + std::abs(y(i)));
    yp(i) = y(i) + d;
    ym(i) = y(i) - d;
    loop.derivative(t, yp, fp);
    loop.derivative(t, ym, fm);
    J.col(i) = (fp - fm) / (2.0 * d);
    yp(i) = ym(i) = y(i);
  }
  return J;
}

}  // namespace

TEST_CASE("the linear part of each guard pattern is the Jacobian of the right-hand side", "[exponential]") {
  Scenario s = testing::bantam();
  SjaParameters theta = s.theta_hat;
  theta.theta1 *= 1.2;  // λ = 1.2 ≠ 1
  ClosedLoop loop(s, theta);
  const Eigen::VectorXd lambda = theta.theta1.cwiseQuotient(s.theta_hat.theta1);
  const Eigen::MatrixXd K = allocation_matrix(s);
  CHECK((closed_loop_pattern_linear_part(s, K, lambda, 0) - closed_loop_linear_part(s, lambda)).norm() == 0.0);

  // A state whose error makes some arrays clip and others not (e away from 0: sgn is locally constant).
  for (double scale : {0.01, 3.0, 40.0}) {
    Eigen::VectorXd y = loop.initial_state();
    y.head(3) += scale * Eigen::Vector3d(1.0, -0.7, 0.4);
    y.segment(6, 3) << 0.01, -0.02, 0.005;
    y.segment(9, 3) << 0.3, 0.1, -0.2;
    Eigen::VectorXd f(y.size());
    loop.derivative(0.1, y, f);
    std::uint64_t mask = 0;
    for (Eigen::Index j = 0; j < s.m(); ++j)
      if (loop.signals().clipped(j)) mask |= std::uint64_t{1} << j;
    CAPTURE(scale, mask);
    const Eigen::MatrixXd J_fd = perturbation_jacobian(loop, 0.1, y);
    const Eigen::MatrixXd L = closed_loop_pattern_linear_part(s, K, lambda, mask);
    CHECK((J_fd - L).cwiseAbs().maxCoeff() < 1e-6 * (1.0 + L.cwiseAbs().maxCoeff()));
    if (scale == 40.0) CHECK(mask != 0);
    if (scale == 0.01) CHECK(mask == 0);
  }
}

TEST_CASE("the exponential integrator is exact on the affine loop (expm)", "[exponential]") {
  // Constant δ, no gust, β = 0 and no clipping: y' = J y + c exactly, so y(T) is the exponential
  // of the augmented matrix [[J, c], [0, 0]] applied to [y0; 1].
  Scenario s = smooth_bantam();
  s.reference.input.kind = ReferenceInput::Kind::Step;
  s.x0 = s.xm0 + Eigen::Vector3d(0.05, -0.03, 0.02);
  ClosedLoop loop(s, s.theta_hat);
  const Eigen::MatrixXd J = closed_loop_linear_part(s, Eigen::VectorXd::Ones(s.m()));
  const Eigen::VectorXd y0 = loop.initial_state();
  Eigen::VectorXd c(y0.size());
  loop.derivative(0.0, y0, c);
  c -= J * y0;
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(y0.size() + 1, y0.size() + 1);
  aug.topLeftCorner(y0.size(), y0.size()) = J;
  aug.topRightCorner(y0.size(), 1) = c;
  Eigen::VectorXd z0(y0.size() + 1);
  z0 << y0, 1.0;
  const double T = 0.5;
  const Eigen::VectorXd exact = MatrixExponential(aug).apply(T, z0).head(6);
  for (double h : {0.05, 1e-3}) {
    const SimulationResult r = simulate(s, s.theta_hat, options(Integrator::Exponential, h, T));
    REQUIRE(r.status == SimulationStatus::Completed);
    CHECK(r.summary.clipped_time == 0.0);
    CHECK((final_state(r) - exact).cwiseAbs().maxCoeff() < 1e-11);
  }
}

TEST_CASE("the exponential integrator converges at second order on a smooth loop and agrees with RK4",
          "[exponential]") {
  Scenario s = smooth_bantam();
  s.reference.input.frequency = 20.0;  // a fast δ(t): the only source of error here
  s.x0 = s.xm0 + Eigen::Vector3d(0.05, -0.03, 0.02);
  const double T = 1.0;
  const SimulationResult ref = simulate(s, s.theta_hat, options(Integrator::Rk4, 1e-5, T));
  REQUIRE(ref.status == SimulationStatus::Completed);
  double previous = 0.0;
  for (double h : {0.04, 0.02, 0.01, 0.005}) {
    const SimulationResult r = simulate(s, s.theta_hat, options(Integrator::Exponential, h, T));
    REQUIRE(r.status == SimulationStatus::Completed);
    const double err = final_difference(r, ref);
    if (previous > 0.0) {
      CAPTURE(h, err, previous);
      CHECK(std::log2(previous / err) > 1.8);
    }
    previous = err;
  }
  // At a small step both methods give the loop's trajectory (second order predicts 7e-9 from
  // the errors above).
  const SimulationResult fine = simulate(s, s.theta_hat, options(Integrator::Exponential, 1e-4, T));
  CHECK(final_difference(fine, ref) < 1e-8);
}

TEST_CASE("the exponential integrator runs the high-gain loop at the ordinary step", "[exponential]") {
  Scenario s = testing::bantam();
  s.gust.enabled = false;
  s.gains.k_s *= 1e4;
  const double T = 0.4;
  SimulationOptions rk4 = options(Integrator::Rk4, 1e-3, T);
  REQUIRE(check_rk4_step(s, rk4.settings).status == StepStability::Unstable);
  const double h_rk4 = check_rk4_step(s, rk4.settings).max_stable_step;
  REQUIRE(h_rk4 < 1e-4);
  // RK4 at a stable step (a tenth of the largest) is the reference.
  rk4.settings.step = 0.1 * h_rk4;
  const SimulationResult ref = simulate(s, s.theta_hat, rk4);
  REQUIRE(completed_stably(ref));
  const SimulationResult r = simulate(s, s.theta_hat, options(Integrator::Exponential, 1e-3, T));
  REQUIRE(r.status == SimulationStatus::Completed);
  CHECK(r.step_stability == StepStability::Stable);
  CHECK(final_difference(r, ref) < 1e-4);
  // auto picks the exponential integrator here and RK4 at the paper's gains.
  CHECK(resolved_integrator(s, options(Integrator::Auto, 1e-3, T).settings) == Integrator::Exponential);
  CHECK(resolved_integrator(testing::bantam(), options(Integrator::Auto, 1e-3, T).settings) == Integrator::Rk4);
}

TEST_CASE("with the sign term of mu1 the exponential run chatters boundedly and converges", "[exponential]") {
  // β > 0 with the convergent sign: μ1 chatters around the sliding surface; the error stays
  // bounded and the final state converges as h → 0 at first order or better.
  Scenario s = testing::bantam();
  s.gust.enabled = false;
  s.gains.k_s *= 1e3;
  s.x0 = s.xm0 + Eigen::Vector3d(0.2, -0.1, 0.1);
  const double T = 2.0;
  const SimulationResult ref = simulate(s, s.theta_hat, options(Integrator::Exponential, 1e-5, T));
  REQUIRE(ref.status == SimulationStatus::Completed);
  CHECK(ref.summary.max_error < 1.0);
  std::vector<double> errors;
  for (double h : {2e-3, 1e-3, 5e-4}) {
    const SimulationResult r = simulate(s, s.theta_hat, options(Integrator::Exponential, h, T));
    REQUIRE(r.status == SimulationStatus::Completed);
    CHECK(r.summary.max_error < 1.0);
    errors.push_back(final_difference(r, ref));
  }
  CAPTURE(errors[0], errors[1], errors[2]);
  CHECK(errors[1] < 0.6 * errors[0]);
  CHECK(errors[2] < 0.6 * errors[1]);
}

TEST_CASE("with the guard clipping the exponential run follows RK4", "[exponential]") {
  // A large initial error: the guard (6) clips at first; the pattern's linear part drops the
  // clipped arrays' feedback, so the clipped phase moves at the loop's own pace.
  Scenario s = testing::bantam();
  s.gust.enabled = false;
  s.x0 = s.xm0 + Eigen::Vector3d(30.0, -20.0, 15.0);
  const double T = 2.0;
  const SimulationResult ref = simulate(s, s.theta_hat, options(Integrator::Rk4, 1e-4, T));
  REQUIRE(completed_stably(ref));
  REQUIRE(ref.summary.clipped_time > 0.0);
  const SimulationResult r = simulate(s, s.theta_hat, options(Integrator::Exponential, 1e-4, T));
  REQUIRE(r.status == SimulationStatus::Completed);
  CHECK(r.summary.clipped_time > 0.0);
  CHECK_THAT(r.summary.clipped_time, Catch::Matchers::WithinAbs(ref.summary.clipped_time, 5e-3));
  CHECK(final_difference(r, ref) < 1e-3 * (1.0 + final_state(ref).cwiseAbs().maxCoeff()));
  // At high gain, clipping and all, the step may stay at 1e-3.
  s.gains.k_s *= 1e4;
  const SimulationResult stiff = simulate(s, s.theta_hat, options(Integrator::Exponential, 1e-3, T));
  const SimulationResult stiff_half = simulate(s, s.theta_hat, options(Integrator::Exponential, 5e-4, T));
  REQUIRE(stiff.status == SimulationStatus::Completed);
  CHECK(stiff.summary.clipped_time > 0.0);
  CHECK(std::isfinite(stiff.summary.max_error));
  CHECK(final_difference(stiff, stiff_half) < 1e-2 * (1.0 + final_state(stiff).cwiseAbs().maxCoeff()));
}
