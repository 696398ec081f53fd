// The verdicts of the review's region, (46)-over-the-box and optimization rows, from results
// built by hand: each case states what the row must say for a given outcome of the stage, so
// the mapping is checked without running the stages (their numbers are compared with
// `sjacert region --json` and `sjacert optimize --json` by tests/cli/review_check.py).  The
// robustness rows against a second method: the worst case found re-simulated and judged by the
// criterion's definition, and the linear loop's stability from the eigenvalues of its state
// matrix built here from A, B, the allocation and the gains, at θ̂ and every corner.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <vector>
#include <regex>
#include <string>

#include "analysis/review/review.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/allocation.hpp"
#include "model/scenario_io.hpp"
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

/// The closed loop's linear part [x; ∫e] with θ1* = λ∘θ̂1, from its definition (README
/// "margins"): ẋ = A x + B u with u = −Λ K (k_s + I)(e + γ∫e) once the sign term of μ1 is
/// removed; the reference model enters as an input, so for stability e = x, and the state
/// matrix is [A − BΛKD, −γBΛKD; I, 0].
Eigen::MatrixXd linear_loop(const Scenario& s, const Eigen::VectorXd& lambda) {
  const Eigen::Index n = s.n();
  const Eigen::MatrixXd F =
      s.B * lambda.asDiagonal() * allocation_matrix(s) * (s.gains.k_s.array() + 1.0).matrix().asDiagonal();
  Eigen::MatrixXd M(2 * n, 2 * n);
  M << s.A - F, -s.gains.gamma * F, Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Zero(n, n);
  return M;
}

/// Whether the linear loop is Hurwitz at θ̂ and at every corner of the θ1 box.
bool linear_loop_stable_over_corners(const Scenario& s) {
  const int m = s.m();
  for (long v = -1; v < (1L << m); ++v) {  // v = -1: θ̂
    Eigen::VectorXd lambda = Eigen::VectorXd::Ones(m);
    if (v >= 0)
      for (int j = 0; j < m; ++j)
        lambda(j) = (v >> j) & 1L ? 1.0 + s.uncertainty.theta1.plus(j) : 1.0 - s.uncertainty.theta1.minus(j);
    if (linear_loop(s, lambda).eigenvalues().real().maxCoeff() >= 0.0) return false;
  }
  return true;
}

/// The review of the robustness stage alone (quick).
ReviewResult robustness_review(const Configuration& c) {
  ReviewOptions o;
  o.depth = ReviewDepth::Quick;
  for (const auto& [stage, name] : kReviewStageNames)
    if (stage != ReviewStage::Robustness) o.skip.insert(stage);
  return run_review(c, o);
}

}  // namespace

