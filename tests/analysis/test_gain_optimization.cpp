// Gain optimization: a known optimum of a closed-form cost, constraints, determinism, and
// validation figures recomputed from a fresh Monte Carlo run.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "analysis/optimization/gain_optimization.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "reports/gain_optimization_report.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

// --- The scalar loop of testing::scalar_second_order(), in closed form ----------------------
// ẍ + c1 ẋ + c0 x = 0 with c1 = k, c0 = kγ (k = k_s + 1), x(0) = x0, ẋ(0) = 0.
//
// Tracking: J = ∫₀^∞ x² dt = z0ᵀ P z0 with AᵀP + PA = −diag(1, 0), A = [[0, 1], [−c0, −c1]]:
// p11 = (c0 + c1²)/(2 c0 c1), so J(k) = x0² (kγ + k²)/(2 k² γ) = (x0²/2)(1/k + 1/γ).
double tracking_integral_exact(double k, double gamma, double x0) { return 0.5 * x0 * x0 * (1.0 / k + 1.0 / gamma); }

// Effort: u = u_d = ẋ (b = 1), so peak |u| = max_t |ẋ(t)|, at the zero of ẍ.
//  overdamped (k > 4γ), roots s1 > s2: ẋ = s1 s2 x0 (e^{s2 t} − e^{s1 t})/(s1 − s2), extremum at
//    t* = ln(s2/s1)/(s1 − s2);
//  underdamped: ẋ = −(ωn² x0/ωd) e^{−ζωn t} sin ωd t, extremum at tan(ωd t*) = ωd/(ζωn);
//  critical (k = 4γ), s = −k/2: ẋ = −s² x0 t e^{st}, extremum |x0||s|/e at t* = −1/s.
double peak_rate_exact(double k, double gamma, double x0) {
  const double disc = k * k - 4.0 * k * gamma;
  if (disc > 0.0) {
    const double r = std::sqrt(disc), s1 = 0.5 * (-k + r), s2 = 0.5 * (-k - r);
    const double t = std::log(s2 / s1) / (s1 - s2);
    return std::abs(s1 * s2 * x0 / (s1 - s2) * (std::exp(s2 * t) - std::exp(s1 * t)));
  }
  if (disc == 0.0) return std::abs(x0) * 0.5 * k / std::exp(1.0);
  const double wn = std::sqrt(k * gamma), zeta = k / (2.0 * wn), wd = wn * std::sqrt(1.0 - zeta * zeta);
  const double t = std::atan2(wd, zeta * wn) / wd;
  return wn * wn * std::abs(x0) / wd * std::exp(-zeta * wn * t) * std::sin(wd * t);
}

/// Golden-section minimum of a unimodal f on [a, b].
double golden_min(const std::function<double(double)>& f, double a, double b) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  while (b - a > 1e-12 * (1.0 + std::abs(a))) {
    if (f(c) < f(d)) b = d;
    else a = c;
    c = b - g * (b - a);
    d = a + g * (b - a);
  }
  return 0.5 * (a + b);
}

GainOptimizationOptions scalar_options(const Configuration& c) {
  GainOptimizationOptions o = gain_optimization_options(c.run);
  o.threads = 1;
  o.budget = 80;
  return o;
}

/// The q-quantile, type 7, written again here (not the library's).
double quantile7(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1.0) * q;
  const auto i = static_cast<std::size_t>(h);
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (h - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

}  // namespace

