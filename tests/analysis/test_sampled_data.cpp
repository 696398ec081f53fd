// The sampled-data loop (controller.sample_period, controller.delay) against a second, exact
// computation: between samples the plant, the reference model and a sine reference are linear
// with a constant input, so one matrix exponential of the augmented system carries the state
// from one instant to the next; the controller is re-derived here from (15), (6), (5), (2) and
// the forward-Euler updates of its states, with the command of sample j applied from
// j·T_s + τ on.  Over random scenarios, n = 1 and m = n included.  Also: the sampled loop tends
// to the continuous one at first order in T_s, and `robustness` brackets the sample period at
// which the discrete-time loop loses stability, computed from the spectral radius of its
// one-sample map.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <unsupported/Eigen/MatrixFunctions>

#include "analysis/simulation/sampled_data.hpp"
#include "analysis/simulation/sampled_robustness.hpp"
#include "analysis/simulation/simulation.hpp"
#include "claims/random_scenarios.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"

using namespace sjacert;
using sjacert::testing::kClaimShapes;
using sjacert::testing::random_claim_scenario;

namespace {

/// The exact sampled-data loop of the file comment.
struct ExactSampledLoop {
  const Scenario& s;
  SjaParameters theta;
  double Ts, tau;
  int n, m;
  Eigen::MatrixXd K;

  ExactSampledLoop(const Scenario& sc, const SjaParameters& th, double period, double delay)
      : s(sc), theta(th), Ts(period), tau(delay), n(sc.n()), m(sc.m()) {
    K = sc.B_hat.completeOrthogonalDecomposition().pseudoInverse();
  }

  /// The deflections of the true SJA model for the state and controller states.
  Eigen::VectorXd command(const Eigen::VectorXd& x, const Eigen::VectorXd& xm, const Eigen::VectorXd& I,
                          const Eigen::VectorXd& mu1) const {
    const Eigen::VectorXd e = x - xm, e0 = s.x0 - s.xm0;
    Eigen::VectorXd mu(n);
    for (int i = 0; i < n; ++i) mu(i) = -(s.gains.k_s(i) + 1.0) * (e(i) - e0(i) + s.gains.gamma * I(i)) - mu1(i);
    const Eigen::VectorXd ud = K * mu;
    Eigen::VectorXd u(m);
    for (int j = 0; j < m; ++j) {
      const double d = std::min(ud(j), s.theta_hat.theta2(j) - s.controller.epsilon_sat);  // (6)
      const double v = s.theta_hat.theta1(j) / (s.theta_hat.theta2(j) - d);              // (5)
      u(j) = theta.theta2(j) - theta.theta1(j) / v;                                     // (2)
    }
    return u;
  }

  /// z = [x; x_m; sin(ωt + φ); cos(ωt + φ); 1] carried over `length` with the deflections u.
  Eigen::VectorXd carry(const Eigen::VectorXd& z, const Eigen::VectorXd& u, double length) const {
    const int N = 2 * n + 3;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N, N);
    M.topLeftCorner(n, n) = s.A;
    M.block(0, N - 1, n, 1) = s.B * u;
    M.block(n, n, n, n) = s.reference.A_m;
    const double a = s.reference.input.kind == ReferenceInput::Kind::Sine ? s.reference.input.amplitude : 0.0;
    M.block(n, 2 * n, n, 1) = a * s.reference.B_m;
    const double w = s.reference.input.frequency;
    M(2 * n, 2 * n + 1) = w;
    M(2 * n + 1, 2 * n) = -w;
    return (M * length).exp() * z;
  }