TEST_CASE("review verdicts: stages that did not run are not covered, never a verdict", "[review]") {
  const ReviewResult r;  // nothing run
  const std::vector<ConditionVerdict> v = review_verdicts(r);
  REQUIRE(v.size() == kReviewConditionNames.size());
  for (ReviewCondition c : {ReviewCondition::Region, ReviewCondition::BoxKs, ReviewCondition::Optimization,
                            ReviewCondition::Falsification, ReviewCondition::LoopMargins,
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
  // 33 arrays, one more than the interval analysis takes: the point, step and Monte Carlo stages
  // still run; the box, envelope, design and optimization stages are not run, with the reason.
  Configuration c = scenario_template(1, 33);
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
    CHECK_THAT(r.not_run.at(st), Catch::Contains("plant.B") && Catch::Contains("m <= 32"));
  }
  CHECK(r.not_run.count(ReviewStage::Region) == 0);  // skipped on request, not ruled out
  bool box_row = false;
  for (const ConditionVerdict& v : r.verdicts)
    if (v.condition == ReviewCondition::BoxDominance) {
      box_row = true;
      CHECK(v.status == VerdictStatus::NotCovered);
      CHECK_THAT(v.message, Catch::Contains("33 arrays"));
    }
  CHECK(box_row);
}

TEST_CASE("review robustness: the falsification row is the worst case re-simulated and judged by the criterion",
          "[review]") {
  Configuration c = scenario_template(2, 3);
  c.run.simulation.horizon = 4.0;
  const ReviewResult r = robustness_review(c);
  REQUIRE(r.robustness.has_value());
  CHECK(r.plan.falsification.budget == kQuickFalsifyBudget);
  CHECK(r.plan.falsification.measure == FalsifyMeasure::TailError);
  const FalsifyResult& f = r.robustness->falsification;
  CHECK(f.simulations <= kQuickFalsifyBudget);
  // The worst case, replayed from its scenario with the configured integration.
  SimulationOptions so;
  so.settings = c.run.simulation;
  so.tail_fraction = c.run.montecarlo.criterion.tail_fraction;
  const SimulationResult again = simulate(f.worst, f.worst.theta_true, so);
  CHECK(again.summary.tail_max_error == f.value);
  // The criterion's definition: completed at a stable step, max ||e|| over the tail below the tolerance.
  const bool converges = again.status == SimulationStatus::Completed && again.step_stability != StepStability::Unstable &&
                         again.summary.tail_max_error < c.run.montecarlo.criterion.tolerance;
  // The recorded samples of the tail lie within the summary's maximum (taken at every step).
  const TimeSeries& ts = again.series;
  const double tail_start = (1.0 - so.tail_fraction) * c.run.simulation.horizon;
  for (Eigen::Index k = 0; k < ts.samples(); ++k)
    if (ts.t(k) >= tail_start) CHECK(ts.e.row(k).norm() <= f.value * (1.0 + 1e-12));
  const ConditionVerdict v = row(r.verdicts, ReviewCondition::Falsification);
  CHECK(v.status == (converges ? VerdictStatus::Holds : VerdictStatus::Fails));
  CHECK(v.guarantee == GuaranteeKind::Optimized);
  CHECK(v.value == f.value);
  CHECK_THAT(v.guarantee_text, Catch::Matchers::Contains("nothing is proven"));
  // A worst case that does not converge fails the row.
  ReviewResult bad = r;
  bad.robustness->falsification.worst_converged = false;
  CHECK(row(review_verdicts(bad), ReviewCondition::Falsification).status == VerdictStatus::Fails);
}

TEST_CASE("review robustness: the loop_margins row is the linear loop's eigenvalues at theta_hat and the corners",
          "[review]") {
  Configuration c = scenario_template(2, 3);
  c.run.simulation.horizon = 4.0;
  ReviewResult r = robustness_review(c);
  REQUIRE(r.robustness.has_value());
  const Scenario& s = r.configuration.scenario;
  REQUIRE(r.robustness->margins.points.size() == 1 + (1u << 3));  // θ̂ and every corner
  const bool stable = linear_loop_stable_over_corners(s);
  ConditionVerdict v = row(r.verdicts, ReviewCondition::LoopMargins);
  CHECK(v.status == (stable ? VerdictStatus::Holds : VerdictStatus::Fails));
  CHECK(v.guarantee == GuaranteeKind::Sampled);
  CHECK_THAT(v.guarantee_text, Catch::Matchers::Contains("9 points, no seed"));
  if (stable) CHECK(v.value == r.robustness->margins.disk_margin);
  // A strongly unstable plant with weak gains: the linear loop is unstable at some point.
  Scenario u = s;
  u.A += 40.0 * Eigen::MatrixXd::Identity(s.n(), s.n());
  u.gains.k_s = Eigen::VectorXd::Constant(s.n(), 0.01);
  REQUIRE_FALSE(linear_loop_stable_over_corners(u));
  r.configuration.scenario = u;
  r.robustness->margins = loop_margins(u, r.plan.margins);
  v = row(review_verdicts(r), ReviewCondition::LoopMargins);
  CHECK(v.status == VerdictStatus::Fails);
  CHECK(v.value_name == "spectral_abscissa");
  CHECK(v.value >= 0.0);
}

TEST_CASE("review robustness: a scenario beyond the interval box analysis gets the margins of two corners",
          "[review]") {
  // 17 arrays: 2^17 corners exceed what `sjacert margins` evaluates, so the stage takes θ̂ and
  // the two uniform corners, as the command does, and says so in its guarantee.
  Configuration c = scenario_template(1, 17);
  c.run.simulation.horizon = 2.0;
  const ReviewResult r = robustness_review(c);
  REQUIRE(r.robustness.has_value());
  CHECK(r.not_run.count(ReviewStage::Robustness) == 0);
  CHECK_FALSE(r.robustness->margins.corners_all);
  CHECK(r.robustness->margins.points.size() == 3);
  const ConditionVerdict v = row(r.verdicts, ReviewCondition::LoopMargins);
  CHECK_THAT(v.guarantee_text, Catch::Matchers::Contains("two uniform corners"));
  CHECK(v.status != VerdictStatus::NotCovered);
}

TEST_CASE("review robustness: the sampled_data row is the configured computer's cases re-simulated one by one",
          "[review]") {
  Configuration c = scenario_template(2, 3);
  c.run.simulation.horizon = 4.0;
  ReviewResult r = robustness_review(c);
  REQUIRE(r.robustness.has_value());
  const SampledRobustnessResult& d = r.robustness->sampled_data;
  CHECK(d.cases == kQuickSampledCases);
  auto converged_cases = [&](const Scenario& s) {
    // Each case of the set, drawn as the Monte Carlo draws it and simulated alone.
    const MonteCarloOptions& mo = r.plan.sampled_data.monte_carlo;
    SimulationOptions so;
    so.settings = mo.simulation;
    so.tail_fraction = mo.settings.criterion.tail_fraction;
    so.recording = SeriesRecording::Off;
    std::int64_t n = 0;
    const DeviationBox box = scenario_deviation_box(s);
    for (std::int64_t k = 0; k < d.cases; ++k) {
      const SimulationResult one = simulate(s, draw_case(s, box, mo.settings.seed, static_cast<std::uint64_t>(k)), so);
      n += one.status == SimulationStatus::Completed && one.step_stability != StepStability::Unstable &&
           one.summary.tail_max_error < mo.settings.criterion.tolerance;
    }
    return n;
  };
  CHECK(d.configured_converged == converged_cases(r.configuration.scenario));
  ConditionVerdict v = row(r.verdicts, ReviewCondition::SampledData);
  CHECK(v.status == (d.configured_converges() ? VerdictStatus::Holds : VerdictStatus::Fails));
  CHECK(v.guarantee == GuaranteeKind::Sampled);
  CHECK(v.value == d.period.largest_passing);
  REQUIRE(d.period.bracketed());
  // Every case converges at the largest sample period found, and some case fails at the first failure.
  Scenario at = r.configuration.scenario;
  at.controller.sample_period = d.period.largest_passing;
  CHECK(converged_cases(at) == d.cases);
  at.controller.sample_period = d.period.smallest_failing;
  CHECK(converged_cases(at) < d.cases);
  // A computer slower than the first failure fails the row.
  at.controller.sample_period = d.period.smallest_failing;
  Configuration slow = c;
  slow.scenario = at;
  const ReviewResult rs = robustness_review(slow);
  CHECK(row(rs.verdicts, ReviewCondition::SampledData).status == VerdictStatus::Fails);
}

TEST_CASE("the review's stages side by side give the stages' own results, with one monotone progress",
          "[review]") {
  // Second method: each stage's entry point run alone with the review's plan.
  Configuration c = load_preset_configuration("bantam");
  c.run.simulation.horizon = 5.0;
  ReviewOptions o;
  o.depth = ReviewDepth::Quick;
  o.skip = {ReviewStage::Envelope, ReviewStage::Design, ReviewStage::Optimization};
  std::atomic<int> inside{0};
  bool overlapped = false;
  std::vector<ReviewProgress> reports;
  o.progress = [&](const ReviewProgress& p) {
    overlapped = overlapped || inside.fetch_add(1) != 0;
    reports.push_back(p);
    inside.fetch_sub(1);
  };
  const ReviewResult r = run_review(c, o);
  CHECK_FALSE(overlapped);  // the sink is never called concurrently
  REQUIRE(reports.size() >= 2);
  for (std::size_t k = 1; k < reports.size(); ++k) CHECK(reports[k].fraction >= reports[k - 1].fraction);
  CHECK(reports.back().fraction == 1.0);
  for (std::size_t k = 1; k < r.timings.size(); ++k) CHECK(r.timings[k - 1].stage < r.timings[k].stage);

  const Scenario& s = r.configuration.scenario;
  REQUIRE(r.monte_carlo);
  const MonteCarloResult mc = run_monte_carlo(s, r.plan.monte_carlo);
  REQUIRE(mc.cases.size() == r.monte_carlo->cases.size());
  for (std::size_t k = 0; k < mc.cases.size(); ++k)
    CHECK(mc.cases[k].simulation.summary.tail_max_error == r.monte_carlo->cases[k].simulation.summary.tail_max_error);
  REQUIRE(r.region);
  const RegionSweepResult region = sweep_region(s, r.plan.region);
  REQUIRE(region.points.size() == r.region->points.size());
  REQUIRE(region.points[0].basin);
  CHECK(region.points[0].basin->min_radius == r.region->points[0].basin->min_radius);
  REQUIRE(r.robustness);
  const LoopMarginsResult margins = loop_margins(s, r.plan.margins);
  CHECK(margins.disk_margin == r.robustness->margins.disk_margin);
  REQUIRE(r.box);
  BoxCertificationOptions bo;
  bo.p_star = r.plan.p_star;
  bo.analysis = r.plan.box;
  CHECK(r.box->p_star.p_star == certify(EnvelopeAnalyzer(s), bo).p_star.p_star);
}

TEST_CASE("the box row of (46) names the condition that limits p*_cert when it is not (46)", "[review]") {
  // The template's gains: β = 1 below β_required = 2 already at θ̂, while (46) holds over the
  // box.  The row's verdict is (46)'s; its value p*_cert is every condition's, so it says which
  // one limits it.  Second method: the box stage's own results.
  Configuration c = scenario_template(3, 4);
  ReviewOptions o;
  o.depth = ReviewDepth::Quick;
  o.skip = {ReviewStage::Envelope, ReviewStage::Design, ReviewStage::MonteCarlo, ReviewStage::Region,
            ReviewStage::Optimization, ReviewStage::Robustness, ReviewStage::Identification};
  const ReviewResult r = run_review(c, o);
  REQUIRE(r.box.has_value());
  const ConditionVerdict v = row(r.verdicts, ReviewCondition::BoxKs);
  const PStarResult& pc = r.box->p_star_certificate;
  REQUIRE(pc.status == PStarStatus::FailsAtNominal);
  REQUIRE(pc.failing == BoxCheck::Beta);
  CHECK(v.status == VerdictStatus::Holds);
  CHECK_THAT(v.value_text, Catch::Contains("p*_cert: none (fails at p = 0) (limited by beta, not (46))"));
}