TEST_CASE("the optimizer finds the closed-form optimum of the scalar loop in k_s", "[analysis][optimize]") {
  const Configuration c = testing::scalar_second_order();
  const Scenario& s = c.scenario;
  const double gamma = s.gains.gamma, x0 = s.x0(0), k0 = s.gains.k_s(0) + 1.0;
  // The cost with both scales taken at the start (all training cases are the same case):
  // C(k) = J(k)/J(k0) + w_u·P(k)/P(k0); J decreases and P increases in k, the sum is unimodal.
  const double w = c.run.optimize.weight_peak_u;
  auto cost = [&](double k) {
    return tracking_integral_exact(k, gamma, x0) / tracking_integral_exact(k0, gamma, x0) +
           w * peak_rate_exact(k, gamma, x0) / peak_rate_exact(k0, gamma, x0);
  };
  REQUIRE(c.run.optimize.k_s);
  const GainBounds k_bounds = *c.run.optimize.k_s;
  const double k_best = golden_min(cost, 1.0 + k_bounds.min, 1.0 + k_bounds.max);
  REQUIRE(k_best - 1.0 > 1.5 * k_bounds.min);  // an interior optimum
  REQUIRE(k_best - 1.0 < 0.5 * k_bounds.max);

  for (const auto& [global, local] : {std::pair{GlobalAlgorithm::Crs2, LocalAlgorithm::Bobyqa},
                                      std::pair{GlobalAlgorithm::DirectL, LocalAlgorithm::Sbplx},
                                      std::pair{GlobalAlgorithm::None, LocalAlgorithm::Cobyla}}) {
    GainOptimizationOptions o = scalar_options(c);
    o.global = global;
    o.local = local;
    const GainOptimizationResult r = optimize_gains(s, o);
    INFO(to_string(global) << "+" << to_string(local) << ": " << r.message << " / " << r.search.message);
    CHECK(r.status == GainOptimizationStatus::Improved);
    // The simulated cost differs from the closed form by the rectangle rule of ∫x² dt (an
    // O(h) offset, the same for every k) and RK4's error: k_s to 1 %, the cost to 0.1 %.
    CHECK(r.best.gains.k_s(0) == Approx(k_best - 1.0).epsilon(1e-2));
    CHECK(r.training_best.cost == Approx(cost(k_best)).epsilon(1e-3));
    CHECK(r.training_start.cost == Approx(1.0 + w).epsilon(1e-12));  // the scales are the start's
    CHECK(r.best.gains.beta(0) == 0.0);  // zero-width bounds stay fixed
    CHECK(r.best.gains.gamma == gamma);
    CHECK(r.evaluations <= o.budget);
    CHECK(r.search.evaluations == r.evaluations);  // the start is the search's first point
    // J by the simulation: the closed form plus the rectangle rule's offset h·x0²/2.
    CHECK(r.training_start.tracking_integral ==
          Approx(tracking_integral_exact(k0, gamma, x0) + 0.5 * c.run.simulation.step * x0 * x0).epsilon(1e-4));
    CHECK(r.training_start.peak_u == Approx(peak_rate_exact(k0, gamma, x0)).epsilon(1e-5));
  }
}

TEST_CASE("an infeasible start ends feasible on the constraint boundary", "[analysis][optimize]") {
  // peak v = θ̂1/(θ̂2 − max u_d) with max u_d = P(k) (x0 < 0: u_d = ẋ ≥ 0): v ≤ v_max is
  // P(k) ≤ θ̂2 − θ̂1/v_max, i.e. k ≤ k_v since P increases with k.  With v_max set from k_v = 3
  // and the unconstrained optimum above 3, the constrained optimum is k_s = k_v − 1 = 2.
  Configuration c = testing::scalar_second_order();
  Scenario& s = c.scenario;
  const double gamma = s.gains.gamma, x0 = s.x0(0);
  const double k_v = 3.0;
  const double v_max = s.theta_hat.theta1(0) / (s.theta_hat.theta2(0) - peak_rate_exact(k_v, gamma, x0));
  s.gains.k_s(0) = 10.0;  // infeasible start: P(11) > P(3)
  c.run.optimize.v_max = v_max;
  const double w = c.run.optimize.weight_peak_u;
  const double k0 = s.gains.k_s(0) + 1.0;
  auto cost = [&](double k) {
    return tracking_integral_exact(k, gamma, x0) / tracking_integral_exact(k0, gamma, x0) +
           w * peak_rate_exact(k, gamma, x0) / peak_rate_exact(k0, gamma, x0);
  };
  REQUIRE(golden_min(cost, 1.1, 21.0) > k_v);
  for (const auto& [global, local] : {std::pair{GlobalAlgorithm::Crs2, LocalAlgorithm::Bobyqa},
                                      std::pair{GlobalAlgorithm::None, LocalAlgorithm::Cobyla},
                                      std::pair{GlobalAlgorithm::Isres, LocalAlgorithm::Cobyla}}) {
    GainOptimizationOptions o = scalar_options(c);
    o.global = global;
    o.local = local;
    o.budget = 150;
    const GainOptimizationResult r = optimize_gains(s, o);
    INFO(to_string(global) << "+" << to_string(local) << ": " << r.message << " / " << r.search.message);
    // v_max, then (46) and W > 0, which the start satisfies and keep_certificate keeps (they
    // do not bind: (46) is k_s > 1/4, W > 0 is k_s > 0).
    REQUIRE(r.constraints.size() == 3);
    CHECK(r.constraints[0].kind == ConstraintKind::PeakVoltage);
    CHECK(r.constraints[0].origin == ConstraintOrigin::Requested);
    CHECK(r.constraints[0].start > 0.0);
    for (const ConstraintValue& v : r.constraints) CHECK(v.best <= 0.0);
    CHECK(r.constraints[1].kind == ConstraintKind::KsPaper);
    CHECK(r.constraints[2].kind == ConstraintKind::KsW);
    CHECK(r.status == GainOptimizationStatus::Improved);
    CHECK(r.training_best.peak_v <= v_max);
    CHECK(r.best.gains.k_s(0) == Approx(k_v - 1.0).epsilon(2e-2));
  }
}

