// Certification of one parameter point: X = I at the nominal point, a point without an S·T
// factorization, the two readings of Assumption 3, a point that passes everything, and the
// fast point path against the full analysis.
#include <catch2/catch.hpp>

#include <random>

#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// Two arrays on two states with B = [[1, 2], [1, 1]] and K = B⁻¹: X = B diag(λ) B⁻¹ has
/// X_11 = 2λ2 − λ1 and det X = λ1λ2, so the first minor changes sign with λ while X stays
/// similar to diag(λ).
Scenario two_by_two() {
  return parse_scenario(R"(
[scenario]
name = "two-by-two"
[plant]
A = [[-1.0, 0.2], [0.1, -2.0]]
B = [[1.0, 2.0], [1.0, 1.0]]
[sja]
theta1_hat = [10.0, 20.0]
theta2_hat = [5.0, 5.0]
[reference]
A_m = [[-2.0, 0.0], [0.0, -3.0]]
B_m = [1.0, 0.5]
[gains]
k_s = [1.0, 1.0]
beta = [1.0, 1.0]
gamma = 1.0
[initial]
x0 = [0.0, 0.0]
)",
                        "two_by_two.toml");
}

/// A scalar loop chosen by hand so that every condition holds at the nominal point:
/// A = −1, γ = 1 ⇒ M = [1 − γ(A + γ), A + γ] = [1, 0], ρ2 = 1, λ0 = 1, so (46) needs k_s > 1/4.
Scenario scalar_certifiable() {
  return parse_scenario(R"(
[scenario]
name = "scalar"
[plant]
A = [[-1.0]]
B = [[2.0]]
[sja]
theta1_hat = [10.0]
theta2_hat = [5.0]
[reference]
A_m = [[-2.0]]
B_m = [1.0]
[gains]
k_s = [0.5]
beta = [100.0]
gamma = 1.0
[initial]
x0 = [0.0]
)",
                        "scalar.toml");
}

}  // namespace

