// The verdicts of the review's region, (46)-over-the-box and optimization rows, from results
// built by hand: each case states what the row must say for a given outcome of the stage, so
// the mapping is checked without running the stages (their numbers are compared with
// `sjacert region --json` and `sjacert optimize --json` by tests/cli/review_check.py).
#include <catch2/catch.hpp>

#include <cmath>
#include <regex>
#include <string>

#include "analysis/review/review.hpp"
#include "model/scenario_template.hpp"

using namespace sjacert;

namespace {

ConditionVerdict row(const std::vector<ConditionVerdict>& verdicts, ReviewCondition c) {
  for (const ConditionVerdict& v : verdicts)
    if (v.condition == c) return v;
  FAIL("no verdict for condition " << to_string(c));
  return {};
}

CertifiedSet certified(LyapunovTest test, double radius) {
  CertifiedSet s;
  s.test = test;
  s.status = RegionStatus::Certified;
  s.radius = radius;
  s.binding = RegionLimit::Guard;
  return s;
}

CertifiedSet refused(LyapunovTest test, RegionStatus status, const std::string& message) {
  CertifiedSet s;
  s.test = test;
  s.status = status;
  s.message = message;
  return s;
}

/// A region sweep at c = 1 whose box points (16 vertices and 48 uniform points, seed 5) end
/// with `box_status`.
RegionSweepResult sweep(CertifiedSet paper, CertifiedSet W, RegionStatus box_status) {
  RegionSweepResult r;
  r.seed = 5;
  r.box_vertices = 16;
  r.box_uniform = 48;
  RegionScalePoint p;
  p.scale = 1.0;
  p.point_paper = std::move(paper);
  p.point_W = std::move(W);
  p.box_paper.status = box_status;
  p.box_paper.points = 64;
  p.box_paper.certified_points = box_status == RegionStatus::Certified ? 64 : 10;
  p.box_paper.worst_index = 7;
  p.box_paper.message = "box message";
  r.points.push_back(p);
  return r;
}

}  // namespace

TEST_CASE("review verdicts: stages that did not run are not covered, never a verdict", "[review]") {
  const ReviewResult r;  // nothing run
  const std::vector<ConditionVerdict> v = review_verdicts(r);
  REQUIRE(v.size() == kReviewConditionNames.size());
  for (ReviewCondition c : {ReviewCondition::Region, ReviewCondition::BoxKs, ReviewCondition::Optimization,
                            ReviewCondition::Identification}) {
    CHECK(row(v, c).status == VerdictStatus::NotCovered);
    CHECK(row(v, c).guarantee == GuaranteeKind::None);
    CHECK(std::isnan(row(v, c).value));
  }
  CHECK_THAT(row(v, ReviewCondition::Region).message, Catch::Matchers::Contains("skipped"));
  CHECK_THAT(row(v, ReviewCondition::Identification).message, Catch::Matchers::Contains("sjacert identify"));
}

TEST_CASE("review verdicts: a certified set at c = 1 holds, with the larger radius of the two tests", "[review]") {
  ReviewResult r;
  r.region = sweep(certified(LyapunovTest::Paper, 0.25), certified(LyapunovTest::W, 0.75), RegionStatus::Certified);
  const std::vector<ConditionVerdict> v = review_verdicts(r);
  const ConditionVerdict reg = row(v, ReviewCondition::Region);
  CHECK(reg.status == VerdictStatus::Holds);
  CHECK(reg.guarantee == GuaranteeKind::Verified);  // (33) rests on proven bounds of zeta in time
  CHECK(reg.value == 0.75);
  // The region's sampled box points decide nothing over the box: that row is the box stage's.
  CHECK(row(v, ReviewCondition::BoxKs).status == VerdictStatus::NotCovered);
}

TEST_CASE("review verdicts: no certified set at c = 1 fails, with the reason", "[review]") {
  ReviewResult r;
  r.region = sweep(refused(LyapunovTest::Paper, RegionStatus::BetaFails, "beta fails (paper)"),
                   refused(LyapunovTest::W, RegionStatus::BetaFails, "beta fails (W)"), RegionStatus::BetaFails);
  r.region->first_certified_scale_W = 1e4;  // a larger k_s would be certified: the design is not
  const std::vector<ConditionVerdict> v = review_verdicts(r);
  const ConditionVerdict reg = row(v, ReviewCondition::Region);
  CHECK(reg.status == VerdictStatus::Fails);
  CHECK(reg.guarantee == GuaranteeKind::Verified);
  CHECK(std::isnan(reg.value));
  CHECK_THAT(reg.message, Catch::Matchers::Contains("beta fails (W)"));
  CHECK_THAT(reg.message, Catch::Matchers::Contains("W 10000"));
  // An algebraic refusal is exact.
  r.region = sweep(refused(LyapunovTest::Paper, RegionStatus::NotDominant, "eps <= 0"),
                   refused(LyapunovTest::W, RegionStatus::NotDominant, "eps <= 0"), RegionStatus::NotDominant);
  CHECK(row(review_verdicts(r), ReviewCondition::Region).guarantee == GuaranteeKind::Exact);
}