TEST_CASE("a problem without a feasible point is reported as infeasible", "[analysis][optimize]") {
  Configuration c = testing::scalar_second_order();
  // At t = 0, u_d = 0 and v = θ̂1/θ̂2: no gain can keep peak v below that.
  c.run.optimize.v_max = 0.5 * c.scenario.theta_hat.theta1(0) / c.scenario.theta_hat.theta2(0);
  GainOptimizationOptions o = scalar_options(c);
  o.budget = 30;
  const GainOptimizationResult r = optimize_gains(c.scenario, o);
  CHECK(r.status == GainOptimizationStatus::Infeasible);
  CHECK(r.constraints[0].best > 0.0);
  CHECK(r.message.find("infeasible") != std::string::npos);

  // p* depends on K only: a p* requirement above the start's is decided without a search.
  Configuration b = load_preset_configuration("bantam");
  b.run.optimize.min_p_star = 0.9;
  GainOptimizationOptions ob = gain_optimization_options(b.run);
  ob.simulation.horizon = 3.0;
  ob.problem.train_cases = 2;
  ob.problem.validate_cases = 2;
  const GainOptimizationResult q = optimize_gains(b.scenario, ob);
  CHECK(q.status == GainOptimizationStatus::Infeasible);
  CHECK(q.search.evaluations == 0);
  REQUIRE(q.certificate_start.p_star.has_value());
  CHECK(*q.certificate_start.p_star < 0.9);
  CHECK(q.constraints[0].start == Approx((0.9 - *q.certificate_start.p_star) / 0.9));
}

TEST_CASE("the k_s condition as a constraint moves the optimum to its closed-form boundary", "[analysis][optimize]") {
  // n = 1, X = ΩK = 1: S = T = 1, T̄ = 0, so M = [1 − γ(a + γ), a + γ] = [0, 1] for a = 0, γ = 1,
  // ρ2 = 1 and (46) reads λ0 = 1 > 1/(4 k_s): k_s > 1/4.  With a tracking-free cost that prefers
  // small k_s (effort only), the constrained optimum is k_s = 1/4.
  Configuration c = testing::scalar_second_order();
  c.run.optimize.weight_tracking = 0.0;
  c.run.optimize.ks_condition = KsConstraint::Paper;
  c.run.optimize.keep_certificate = false;  // the requested constraint alone
  c.run.optimize.k_s = GainBounds{0.01, 20.0};
  GainOptimizationOptions o = scalar_options(c);
  o.global = GlobalAlgorithm::None;
  o.local = LocalAlgorithm::Cobyla;
  const GainOptimizationResult r = optimize_gains(c.scenario, o);
  INFO(r.message << " / " << r.search.message);
  CHECK(r.best.gains.k_s(0) == Approx(0.25).epsilon(1e-3));
  CHECK(r.constraints[0].best <= 0.0);
}

