// controller.state_order: certifying a scenario in a state order is certifying the scenario
// whose matrices were permuted by hand, and design's best design, written as a configuration
// and read back, certifies to the p* design reported.
#include <cmath>
#include <numeric>
#include <vector>

#include <catch2/catch.hpp>

#include "analysis/region/attraction_region.hpp"
#include "analysis/certificate/certification.hpp"
#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "analysis/optimization/gain_optimization.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "model/allocation.hpp"
#include "model/scenario_io.hpp"
#include "model/state_order.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;
using Catch::Matchers::WithinAbs;

namespace {

/// P with P(i, order[i]) = 1, built here rather than by the library.
Eigen::MatrixXd hand_permutation(const std::vector<int>& order) {
  const auto n = static_cast<Eigen::Index>(order.size());
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) P(i, order[static_cast<std::size_t>(i)]) = 1.0;
  return P;
}

/// The closed loop in x' = P x, by matrix products (the second route): A' = P A Pᵀ, B' = P B,
/// K' = K Pᵀ, and the state vectors and diagonal gains multiplied by P.
Scenario permuted_by_hand(const Scenario& s, const std::vector<int>& order, const Eigen::MatrixXd& K) {
  const Eigen::MatrixXd P = hand_permutation(order);
  Scenario t = s;
  t.A = P * s.A * P.transpose();
  t.B = P * s.B;
  t.B_hat = P * s.B_hat;
  t.reference.A_m = P * s.reference.A_m * P.transpose();
  t.reference.B_m = P * s.reference.B_m;
  if (s.gust.enabled) t.gust.direction = P * s.gust.direction;
  t.gains.k_s = P * s.gains.k_s;
  t.gains.beta = P * s.gains.beta;
  t.x0 = P * s.x0;
  t.xm0 = P * s.xm0;
  t.controller.allocation = K * P.transpose();
  return t;
}

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

}  // namespace