  /// e(T).
  Eigen::VectorXd final_error(double T) const {
    Eigen::VectorXd z(2 * n + 3);
    const double phi = s.reference.input.phase;
    z << s.x0, s.xm0, std::sin(phi), std::cos(phi), 1.0;
    Eigen::VectorXd I = Eigen::VectorXd::Zero(n), mu1 = Eigen::VectorXd::Zero(n);
    std::vector<Eigen::VectorXd> c;  // c[j]: the command of sample j
    const int d = static_cast<int>(std::floor(tau / Ts));
    const double r = tau - d * Ts;
    auto cmd = [&](int j) { return c[static_cast<std::size_t>(std::max(j, 0))]; };
    for (int k = 0; k * Ts < T - 1e-12; ++k) {
      const Eigen::VectorXd x = z.head(n), xm = z.segment(n, n);
      c.push_back(command(x, xm, I, mu1));
      const Eigen::VectorXd e = x - xm;
      for (int i = 0; i < n; ++i) {
        I(i) += Ts * e(i);
        mu1(i) += Ts * s.gains.beta(i) * ((e(i) > 0) - (e(i) < 0));
      }
      const double end = std::min((k + 1) * Ts, T), t0 = k * Ts;
      // [t0, t0 + r): the command of sample k − d − 1; then that of sample k − d.
      const double split = std::min(t0 + r, end);
      if (split > t0) z = carry(z, k - d - 1 >= 0 ? cmd(k - d - 1) : cmd(0), split - t0);
      if (end > split) z = carry(z, cmd(k - d), end - split);
    }
    return z.head(n) - z.segment(n, n);
  }
};

SimulationOptions recorded(double horizon, double step) {
  SimulationOptions o;
  o.settings.horizon = horizon;
  o.settings.step = step;
  o.settings.integrator = Integrator::Rk4;
  o.settings.record_interval = horizon;
  o.settings.divergence_bound = 1e12;
  return o;
}

Scenario moderate(std::mt19937_64& gen, int trial) {
  testing::ClaimScenarioOptions co;
  co.max_states = 3;
  co.gust = false;
  Scenario s = random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)], co);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < s.n(); ++i) {
    s.gains.k_s(i) = 0.2 + 3.0 * u(gen);
    s.gains.beta(i) = u(gen);
  }
  s.x0 = Eigen::VectorXd::Constant(s.n(), 0.3);
  return s;
}

}  // namespace

TEST_CASE("the sampled-data loop equals its exact computation by matrix exponentials", "[simulation][sampled]") {
  std::mt19937_64 gen(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 18; ++trial) {
    Scenario s = moderate(gen, trial);
    s.controller.sample_period = 0.02 + 0.06 * u(gen);
    // No delay, a delay shorter than a sample, and one of several samples and a fraction.
    s.controller.delay = trial % 3 == 0 ? 0.0 : (trial % 3 == 1 ? 0.4 : 2.7) * s.controller.sample_period;
    SjaParameters th = s.theta_hat;
    for (int j = 0; j < s.m(); ++j) {
      th.theta1(j) *= 0.8 + 0.4 * u(gen);
      th.theta2(j) *= 0.8 + 0.4 * u(gen);
    }
    INFO("trial " << trial << ", n = " << s.n() << ", m = " << s.m() << ", T_s = " << s.controller.sample_period
                  << ", tau = " << s.controller.delay);
    const double T = 1.3;
    const SimulationResult r = simulate(s, th, recorded(T, 2e-3));
    REQUIRE(r.status == SimulationStatus::Completed);
    const Eigen::VectorXd exact = ExactSampledLoop(s, th, s.controller.sample_period, s.controller.delay).final_error(T);
    const Eigen::VectorXd got = r.series.e.bottomRows(1).transpose();
    CHECK((got - exact).norm() <= 1e-8 * (1.0 + exact.norm()));
    CHECK_THAT(r.summary.final_error, Catch::WithinAbs(exact.norm(), 1e-8 * (1.0 + exact.norm())));
  }
}

TEST_CASE("a delay alone runs the computer at the integration step", "[simulation][sampled]") {
  std::mt19937_64 gen(78);
  Scenario s = moderate(gen, 1);
  s.controller.delay = 0.013;
  const SimulationOptions o = recorded(0.8, 1e-3);
  REQUIRE(effective_sample_period(s, o.settings) == rk4_run_step(o.settings));
  const SimulationResult r = simulate(s, s.theta_hat, o);
  const Eigen::VectorXd exact = ExactSampledLoop(s, s.theta_hat, rk4_run_step(o.settings), 0.013).final_error(0.8);
  CHECK((r.series.e.bottomRows(1).transpose() - exact).norm() <= 1e-8 * (1.0 + exact.norm()));
}