TEST_CASE("a certificate condition of the start is kept by default: (46) stops the effort-only optimum at 1/4",
          "[analysis][optimize]") {
  // As above, but nothing requested: the start k_s = 1 satisfies (46) (k_s > 1/4) and W > 0
  // (W = diag(γ, k_s) for this loop, so k_s > 0), and keep_certificate keeps both.
  Configuration c = testing::scalar_second_order();
  c.run.optimize.weight_tracking = 0.0;
  c.run.optimize.k_s = GainBounds{0.01, 20.0};
  REQUIRE(c.run.optimize.keep_certificate);  // the default
  REQUIRE(c.run.optimize.ks_condition == KsConstraint::Off);
  GainOptimizationOptions o = scalar_options(c);
  o.global = GlobalAlgorithm::None;
  o.local = LocalAlgorithm::Cobyla;
  const GainOptimizationResult r = optimize_gains(c.scenario, o);
  INFO(r.message << " / " << r.search.message);
  REQUIRE(r.certificate_start.points == 1);
  CHECK(r.certificate_start.ks_paper == 1);
  CHECK(r.certificate_start.ks_W == 1);
  std::vector<ConstraintKind> kinds;
  for (const ConstraintValue& v : r.constraints) {
    kinds.push_back(v.kind);
    CHECK(v.origin == ConstraintOrigin::Kept);
    CHECK(v.best <= 0.0);
  }
  CHECK(kinds == std::vector<ConstraintKind>{ConstraintKind::KsPaper, ConstraintKind::KsW});
  CHECK(r.best.gains.k_s(0) == Approx(0.25).epsilon(2e-3));  // COBYLA with two constraints: to 0.2 %
  CHECK(r.best.gains.k_s(0) > 0.25);  // strict: (46) holds at the best gains, not only c <= 0
  CHECK(r.certificate_best.ks_paper == 1);
  CHECK(r.certificate_lost.empty());
  CHECK(r.status == GainOptimizationStatus::Improved);

  // Turned off, the effort-only optimum is the lower bound, where (46) fails: the verdict says
  // so first, whatever the costs.
  c.run.optimize.keep_certificate = false;
  GainOptimizationOptions off = scalar_options(c);
  off.global = GlobalAlgorithm::None;
  off.local = LocalAlgorithm::Cobyla;
  const GainOptimizationResult q = optimize_gains(c.scenario, off);
  INFO(q.message);
  CHECK(q.constraints.empty());
  CHECK(q.best.gains.k_s(0) < 0.25);
  CHECK(q.training_best.cost < q.training_start.cost);
  CHECK(q.certificate_lost == std::vector<CertificateCondition>{CertificateCondition::KsPaper});
  CHECK(q.status == GainOptimizationStatus::CertificateLost);
  const std::string text = gain_optimization_text(c.scenario, q);
  CHECK(text.rfind("CERTIFICATE LOST: the best gains fail the k_s condition (46)", 0) == 0);
  const nlohmann::json j = gain_optimization_json(c.scenario, q);
  CHECK(j["status"] == "certificate_lost");
  CHECK(j["certificate_lost"] == nlohmann::json::array({"ks_paper"}));
}