TEST_CASE("review verdicts: the printed sign of (16) certifies no region", "[review]") {
  ReviewResult r;
  r.configuration.scenario.controller.mu1_sign = Mu1Sign::Paper;
  r.region = sweep(certified(LyapunovTest::Paper, 0.25), certified(LyapunovTest::W, 0.75), RegionStatus::Certified);
  const ConditionVerdict reg = row(review_verdicts(r), ReviewCondition::Region);
  CHECK(reg.status == VerdictStatus::Fails);
  CHECK_THAT(reg.message, Catch::Matchers::Contains("mu1_sign"));
}

TEST_CASE("review verdicts: (46) over the box is the box stage's interval proof or refutation", "[review]") {
  // A box stage whose verified (46) entry holds, is refuted or is undecided: the row follows it,
  // with the verified guarantee; sampled region points never decide it.
  ReviewResult r;
  r.region = sweep(certified(LyapunovTest::Paper, 0.25), certified(LyapunovTest::W, 0.75), RegionStatus::Certified);
  r.box.emplace();
  BoxWorstCase w;
  w.quantity = BoxQuantity::KsMargin;
  w.method = BoxMethod::Verified;
  w.guarantee = "verified (interval branch and bound, 9 boxes)";
  r.box->analysis.ks = {w};
  r.box->p_star_certificate.status = PStarStatus::Bracketed;
  r.box->p_star_certificate.p_star = 0.125;
  const struct {
    bool holds, counterexample;
    VerdictStatus expected;
  } cases[] = {{true, false, VerdictStatus::Holds}, {false, true, VerdictStatus::Fails}, {false, false, VerdictStatus::NotCovered}};
  for (const auto& c : cases) {
    r.box->analysis.ks[0].holds = c.holds;
    r.box->analysis.ks[0].counterexample = c.counterexample;
    const ConditionVerdict ks = row(review_verdicts(r), ReviewCondition::BoxKs);
    CHECK(ks.status == c.expected);
    CHECK(ks.guarantee == GuaranteeKind::Verified);
    CHECK(ks.value == 0.125);
  }
  // Without the box stage the row is not covered.
  r.box.reset();
  CHECK(row(review_verdicts(r), ReviewCondition::BoxKs).status == VerdictStatus::NotCovered);
}

TEST_CASE("review verdicts: the optimization row is its validation verdict", "[review]") {
  ReviewResult r;
  r.optimization.emplace();
  GainOptimizationResult& o = *r.optimization;
  o.evaluations = 6;
  o.training_start.total = 4;
  o.training_start.seed = 1;
  o.validation_start.total = o.validation_best.total = 8;
  o.validation_start.seed = o.validation_best.seed = 2;
  o.validation_start.cost = 1.5;
  o.validation_best.cost = 1.25;
  const struct {
    GainOptimizationStatus status;
    VerdictStatus expected;
  } cases[] = {{GainOptimizationStatus::Improved, VerdictStatus::Holds},
               {GainOptimizationStatus::NoImprovement, VerdictStatus::Holds},
               {GainOptimizationStatus::WorseOnValidation, VerdictStatus::Fails},
               {GainOptimizationStatus::Infeasible, VerdictStatus::Fails}};
  for (const auto& c : cases) {
    o.status = c.status;
    const ConditionVerdict v = row(review_verdicts(r), ReviewCondition::Optimization);
    CHECK(v.status == c.expected);
    CHECK(v.guarantee == GuaranteeKind::Optimized);
    CHECK(v.value == 1.25);
    CHECK(std::regex_search(v.guarantee_text, std::regex(R"(8 cases, seed 2)")));
  }
}

TEST_CASE("a scenario beyond the interval box analysis is reviewed without its box stages, which say why",
          "[review]") {
  // 17 arrays, one more than the interval analysis takes: the point, step and Monte Carlo stages
  // still run; the box, envelope, design and optimization stages are not run, with the reason.
  Configuration c = scenario_template(1, 17);
  c.run.montecarlo.cases = 4;
  c.run.simulation.horizon = 2.0;
  ReviewOptions o;
  o.depth = ReviewDepth::Quick;
  o.skip = {ReviewStage::Region};
  const ReviewResult r = run_review(c, o);
  CHECK(r.point.has_value());
  CHECK(r.monte_carlo.has_value());
  CHECK_FALSE(r.box.has_value());
  CHECK_FALSE(r.design.has_value());
  for (ReviewStage st : {ReviewStage::Box, ReviewStage::Envelope, ReviewStage::Design, ReviewStage::Optimization}) {
    REQUIRE(r.not_run.count(st) == 1);
    CHECK_THAT(r.not_run.at(st), Catch::Contains("plant.B") && Catch::Contains("m <= 16"));
  }
  CHECK(r.not_run.count(ReviewStage::Region) == 0);  // skipped on request, not ruled out
  bool box_row = false;
  for (const ConditionVerdict& v : r.verdicts)
    if (v.condition == ReviewCondition::BoxDominance) {
      box_row = true;
      CHECK(v.status == VerdictStatus::NotCovered);
      CHECK_THAT(v.message, Catch::Contains("17 arrays"));
    }
  CHECK(box_row);
}