TEST_CASE("a state_order key certifies like the scenario permuted by hand", "[state_order]") {
  const Scenario s = load_preset("bantam");
  const std::vector<int> order{2, 0, 1};
  Scenario keyed = s;
  keyed.controller.state_order = order;
  validate_scenario(keyed);
  const Scenario hand = permuted_by_hand(s, order, allocation_matrix(s));
  const Eigen::MatrixXd P = hand_permutation(order);

  SECTION("the point certificate") {
    const SjaParameters theta = point_from_deviation(s, Eigen::VectorXd::LinSpaced(s.m(), -0.2, 0.15), "test");
    const CertificationResult a = analyze(keyed, theta), b = analyze(hand, theta);
    const CertificationResult plain = analyze(s, theta);
    REQUIRE(a.conditions_evaluated);
    REQUIRE(b.conditions_evaluated);
    CHECK(a.state_order == order);
    CHECK(plain.state_order == std::vector<int>{0, 1, 2});
    // X' = P X Pᵀ: the ordering conjugates X and nothing else ...
    CHECK(relative_difference(a.X, P * plain.X * P.transpose()) < 1e-14);
    CHECK(relative_difference(a.X, b.X) < 1e-14);
    // ... but the unpivoted factorization is not the permuted one: the order changes S and T.
    CHECK(relative_difference(a.decomposition.S, P * plain.decomposition.S * P.transpose()) > 1e-3);
    CHECK(relative_difference(a.decomposition.S, b.decomposition.S) < 1e-12);
    CHECK(relative_difference(a.decomposition.T, b.decomposition.T) < 1e-12);
    CHECK_THAT(a.dominance.epsilon, WithinAbs(b.dominance.epsilon, 1e-12));
    CHECK_THAT(a.dominance.Q, WithinAbs(b.dominance.Q, 1e-12));
    CHECK_THAT(a.beta.zeta.Nd1.value, WithinAbs(b.beta.zeta.Nd1.value, 1e-9 * b.beta.zeta.Nd1.value));
    CHECK_THAT(a.beta.required, WithinAbs(b.beta.required, 1e-9 * b.beta.required));
    CHECK((a.beta.given - b.beta.given).norm() == 0.0);
    CHECK_THAT(a.ks.rho2, WithinAbs(b.ks.rho2, 1e-9 * b.ks.rho2));
    CHECK_THAT(a.ks.W_min_eig, WithinAbs(b.ks.W_min_eig, 1e-9));
    CHECK(a.failing == b.failing);
    CHECK(a.certified() == b.certified());
  }

  SECTION("the box analysis and p*") {
    const EnvelopeAnalyzer ka(keyed), ha(hand);
    // B' and K' are the same numbers by either route (a permutation only moves entries), so
    // the rigorous p* is the same bit for bit.
    const PStarResult a = ka.p_star(BoxCondition::Dominance), b = ha.p_star(BoxCondition::Dominance);
    CHECK(a.p_star == b.p_star);
    CHECK(a.p_fail == b.p_fail);
    // K recomputed as pinv(P B̂) = pinv(B̂) Pᵀ (P is orthogonal) differs from K Pᵀ in rounding
    // only: the bracket still holds the same true p*.
    Scenario pinv = hand;
    pinv.controller.allocation.reset();
    const PStarResult c = EnvelopeAnalyzer(pinv).p_star(BoxCondition::Dominance);
    CHECK_THAT(c.p_star, WithinAbs(a.p_star, PStarOptions{}.tolerance));
    // And it is design's p* of that ordering.
    DesignOptions o;
    o.allocation = false;
    o.validate = false;
    const DesignResult r = design(s, o);
    const auto it = std::find_if(r.orderings.begin(), r.orderings.end(),
                                 [&](const OrderingResult& x) { return x.order == order; });
    REQUIRE(it != r.orderings.end());
    CHECK(it->p_star.p_star == a.p_star);
    const ParameterBox box = scenario_box(s);
    BoxAnalysisOptions bo;
    bo.optimized = false;
    const BoxAnalysis x = ka.analyze(box, bo), y = ha.analyze(box, bo);
    REQUIRE(x.epsilon.size() == y.epsilon.size());
    for (std::size_t k = 0; k < x.epsilon.size(); ++k) CHECK(x.epsilon[k].worst == y.epsilon[k].worst);
    CHECK(x.verified_dominance == y.verified_dominance);
  }

  SECTION("the attraction region: gains given in the configured order") {
    // Without the gust the guard leaves room for a certified set at high gains.
    Scenario calm = keyed, calm_hand = hand;
    calm.gust.enabled = calm_hand.gust.enabled = false;
    const AttractionRegionAnalyzer ka(calm), ha(calm_hand);
    const SjaParameters theta = nominal_point(s);
    const double required = ka.certificate(theta).beta_required;
    REQUIRE(std::isfinite(required));
    CHECK_THAT(required, WithinAbs(ha.certificate(theta).beta_required, 1e-9 * required));
    // Unequal diagonal gains, so that giving them in the wrong order would show.
    const Eigen::VectorXd beta = required * Eigen::VectorXd::LinSpaced(s.n(), 1.1, 2.0);
    const Eigen::VectorXd k_s = 1e5 * s.gains.k_s;
    const RegionPoint pa = ka.prepare(theta, beta), pb = ha.prepare(theta, P * beta);
    REQUIRE(pb.status == RegionStatus::Certified);
    CHECK(pa.status == pb.status);
    CHECK((pa.beta - beta).norm() == 0.0);  // reported in the configured order
    CHECK_THAT(pa.guard_level, WithinAbs(pb.guard_level, 1e-9 * std::abs(pb.guard_level)));
    REQUIRE(pa.guard_radius_point.size() == s.n());
    CHECK((P * pa.guard_radius_point - pb.guard_radius_point).norm() < 1e-6 * pb.guard_radius_point.norm());
    for (const LyapunovTest test : {LyapunovTest::Paper, LyapunovTest::W}) {
      const CertifiedSet a = ka.certified_set(pa, k_s, test);
      const CertifiedSet b = ha.certified_set(pb, P * k_s, test);
      CHECK(a.status == b.status);
      CHECK_THAT(a.test_margin, WithinAbs(b.test_margin, 1e-9 * std::max(1.0, std::abs(b.test_margin))));
      if (std::isfinite(b.radius)) CHECK_THAT(a.radius, WithinAbs(b.radius, 1e-8 * b.radius));
      // The limiting e(0) comes back in the configured order.
      if (a.boundary_point.size() == s.n() && b.boundary_point.size() == s.n())
        CHECK((P * a.boundary_point - b.boundary_point).norm() < 1e-6 * b.boundary_point.norm());
    }
  }
}

TEST_CASE("the identity state_order changes nothing, bit for bit", "[state_order]") {
  const Scenario s = load_preset("bantam");
  Scenario keyed = s;
  keyed.controller.state_order = std::vector<int>{0, 1, 2};
  const SjaParameters theta = point_from_deviation(s, Eigen::VectorXd::Constant(s.m(), 0.1), "test");
  const CertificationResult a = analyze(keyed, theta), b = analyze(s, theta);
  CHECK(a.X == b.X);
  CHECK(a.decomposition.S == b.decomposition.S);
  CHECK(a.beta.required == b.beta.required);
  CHECK(a.ks.rho2 == b.ks.rho2);
  CHECK(EnvelopeAnalyzer(keyed).p_star(BoxCondition::Dominance).p_star ==
        EnvelopeAnalyzer(s).p_star(BoxCondition::Dominance).p_star);
}