TEST_CASE("the sampled loop tends to the continuous one at first order in the sample period", "[simulation][sampled]") {
  std::mt19937_64 gen(79);
  for (int trial = 0; trial < 6; ++trial) {
    Scenario s = moderate(gen, trial);
    s.gains.beta.setZero();  // the sign term's chatter would mask the order
    INFO("trial " << trial << ", n = " << s.n() << ", m = " << s.m());
    const double T = 1.0;
    const SimulationResult continuous = simulate(s, s.theta_hat, recorded(T, 1e-4));
    std::vector<double> gap;
    for (double Ts : {0.02, 0.01, 0.005}) {
      Scenario sampled = s;
      sampled.controller.sample_period = Ts;
      const SimulationResult r = simulate(sampled, s.theta_hat, recorded(T, 1e-4));
      gap.push_back((r.series.e.bottomRows(1) - continuous.series.e.bottomRows(1)).norm());
    }
    // Halving T_s halves the gap (ratio 2 within [1.6, 2.5]).
    CHECK(gap[0] / gap[1] > 1.6);
    CHECK(gap[0] / gap[1] < 2.5);
    CHECK(gap[1] / gap[2] > 1.6);
    CHECK(gap[1] / gap[2] < 2.5);
  }
}

TEST_CASE("a sample period with more steps than the budget is bad input naming it", "[simulation][sampled]") {
  std::mt19937_64 gen(80);
  Scenario s = moderate(gen, 0);
  s.controller.sample_period = 1e-7;
  SimulationOptions o = recorded(10.0, 1e-2);
  o.settings.max_steps = 1'000'000;
  CHECK_THROWS_AS(simulate(s, s.theta_hat, o), InputError);
  s.controller.sample_period = -1.0;
  CHECK_THROWS_AS(validate_scenario(s), InputError);
}