TEST_CASE("the start is the best unless something feasible and strictly better was found", "[analysis][optimize]") {
  Configuration c = testing::scalar_second_order();
  const Scenario& s = c.scenario;
  const double gamma = s.gains.gamma, x0 = s.x0(0), k0 = s.gains.k_s(0) + 1.0;
  const double w = c.run.optimize.weight_peak_u;
  auto cost = [&](double k) {
    return tracking_integral_exact(k, gamma, x0) / tracking_integral_exact(k0, gamma, x0) +
           w * peak_rate_exact(k, gamma, x0) / peak_rate_exact(k0, gamma, x0);
  };
  SECTION("explicit bounds that exclude the start and hold nothing better") {
    // The cost is unimodal with its minimum below k = 16: on k_s in [15, 20] it increases, and
    // its smallest value there is above the start's.
    REQUIRE(golden_min(cost, 1.1, 21.0) < 16.0);
    REQUIRE(cost(16.0) > cost(k0));
    c.run.optimize.k_s = GainBounds{15.0, 20.0};
    for (int budget : {3, 40}) {
      GainOptimizationOptions o = scalar_options(c);
      o.budget = budget;
      const GainOptimizationResult r = optimize_gains(s, o);
      INFO("budget " << budget << ": " << r.message);
      CHECK(r.start_outside_bounds == std::vector<std::string>{"k_s[1]"});
      CHECK(r.best.gains.k_s == r.start.gains.k_s);  // not moved into the box
      CHECK(r.training_best.cost == r.training_start.cost);
      CHECK(r.status == GainOptimizationStatus::NoImprovement);
      CHECK(r.best_at_bounds.empty());
    }
  }
  SECTION("default bounds around the start and a budget too small to improve") {
    // Default (relative) bounds: the start k_s = 1 is inside [1/100, 100]; three evaluations.
    c.run.optimize.k_s.reset();
    GainOptimizationOptions o = scalar_options(c);
    o.budget = 3;
    const GainOptimizationResult r = optimize_gains(s, o);
    INFO(r.message);
    REQUIRE(r.ranges.size() == 3);
    CHECK(r.ranges[0].min == 1.0 / 100.0);
    CHECK(r.ranges[0].max == 100.0);
    CHECK(r.start_outside_bounds.empty());
    CHECK(r.training_best.cost <= r.training_start.cost);
    if (r.status == GainOptimizationStatus::NoImprovement) CHECK(r.best.gains.k_s == r.start.gains.k_s);
  }
}

TEST_CASE("bantam with large gains: the best keeps (33) and W > 0 and costs no more than the start",
          "[analysis][optimize]") {
  // The reported case: k_s = [2000, 3000, 46000], beta = 2000, step 2e-5, horizon 3 s.  Once the
  // default bounds were bantam's absolute ones (k_s <= 1000, beta <= 100): the start was moved
  // into them, and the best lost (33) (beta_required ~ 754 with the gust) and W > 0 at a cost
  // several times the start's.
  Configuration c = load_preset_configuration("bantam");
  c.scenario.gains.k_s = Eigen::Vector3d(2000.0, 3000.0, 46000.0);
  c.scenario.gains.beta = Eigen::Vector3d::Constant(2000.0);
  GainOptimizationOptions o = gain_optimization_options(c.run);
  o.simulation.step = 2e-5;
  o.simulation.horizon = 3.0;
  o.problem.train_cases = 3;
  o.problem.validate_cases = 3;
  o.budget = 8;
  const GainOptimizationResult r = optimize_gains(c.scenario, o);
  INFO(r.message);
  CHECK(r.start_outside_bounds.empty());
  for (const VariableRange& v : r.ranges) {
    INFO(v.name);
    CHECK(v.min == v.start / 100.0);
    CHECK(v.max == v.start * 100.0);
  }
  REQUIRE(r.certificate_start.points == 1);
  REQUIRE(r.certificate_start.beta_with_gust == 1);
  REQUIRE(r.certificate_start.ks_W == 1);
  CHECK(r.training_best.cost <= r.training_start.cost);
  CHECK(r.certificate_best.beta_with_gust == 1);
  CHECK(r.certificate_best.beta_without_gust == 1);
  CHECK(r.certificate_best.ks_W == 1);
  CHECK(r.certificate_lost.empty());
  CHECK(r.status != GainOptimizationStatus::CertificateLost);
}