TEST_CASE("X = I and epsilon = 1 at the nominal point with full-row-rank B", "[analysis][certification]") {
  for (const Scenario& s : {load_preset("bantam"), load_preset("bantam-b33"), testing::small_2x4()}) {
    INFO(s.name);
    const Certifier c(s);
    const CertificationResult r = c.analyze(nominal_point(s));
    const Eigen::Index n = s.n();
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    CHECK((r.X - I).norm() <= 1e-12);
    REQUIRE(r.decomposition.exists());
    CHECK((r.decomposition.S - I).norm() <= 1e-12);
    CHECK((r.decomposition.T - I).norm() <= 1e-12);
    CHECK(r.dominance.epsilon == Approx(1.0).epsilon(1e-12));
    CHECK(r.dominance.Q == Approx(1.0).epsilon(1e-12));
    CHECK(r.assumption3.minors_positive);
    CHECK(r.assumption3.symmetric_part_positive_definite);
    // β bound (33) with ε = 1 and S = I: ζ + ζ'/γ exactly.
    CHECK(r.beta.required ==
          Approx(r.beta.zeta.Nd1.value + r.beta.zeta.Nd1_dot.value / s.gains.gamma).epsilon(1e-12));
    CHECK(r.beta.margins.size() == s.n());
  }
  // A random full-row-rank B with other sizes.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), p(1.0, 30.0);
  Scenario s = testing::small_2x4();
  s.B = s.B_hat = Eigen::MatrixXd::NullaryExpr(2, 4, [&] { return u(rng); });
  s.theta_hat.theta1 = Eigen::VectorXd::NullaryExpr(4, [&] { return p(rng); });
  const CertificationResult r = analyze(s, nominal_point(s));
  CHECK((r.X - Eigen::MatrixXd::Identity(2, 2)).norm() <= 1e-12);
  CHECK(r.dominance.epsilon == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("a point without an S*T factorization is a result, not an error", "[analysis][certification]") {
  const Scenario s = two_by_two();
  const Certifier c(s);
  // λ = (3, 1): X_11 = 2·1 − 3 < 0.
  const CertificationResult r = c.analyze(point_from_deviation(s, Eigen::Vector2d(2.0, 0.0), "deviation"));
  CHECK_FALSE(r.decomposition.exists());
  CHECK(r.decomposition.failed_minor == 0);
  CHECK(r.decomposition.minors(0) == Approx(-1.0));
  CHECK_FALSE(r.certified());
  CHECK_FALSE(r.conditions_evaluated);
  REQUIRE(r.failing.size() == 1);
  CHECK(r.failing[0] == CertificationCondition::Decomposition);
  CHECK_FALSE(r.assumption3.minors_positive);
}

TEST_CASE("Assumption 3: positive minors with an indefinite symmetric part", "[analysis][certification]") {
  const Scenario s = two_by_two();
  // λ = (1, 3): X = [[5, −4], [2, −1]], minors 5 and 3, ½(X + Xᵀ) indefinite.
  const CertificationResult r = analyze(s, point_from_deviation(s, Eigen::Vector2d(0.0, 2.0), "deviation"));
  CHECK(r.X.isApprox((Eigen::Matrix2d() << 5.0, -4.0, 2.0, -1.0).finished(), 1e-12));
  CHECK(r.decomposition.exists());
  CHECK(r.assumption3.minors_positive);
  CHECK_FALSE(r.assumption3.symmetric_part_positive_definite);
  CHECK(r.assumption3.symmetric_part_min_eig < 0.0);
  CHECK(r.assumption3.used == "leading principal minors");
  CHECK((r.decomposition.S * r.decomposition.T - r.X).norm() <= 1e-12);
}

TEST_CASE("a hand-made scalar loop is certified, and failing one condition names it", "[analysis][certification]") {
  Scenario s = scalar_certifiable();
  CertificationResult r = analyze(s, nominal_point(s));
  CHECK(r.ks.rho2 == Approx(1.0).epsilon(1e-12));
  CHECK(r.ks.lambda0 == 1.0);
  CHECK(r.ks.passed);
  CHECK(r.ks.W_passed);
  CHECK(r.beta.passed);
  CHECK(r.certified());
  CHECK(r.certified_with_W);
  CHECK(r.failing.empty());
  // (46) exactly at its threshold k_s = 1/4: ρ2 = 1 does not depend on k_s when T = I (n = 1).
  CHECK(r.ks.scaling.c_lower == Approx(0.25 / s.gains.k_s(0)).epsilon(1e-8));
  // β below the bound.
  s.gains.beta(0) = 0.5 * r.beta.required;
  r = analyze(s, nominal_point(s));
  CHECK_FALSE(r.certified());
  REQUIRE(r.failing.size() == 1);
  CHECK(r.failing[0] == CertificationCondition::Beta);
  CHECK(r.beta.margins(0) == Approx(0.5));
}

TEST_CASE("bad parameter points are input errors naming the option", "[analysis][certification]") {
  const Scenario s = load_preset("bantam");
  CHECK_THROWS_AS(point_from_deviation(s, Eigen::VectorXd::Zero(5), "--deviation"), InputError);
  CHECK_THROWS_WITH(point_from_deviation(s, Eigen::VectorXd::Constant(6, -1.0), "--deviation"),
                    Catch::Contains("--deviation"));
  SjaParameters p = nominal_point(s);
  p.theta1(2) = -1.0;
  CHECK_THROWS_WITH(validate_point(s, p, "--theta1", "--theta2"), Catch::Contains("--theta1"));
  Scenario singular = s;
  singular.B_hat.row(0).setZero();
  CHECK_THROWS_AS(Certifier(singular), InputError);
}

TEST_CASE("the fast point path agrees with the full certification", "[analysis][certification][fast]") {
  const Scenario s = load_preset("bantam");
  const Certifier c(s);
  PointEvaluator ev(s);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> d(-0.357, 0.357);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::VectorXd dev = Eigen::VectorXd::NullaryExpr(s.m(), [&] { return d(rng); });
    const SjaParameters theta = point_from_deviation(s, dev, "deviation");
    const CertificationResult full = c.analyze(theta);
    const PointAnalysis& p = ev.evaluate_theta1(theta.theta1);
    CHECK((ev.X() - full.X).norm() <= 1e-14 * full.X.norm());
    CHECK(p.exists() == full.decomposition.exists());
    if (!p.exists()) {
      CHECK(p.failed_minor == full.decomposition.failed_minor);
      continue;
    }
    CHECK((ev.st().S() - full.decomposition.S).norm() <= 1e-13);
    CHECK((ev.st().T() - full.decomposition.T).norm() <= 1e-13);
    CHECK(p.epsilon == Approx(full.dominance.epsilon).margin(1e-13));
    CHECK(p.Q == Approx(full.dominance.Q).margin(1e-13));
    CHECK(p.dominance_passed() == full.dominance.passed());
    const double beta = ev.beta_required(c.zeta_blocks());
    if (full.dominance.passed()) {
      CHECK(beta == Approx(full.beta.required).epsilon(1e-12));
      ++compared;
    } else {
      CHECK(std::isinf(beta));
    }
  }
  CHECK(compared > 0);
}

TEST_CASE("the sign of mu1' printed in (16) certifies nothing, and the simulation agrees", "[analysis][certification]") {
  // The 1x1 loop of the regression report: A = -2, B = 1, k_s = 5, beta = 20, gamma = 0.5.
  Scenario s = scalar_certifiable();
  s.A(0, 0) = -2.0;
  s.B(0, 0) = s.B_hat(0, 0) = 1.0;
  s.gains.k_s(0) = 5.0;
  s.gains.beta(0) = 20.0;
  s.gains.gamma = 0.5;
  s.x0(0) = 1.0;
  const SimulationOptions sim = testing::simulation_for(10.0);
  // With the convergent sign every condition holds and the error decays.
  s.controller.mu1_sign = Mu1Sign::Convergent;
  const CertificationResult good = analyze(s, nominal_point(s));
  REQUIRE(good.certified());
  const SimulationResult converging = simulate(s, nominal_point(s), sim);
  CHECK(converging.summary.final_error < 1e-3);
  // The printed sign: the same matrices, conditions (21), (33), (46) unchanged, yet the error
  // grows; the verdict must be "not certified" and name the sign.
  s.controller.mu1_sign = Mu1Sign::Paper;
  const CertificationResult bad = analyze(s, nominal_point(s));
  CHECK_FALSE(bad.certified());
  CHECK_FALSE(bad.certified_with_W);
  REQUIRE_FALSE(bad.failing.empty());
  CHECK(bad.failing.front() == CertificationCondition::ControllerSign);
  CHECK(bad.message.find("mu1_sign") != std::string::npos);
  const SimulationResult wrong = simulate(s, nominal_point(s), sim);
  CHECK((wrong.status != SimulationStatus::Completed || wrong.summary.final_error > 1.0));
}
