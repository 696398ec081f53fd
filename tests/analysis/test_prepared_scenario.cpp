// One prepared scenario (analysis/certificate/prepared_scenario.hpp) and its views: each view
// gives the numbers of the same evaluator built from the scenario alone, bit for bit, and the
// views of one share its samples (the certifiers, the box's analyzer and the region's).  Over
// loops of several shapes, n = 1 included.
#include <stdexcept>
#include <utility>

#include <catch2/catch.hpp>

#include "analysis/box/envelope.hpp"
#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/certificate/point_certificate.hpp"
#include "analysis/certificate/prepared_scenario.hpp"
#include "analysis/region/attraction_region.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// θ* = θ̂ (1 + d) with every d_j = `d`.
SjaParameters deviated(const Scenario& s, double d) {
  return point_from_deviation(s, Eigen::VectorXd::Constant(s.m(), d), "deviation");
}

/// Bit-for-bit equal, NaN equal to NaN (a quantity undefined in both).
bool same(double a, double b) { return a == b || (a != a && b != b); }

}  // namespace

TEST_CASE("the views of one prepared scenario give the numbers of evaluators built alone, and share its samples",
          "[certificate][prepared]") {
  for (const auto& [n, m] : {std::pair{1, 1}, std::pair{1, 3}, std::pair{2, 2}, std::pair{3, 6}, std::pair{4, 5}}) {
    const Scenario s = testing::shaped_loop(n, m);
    INFO(n << " states, " << m << " arrays");
    const CertificationOptions co;
    const auto prepared = prepare_scenario(s, certifier_sampling(co), true);
    const Certifier shared(prepared, co), alone(s, co);
    const PointCertifier point_shared(prepare_scenario(s)), point_alone(s);
    const EnvelopeAnalyzer box_shared(prepared), box_alone(s);
    // One set of samples behind the views of one prepared scenario.
    CHECK(&shared.samples() == &prepared->samples);
    CHECK(&box_shared.samples() == &prepared->samples);
    CHECK(&box_shared.zeta_blocks() == &shared.zeta_blocks());
    for (double d : {-0.3, 0.0, 0.25}) {
      INFO("deviation " << d);
      const SjaParameters theta = deviated(s, d);
      const CertificationResult a = shared.analyze(theta), b = alone.analyze(theta);
      CHECK(a.status == b.status);
      CHECK(a.message == b.message);
      CHECK(same(a.dominance.epsilon, b.dominance.epsilon));
      CHECK(same(a.beta.required, b.beta.required));
      CHECK(same(a.beta.required_no_gust, b.beta.required_no_gust));
      CHECK(same(a.ks.margin, b.ks.margin));
      CHECK(same(a.ks.W_min_eig, b.ks.W_min_eig));
      const PointCertificate p = point_shared.evaluate(theta), q = point_alone.evaluate(theta);
      CHECK(same(p.epsilon, q.epsilon));
      CHECK(same(p.beta_required, q.beta_required));
      CHECK(same(p.zeta_Nd1, q.zeta_Nd1));
    }
    BoxAnalysisOptions bo;
    bo.optimized = false;
    bo.verified = false;
    const BoxAnalysis x = box_shared.analyze(deviation_box(s, 0.2), bo), y = box_alone.analyze(deviation_box(s, 0.2), bo);
    REQUIRE(x.epsilon.size() == y.epsilon.size());
    for (std::size_t k = 0; k < x.epsilon.size(); ++k) CHECK(same(x.epsilon[k].worst, y.epsilon[k].worst));
    REQUIRE(x.beta.size() == y.beta.size());
    for (std::size_t k = 0; k < x.beta.size(); ++k) CHECK(same(x.beta[k].worst, y.beta[k].worst));
  }
}

TEST_CASE("a view refuses a scenario prepared for other options", "[certificate][prepared]") {
  const Scenario s = testing::shaped_loop(2, 3);
  // Without the samples without the gust, a Certifier cannot state β without it.
  CHECK_THROWS_AS(Certifier(prepare_scenario(s), CertificationOptions{}), std::invalid_argument);
  CertificationOptions coarse;
  coarse.sampling.relative_tolerance = 1e-3;
  const auto prepared = prepare_scenario(s, certifier_sampling(CertificationOptions{}), true);
  CHECK_THROWS_AS(Certifier(prepared, coarse), std::invalid_argument);
  DisturbanceSamplingOptions other;
  other.relative_tolerance = 1e-3;
  CHECK_THROWS_AS(PointCertifier(prepare_scenario(s, other)), std::invalid_argument);
  CHECK_NOTHROW(Certifier(prepared, CertificationOptions{}));
}

TEST_CASE("the region's analyzer as a view of a prepared scenario gives the numbers of one built alone",
          "[certificate][prepared][region]") {
  for (const auto& [n, m] : {std::pair{1, 1}, std::pair{2, 2}, std::pair{3, 6}}) {
    const Scenario s = testing::shaped_loop(n, m);
    INFO(n << " states, " << m << " arrays");
    // The review's prepared scenario: with the samples without the gust too, and of the
    // scenario with its sample period and delay, which the region's certificate does not read.
    Scenario sampled = s;
    sampled.controller.sample_period = 0.01;
    sampled.controller.delay = 0.002;
    const auto prepared = prepare_scenario(sampled, certifier_sampling(CertificationOptions{}), true);
    const AttractionRegionAnalyzer shared(prepared), alone(s);
    CHECK(&shared.certifier().prepared() == prepared.get());
    CHECK(shared.certifier().order() == alone.certifier().order());
    CHECK(shared.radius_method() == alone.radius_method());
    for (double d : {-0.3, 0.0, 0.25}) {
      INFO("deviation " << d);
      const SjaParameters theta = deviated(s, d);
      const RegionPoint a = shared.prepare(theta, s.gains.beta), b = alone.prepare(theta, s.gains.beta);
      CHECK(a.status == b.status);
      CHECK(a.message == b.message);
      CHECK(same(a.certificate.epsilon, b.certificate.epsilon));
      CHECK(same(a.certificate.beta_required, b.certificate.beta_required));
      CHECK(same(a.guard_level, b.guard_level));
      CHECK(same(a.guard_radius, b.guard_radius));
      for (double c : {0.5, 1.0, 4.0})
        for (LyapunovTest test : {LyapunovTest::Paper, LyapunovTest::W}) {
          const CertifiedSet x = shared.certified_set(a, c * s.gains.k_s, test),
                             y = alone.certified_set(b, c * s.gains.k_s, test);
          CHECK(x.status == y.status);
          CHECK(same(x.test_margin, y.test_margin));
          CHECK(same(x.radius, y.radius));
          CHECK(same(x.level, y.level));
        }
    }
  }
}