TEST_CASE("the same seeds give bit-identical gains for any thread count", "[analysis][optimize]") {
  Configuration c = load_preset_configuration("bantam");
  GainOptimizationOptions o = gain_optimization_options(c.run);
  o.simulation.horizon = 4.0;
  o.problem.train_cases = 6;
  o.problem.validate_cases = 6;
  o.budget = 14;
  o.threads = 1;
  const GainOptimizationResult a = optimize_gains(c.scenario, o);
  o.threads = 2;
  const GainOptimizationResult b = optimize_gains(c.scenario, o);
  const GainOptimizationResult d = optimize_gains(c.scenario, o);
  for (const GainOptimizationResult* r : {&b, &d}) {
    CHECK(r->best.gains.k_s == a.best.gains.k_s);
    CHECK(r->best.gains.beta == a.best.gains.beta);
    CHECK(r->best.gains.gamma == a.best.gains.gamma);
    CHECK(r->training_best.cost == a.training_best.cost);
    CHECK(r->validation_best.cost == a.validation_best.cost);
    CHECK(r->evaluations == a.evaluations);
  }
  CHECK(a.evaluations <= o.budget);
  // A different optimizer seed is a different search (CRS2 is stochastic).
  o.seed = 2;
  const GainOptimizationResult e = optimize_gains(c.scenario, o);
  CHECK_FALSE((e.best.gains.k_s == a.best.gains.k_s && e.best.gains.beta == a.best.gains.beta));
}

TEST_CASE("the progress reports the start's certificate before the search, and the time left counts the p* work",
          "[analysis][optimize]") {
  Configuration c = load_preset_configuration("bantam");
  for (const bool vary : {false, true}) {
    GainOptimizationOptions o = gain_optimization_options(c.run);
    o.simulation.horizon = 2.0;
    o.problem.train_cases = 3;
    o.problem.validate_cases = 3;
    o.problem.vary_allocation = vary;
    o.budget = 4;
    std::vector<GainOptimizationStage> stages;
    GainOptimizationProgress at_certificate;
    o.progress = [&](const GainOptimizationProgress& p) {
      stages.push_back(p.stage);
      if (p.stage == GainOptimizationStage::Certificate) at_certificate = p;
    };
    (void)optimize_gains(c.scenario, o);
    REQUIRE(stages.size() >= 4);
    CHECK(stages[0] == GainOptimizationStage::Start);
    CHECK(stages[1] == GainOptimizationStage::Certificate);
    CHECK(std::count(stages.begin(), stages.end(), GainOptimizationStage::Certificate) == 1);
    CHECK(stages[stages.size() - 2] == GainOptimizationStage::Validation);
    CHECK(at_certificate.evaluations == 1);
    CHECK(at_certificate.certificate_seconds >= 0.0);
    CHECK(at_certificate.certificate_repeated == vary);
    if (!vary) CHECK(at_certificate.evaluation_certificate_seconds == 0.0);
  }
  // The estimate, in closed form: 7 evaluations left of 2 + 0.5 s, validation 2 x (3/2) x 2 s,
  // and the best's certificate again (3 s) only when it is repeated.
  GainOptimizationProgress p;
  p.budget = 8;
  p.evaluations = 1;
  p.certificate_seconds = 3.0;
  p.certificate_repeated = true;
  CHECK(estimated_seconds_left(p, 2.0, 2.5, 2, 3) == Approx(7 * 2.5 + 6.0 + 3.0));
  p.certificate_repeated = false;
  CHECK(estimated_seconds_left(p, 2.0, 2.5, 2, 3) == Approx(7 * 2.5 + 6.0));
}