TEST_CASE("permuting a scenario that has a state order keeps its analysis", "[state_order]") {
  // permute_scenario renames the states; the state order follows, so in_state_order gives the
  // same analysed scenario from either.
  // (An explicit K, so that both sides permute the same numbers: pinv(P B̂) is pinv(B̂) Pᵀ only up
  // to rounding.)
  Scenario s = load_preset("bantam");
  s.controller.allocation = allocation_matrix(s);
  s.controller.state_order = std::vector<int>{1, 2, 0};
  const Scenario t = permute_scenario(s, {2, 0, 1});
  const Scenario a = in_state_order(s), b = in_state_order(t);
  CHECK(a.A == b.A);
  CHECK(a.B == b.B);
  CHECK(a.gains.k_s == b.gains.k_s);
  CHECK(*a.controller.allocation == *b.controller.allocation);
  CHECK_FALSE(a.controller.state_order.has_value());
  // Idempotent: a scenario already in its state order stays as it is.
  const Scenario c = in_state_order(a);
  CHECK(c.A == a.A);
  CHECK(*c.controller.allocation == *a.controller.allocation);
}

TEST_CASE("design's best design, written out and read back, certifies to design's p*", "[state_order][design]") {
  const Configuration c = load_preset_configuration("bantam");
  DesignOptions o;
  o.validate = false;
  o.optimizer.global_max_evaluations = 120;
  o.optimizer.local_max_evaluations = 60;
  const DesignResult r = design(c.scenario, o);
  REQUIRE(r.best_p_star > 0.0);
  // The written configuration, read back as a file would be, through the text.
  const Configuration written = parse_configuration(configuration_to_toml(design_configuration(c, r)), "design.toml");
  REQUIRE(written.scenario.controller.state_order);
  CHECK(*written.scenario.controller.state_order == r.best_order);
  REQUIRE(written.scenario.controller.allocation);
  CHECK(*written.scenario.controller.allocation == r.best_K);  // full precision: the same doubles
  // certify's p* (the box analyzer of the written scenario) against design's own.
  const PStarResult p = EnvelopeAnalyzer(written.scenario).p_star(BoxCondition::Dominance, o.p_star);
  CHECK(p.p_star == r.best_p_star);
}

TEST_CASE("optimize's certificate constraints with a state order are those of the scenario permuted by hand",
          "[state_order][optimize]") {
  const Configuration c = load_preset_configuration("bantam");
  const std::vector<int> order{2, 0, 1};
  Scenario keyed = c.scenario;
  keyed.controller.state_order = order;
  validate_scenario(keyed);
  const Scenario hand = permuted_by_hand(c.scenario, order, allocation_matrix(c.scenario));
  GainOptimizationOptions o = gain_optimization_options(c.run);
  o.simulation.horizon = 3.0;
  o.problem.train_cases = 3;
  o.problem.validate_cases = 3;
  o.budget = 3;
  // Every certificate constraint, at the corners of the training box.
  o.problem.ks_condition = KsConstraint::W;
  o.problem.beta_condition = BetaConstraint::WithoutGust;
  o.problem.certificate_points = CertificatePoints::Corners;
  o.problem.min_p_star = 0.1;
  const GainOptimizationResult a = optimize_gains(keyed, o), b = optimize_gains(hand, o);
  // The start is the same controller in both coordinates: the same certificate rows ...
  const CertificateSummary& x = a.certificate_start;
  const CertificateSummary& y = b.certificate_start;
  CHECK(x.points == y.points);
  CHECK(x.points == 1 << c.scenario.m());
  CHECK(x.decomposition == y.decomposition);
  CHECK(x.dominance == y.dominance);
  CHECK(x.beta_with_gust == y.beta_with_gust);
  CHECK(x.beta_without_gust == y.beta_without_gust);
  CHECK(x.ks_paper == y.ks_paper);
  CHECK(x.ks_W == y.ks_W);
  auto close = [](double p, double q) {
    return (std::isinf(p) && p == q) || std::abs(p - q) <= 1e-9 * std::max(1.0, std::abs(q));
  };
  CHECK(close(x.beta_required_with_gust, y.beta_required_with_gust));
  CHECK(close(x.beta_required_without_gust, y.beta_required_without_gust));
  CHECK(close(x.ks_margin, y.ks_margin));
  CHECK(close(x.W_min_eig, y.W_min_eig));
  REQUIRE(x.p_star);
  REQUIRE(y.p_star);
  CHECK(*x.p_star == *y.p_star);  // B' and K' are the same numbers by either route
  // ... the same constraint values at the start ...
  REQUIRE(a.constraints.size() == b.constraints.size());
  for (std::size_t k = 0; k < a.constraints.size(); ++k) {
    INFO(a.constraints[k].description);
    CHECK(a.constraints[k].kind == b.constraints[k].kind);
    CHECK(close(a.constraints[k].start, b.constraints[k].start));
  }
  // ... and the same simulations, up to the rounding of the permuted products.
  CHECK(close(a.training_start.cost, b.training_start.cost));
  // Without the key the order-dependent rows differ (the unpivoted S·T depends on the order).
  const GainOptimizationResult plain = optimize_gains(c.scenario, o);
  CHECK_FALSE((close(plain.certificate_start.ks_margin, x.ks_margin) &&
               close(plain.certificate_start.W_min_eig, x.W_min_eig) &&
               close(plain.certificate_start.beta_required_without_gust, x.beta_required_without_gust)));
}