namespace {

/// The spectral radius of the one-sample map of the sampled loop, linear when β = 0, θ* = θ̂
/// and the guard is inactive: z_k = [x; x_m; s; c; ∫e] and the commands on their way, built
/// column by column as differences of the affine map (exact for an affine map).
double one_sample_spectral_radius(const Scenario& s, double Ts) {
  const int n = s.n(), m = s.m();
  const Eigen::MatrixXd K = s.B_hat.completeOrthogonalDecomposition().pseudoInverse();
  // With β = 0, θ* = θ̂ and no clipping, u = u_d = K(−(k_s + 1)(e − e0 + γ∫e)).
  const int N = 3 * n;  // x, x_m, ∫e (the sine reference is a bounded input: not part of the map)
  auto step = [&](const Eigen::VectorXd& z) {
    const Eigen::VectorXd x = z.head(n), xm = z.segment(n, n), I = z.segment(2 * n, n), e = x - xm;
    Eigen::VectorXd mu(n);
    for (int i = 0; i < n; ++i) mu(i) = -(s.gains.k_s(i) + 1.0) * (e(i) + s.gains.gamma * I(i));
    const Eigen::VectorXd u = K * mu;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n + 1, 2 * n + 1);
    M.topLeftCorner(n, n) = s.A;
    M.block(0, 2 * n, n, 1) = s.B * u;
    M.block(n, n, n, n) = s.reference.A_m;
    Eigen::VectorXd w(2 * n + 1);
    w << x, xm, 1.0;
    const Eigen::VectorXd next = (M * Ts).exp() * w;
    Eigen::VectorXd out(N);
    out << next.head(2 * n), I + Ts * e;
    return out;
  };
  Eigen::MatrixXd Phi(N, N);
  for (int j = 0; j < N; ++j) Phi.col(j) = step(Eigen::VectorXd::Unit(N, j));
  (void)m;
  return Phi.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("robustness brackets the sample period where the discrete-time loop loses stability",
          "[simulation][sampled][robustness]") {
  std::mt19937_64 gen(81);
  int bracketed = 0;
  for (int trial = 0; trial < 6; ++trial) {
    Scenario s = moderate(gen, trial);
    s.gains.beta.setZero();
    for (int i = 0; i < s.n(); ++i) s.gains.k_s(i) = 5.0 + 20.0 * (i + 1.0) / s.n();
    s.uncertainty.theta1 = RelativeBounds::symmetric(Eigen::VectorXd::Zero(s.m()));
    s.uncertainty.theta2 = RelativeBounds::symmetric(Eigen::VectorXd::Zero(s.m()));
    s.reference.input.kind = ReferenceInput::Kind::Zero;
    s.x0 = Eigen::VectorXd::Constant(s.n(), 0.01);  // the guard stays inactive
    INFO("trial " << trial << ", n = " << s.n() << ", m = " << s.m());
    SampledRobustnessOptions o;
    o.cases = 2;
    o.monte_carlo.simulation = recorded(20.0, 1e-3).settings;
    o.monte_carlo.settings.criterion.tolerance = 1e-3;
    o.period_limit = 2.0;
    o.delay_limit = 0.01;
    o.bisections = 8;
    o.monte_carlo.threads = 2;
    const SampledRobustnessResult r = sampled_robustness(s, o);
    REQUIRE(r.configured_converges());
    REQUIRE(!std::isnan(r.period.largest_passing));
    if (r.period.bracketed()) {
      ++bracketed;
      // T_crit: where the spectral radius of the one-sample map reaches 1 (bisection here, on the
      // eigenvalues).  The first failure cannot lie far below it: at half of it the map
      // contracts fast enough to meet the tolerance well within 20 s.  The last pass may lie a
      // little above it: a mode that grows by a few per cent per sample from a small start can
      // stay below the tolerance over a finite horizon (a run converges over its horizon; it
      // does not prove stability).
      double lo = 0.0, hi = 2.0;
      REQUIRE(one_sample_spectral_radius(s, hi) >= 1.0);
      for (int i = 0; i < 50; ++i) {
        const double mid = 0.5 * (lo + hi);
        (one_sample_spectral_radius(s, mid) < 1.0 ? lo : hi) = mid;
      }
      INFO("T_crit = " << lo << ", bracket [" << r.period.largest_passing << ", " << r.period.smallest_failing << "]");
      CHECK(r.period.largest_passing <= 1.1 * lo);
      CHECK(r.period.smallest_failing >= 0.5 * lo);
      CHECK(r.period.smallest_failing - r.period.largest_passing <= r.period.smallest_failing / 128.0);
    }
  }
  CHECK(bracketed >= 3);
}

TEST_CASE("the spectral radius of the sampled linear part: the one-sample map, and the decay of the exact loop",
          "[simulation][sampled][robustness]") {
  std::mt19937_64 gen(82);
  int compared = 0, decays = 0;
  for (int trial = 0; trial < 6; ++trial) {
    Scenario s = moderate(gen, trial);
    s.gains.beta.setZero();
    s.reference.input.kind = ReferenceInput::Kind::Zero;
    s.xm0.setZero();
    s.x0 = Eigen::VectorXd::Constant(s.n(), 1e-6);  // the guard stays inactive
    const Eigen::VectorXd nominal = Eigen::VectorXd::Ones(s.m());
    INFO("trial " << trial << ", n = " << s.n() << ", m = " << s.m());
    for (double Ts : {0.01, 0.03, 0.06}) {
      // Without a delay: the map of the test built by differences of exact propagation (it also
      // carries x_m, whose modes e^{A_m T_s} lie inside the unit disc).
      const double rho = sampled_spectral_radius(s, nominal, Ts, 0.0);
      const double rho_m = (s.reference.A_m * Ts).exp().eigenvalues().cwiseAbs().maxCoeff();
      CHECK_THAT(std::max(rho, rho_m), Catch::WithinRel(one_sample_spectral_radius(s, Ts), 1e-9));
      ++compared;
      // With delays shorter and longer than a sample: the exact loop decays at the rate ρ per
      // sample (measured over 300 samples, where a dominant complex pair's phase moves the
      // estimate by a few per cent at most).
      for (double delay : {0.37 * Ts, 1.6 * Ts}) {
        const double r = sampled_spectral_radius(s, nominal, Ts, delay);
        if (!(r < 0.97 && r > 0.3)) continue;
        const ExactSampledLoop exact(s, s.theta_hat, Ts, delay);
        const double T1 = 100 * Ts, T2 = 400 * Ts;
        const double measured = std::pow(exact.final_error(T2).norm() / exact.final_error(T1).norm(), 1.0 / 300.0);
        INFO("T_s = " << Ts << ", delay = " << delay << ", rho = " << r << ", measured " << measured);
        CHECK_THAT(measured, Catch::WithinRel(r, 0.03));
        ++decays;
      }
    }
  }
  CHECK(compared == 18);
  CHECK(decays >= 6);
}