TEST_CASE("the validation figures are those of a fresh Monte Carlo run with the printed gains", "[analysis][optimize]") {
  const Configuration c = load_preset_configuration("bantam");
  GainOptimizationOptions o = gain_optimization_options(c.run);
  o.simulation.horizon = 5.0;
  o.problem.train_cases = 5;
  o.problem.validate_cases = 9;
  o.problem.validate_deviation = 0.4;
  o.budget = 10;
  const GainOptimizationResult r = optimize_gains(c.scenario, o);

  // The gains as printed (gains.toml) on top of the preset.
  const Configuration printed = parse_configuration(
      {preset_layer("bantam"), ConfigurationText{gains_toml(c.scenario, r), "gains.toml"}});
  CHECK(printed.scenario.gains.k_s == r.best.gains.k_s);
  CHECK(printed.scenario.gains.gamma == r.best.gains.gamma);

  // Both studies again, set up here from the settings alone.
  auto study = [&](const Scenario& s, std::int64_t cases, std::uint64_t seed, double d) {
    MonteCarloOptions mo;
    mo.settings.cases = cases;
    mo.settings.seed = seed;
    mo.settings.criterion = c.run.montecarlo.criterion;
    mo.simulation = c.run.simulation;
    mo.simulation.horizon = 5.0;
    if (d >= 0.0) {
      const RelativeBounds b = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), d));
      mo.box = DeviationBox{b, b};
    }
    return run_monte_carlo(s, mo);
  };
  const OptimizeSettings& p = c.run.optimize;
  const MonteCarloResult train_start = study(c.scenario, 5, p.train_seed, -1.0);
  const MonteCarloResult valid_best = study(printed.scenario, 9, p.validate_seed, 0.4);
  auto figures = [&](const MonteCarloResult& m, auto f) {
    std::vector<double> v;
    for (const MonteCarloCase& k : m.cases) v.push_back(f(k.simulation.summary));
    return quantile7(v, p.quantile);
  };
  auto J = [](const SimulationSummary& m) { return m.rms_error * m.rms_error * m.end_time; };
  auto tracking_term = [&](double ref) {  // with the documented penalty of an unconverged case
    std::vector<double> v;
    for (const MonteCarloCase& k : valid_best.cases)
      v.push_back(std::min(J(k.simulation.summary) / ref, p.failure_cost) + (k.converged ? 0.0 : p.unconverged_cost));
    return quantile7(v, p.quantile);
  };
  auto U = [](const SimulationSummary& m) { return m.peak_u; };
  auto V = [](const SimulationSummary& m) { return m.peak_v; };
  auto C = [](const SimulationSummary& m) { return m.clipped_time / 5.0; };
  for (const MonteCarloResult* m : {&train_start, &valid_best})
    for (const MonteCarloCase& k : m->cases) REQUIRE(k.simulation.status == SimulationStatus::Completed);
  const double J_ref = figures(train_start, J), u_ref = figures(train_start, U), v_ref = figures(train_start, V);
  auto ratio = [&](double ref, auto f) { return [ref, f](const SimulationSummary& m) { return f(m) / ref; }; };
  const double cost = p.weight_tracking * tracking_term(J_ref) +
                      p.weight_peak_u * figures(valid_best, ratio(u_ref, U)) +
                      p.weight_peak_v * figures(valid_best, ratio(v_ref, V)) + p.weight_clipped * figures(valid_best, C);
  CHECK(r.validation_best.converged == valid_best.converged);
  CHECK(r.validation_best.total == 9);
  CHECK(r.validation_best.seed == p.validate_seed);
  CHECK(r.validation_best.tracking_integral == Approx(figures(valid_best, J)).epsilon(1e-12));
  CHECK(r.validation_best.cost == Approx(cost).epsilon(1e-12));
  CHECK(r.scales.tracking == Approx(J_ref).epsilon(1e-12));
  CHECK(r.validate_box.theta1.max_deviation() == 0.4);
}

TEST_CASE("invalid options name the field", "[analysis][optimize]") {
  const Configuration c = load_preset_configuration("bantam");
  auto rejected = [&](GainOptimizationOptions o, const std::string& key) {
    try {
      o.validate(c.scenario);
      FAIL("accepted " << key);
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find(key) != std::string::npos);
      // An option of the call (no dot) is kept apart, for the command line to name its flag.
      if (key.find('.') == std::string::npos) CHECK(e.option_name() == key);
    }
  };
  GainOptimizationOptions o = gain_optimization_options(c.run);
  o.budget = 2;
  rejected(o, "budget");
  o = gain_optimization_options(c.run);
  o.problem.vary_epsilon_sat = true;
  o.problem.epsilon_sat = {0.5, 50.0};  // above θ̂2
  rejected(o, "optimize.epsilon_sat_bounds");
  o = gain_optimization_options(c.run);
  o.global = GlobalAlgorithm::None;
  o.local = LocalAlgorithm::None;
  rejected(o, "algorithm");
  o = gain_optimization_options(c.run);
  o.problem.validate_seed = o.problem.train_seed;
  rejected(o, "optimize.validate_seed");
}
