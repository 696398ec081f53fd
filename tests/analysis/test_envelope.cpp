// The uncertainty envelope: closed-form worst cases, soundness of the verified bounds against
// dense sampling, p* with known answers, the fast ζ against the reference evaluator, thread
// independence of the sweep.
#include <algorithm>
#include <cmath>
#include <vector>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include "analysis/box/envelope.hpp"
#include "analysis/box/envelope_sweep.hpp"
#include "solvers/random_stream.hpp"
#include "analysis/box/rigorous_bounders.hpp"
#include "analysis/box/vertex_descent.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/interval_ldu.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "model/input_error.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// A 2-state, 2-array scenario with X(λ) = B·diag(λ)·K for the given B and K.
Scenario two_by_two(const Eigen::Matrix2d& B, const Eigen::Matrix2d& K, double deviation) {
  Scenario s = testing::small_2x4();
  s.B = B;
  s.B_hat = B;
  s.theta_hat.theta1 = Eigen::Vector2d(10.0, 11.0);
  s.theta_hat.theta2 = Eigen::Vector2d(5.0, 5.0);
  s.theta_true = s.theta_hat;
  s.uncertainty.theta1 = RelativeBounds::symmetric(Eigen::Vector2d::Constant(deviation));
  s.uncertainty.theta2 = RelativeBounds::symmetric(Eigen::Vector2d::Constant(deviation));
  s.controller.allocation = Eigen::MatrixXd(K);
  validate_scenario(s);
  return s;
}

const BoxWorstCase& by_method(const std::vector<BoxWorstCase>& list, BoxMethod m) {
  for (const BoxWorstCase& w : list)
    if (w.method == m) return w;
  FAIL("method missing");
  return list.front();
}

/// A random scenario near the bantam or small one with a random B (B̂ = B, K = B⁺).
Scenario random_scenario(std::mt19937_64& gen, bool three_states) {
  Scenario s = three_states ? load_preset("bantam") : testing::small_2x4();
  std::normal_distribution<double> z(0.0, 1.0);
  const Eigen::Index n = s.n(), m = s.m();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < m; ++j) s.B(i, j) = (j % n == i ? 1.0 : 0.0) + 0.35 * z(gen);
  s.B_hat = s.B;
  validate_scenario(s);
  return s;
}

}  // namespace

TEST_CASE("2x2 closed form: corners, optimized and verified agree", "[envelope]") {
  // X = B diag(λ) with B = [[1, c], [b, 1]]: D = (λ1, λ2(1 − bc)), T12 = c λ2/λ1 − b, so
  // ε = 1 − |c r − b| with r = λ2/λ1 ∈ [(1−p)/(1+p), (1+p)/(1−p)], worst at an end of r; the
  // minors are λ1 and λ1 λ2 (1 − bc).
  const double b = 0.2, c = 0.3, p = 0.25;
  Eigen::Matrix2d B;
  B << 1.0, c, b, 1.0;
  const Scenario s = two_by_two(B, Eigen::Matrix2d::Identity(), p);
  const EnvelopeAnalyzer an(s);
  BoxAnalysisOptions o;
  o.beta = false;
  const BoxAnalysis a = an.analyze(scenario_box(s), o);
  const double r_lo = (1 - p) / (1 + p), r_hi = (1 + p) / (1 - p);
  const double eps = 1.0 - std::max(std::fabs(c * r_lo - b), std::fabs(c * r_hi - b));
  const double minor = std::min(1 - p, (1 - p) * (1 - p) * (1 - b * c));
  for (BoxMethod m : {BoxMethod::Corners, BoxMethod::Optimized, BoxMethod::Verified}) {
    CHECK(by_method(a.epsilon, m).worst == Approx(eps).margin(2e-6));
    CHECK(by_method(a.minors, m).worst == Approx(minor).margin(1e-9));
  }
  // The verified bound is a bound: never above the truth (up to its rounding-level slack).
  CHECK(by_method(a.epsilon, BoxMethod::Verified).worst <= eps + 1e-12);
  CHECK(by_method(a.epsilon, BoxMethod::Verified).attained >= eps - 1e-12);
  CHECK(a.verified_dominance);
  CHECK_FALSE(a.certified);  // β was not analysed: not every condition of Theorem 1 is proven
  CHECK(a.controller_sign_ok);
  {
    // The same box with the sign printed in (16): the conditions still hold, the verdict does not.
    Scenario paper = s;
    paper.controller.mu1_sign = Mu1Sign::Paper;
    const BoxAnalysis ap = EnvelopeAnalyzer(paper).analyze(scenario_box(paper), o);
    CHECK(ap.verified_dominance);
    CHECK_FALSE(ap.controller_sign_ok);
    CHECK_FALSE(ap.certified);
  }
  // p*: 1 − c (1+p)/(1−p) + b = 0 on the side where c r − b > 0.
  const double p_star = (1 + b - c) / (1 + b + c);
  PStarOptions po;
  po.tolerance = 1e-5;
  const PStarResult ps = an.p_star(BoxCondition::Dominance, po);
  REQUIRE(ps.status == PStarStatus::Bracketed);
  CHECK(ps.p_star <= p_star + 1e-12);
  CHECK(ps.p_fail >= p_star - 1e-12);
  CHECK(ps.p_fail - ps.p_star <= po.tolerance);
  CHECK(ps.p_fail_refuted);
}

TEST_CASE("p* with a known answer: diagonal B keeps X diagonal; a lower-triangular K gives (1-c)/(1+c)",
          "[envelope]") {
  PStarOptions po;
  po.tolerance = 1e-5;
  po.max_deviation = 0.9;
  // Diagonal B, K = B⁻¹: X = diag(λ), T = I, ε = 1 for every p: p* reaches the search limit.
  const Eigen::Matrix3d B = Eigen::Vector3d(2.0, -0.5, 3.0).asDiagonal();
  const PStarResult diag = p_star_dominance(B, B.inverse(), po);
  CHECK(diag.status == PStarStatus::BeyondMaximum);
  CHECK(diag.p_star == 0.9);
  // X = diag(λ) [[1, 0], [c, 1]]: T12 = −c λ2/λ1, ε = 1 − |c| (1+p)/(1−p), zero at (1−|c|)/(1+|c|).
  const double c = 0.5;
  Eigen::Matrix2d K;
  K << 1.0, 0.0, c, 1.0;
  const PStarResult lower = p_star_dominance(Eigen::Matrix2d::Identity(), K, po);
  const double exact = (1 - c) / (1 + c);
  REQUIRE(lower.status == PStarStatus::Bracketed);
  CHECK(lower.p_star <= exact);
  CHECK(lower.p_fail >= exact);
  CHECK(lower.p_fail - lower.p_star <= po.tolerance);
}

TEST_CASE("soundness: the verified bound is never above dense sampling's minimum", "[envelope]") {
  std::mt19937_64 gen(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const Scenario s = random_scenario(gen, trial % 2 == 1);
    const EnvelopeAnalyzer an(s);
    const double p = 0.05 + 0.2 * u(gen);
    const ParameterBox box = deviation_box(s, p);
    BoxAnalysisOptions o;
    o.beta = trial % 2 == 1 && trial < 4;  // β on two of the bantam-sized problems
    o.optimized = false;
    const BoxAnalysis a = an.analyze(box, o);
    const BoxWorstCase& ve = by_method(a.epsilon, BoxMethod::Verified);
    const BoxWorstCase& vm = by_method(a.minors, BoxMethod::Verified);
    PointEvaluator ev(s);
    double min_eps = INFINITY, min_minor = INFINITY, max_beta = -INFINITY;
    Eigen::VectorXd x(s.m());
    for (int k = 0; k < 20000; ++k) {
      for (Eigen::Index j = 0; j < s.m(); ++j) x(j) = box.lambda_lo(j) + u(gen) * (box.lambda_hi(j) - box.lambda_lo(j));
      const PointAnalysis& pa = ev.evaluate(x);
      min_eps = std::min(min_eps, pa.epsilon);
      const auto& mn = ev.st().minors();
      for (Eigen::Index i = 0; i < (pa.exists() ? s.n() : pa.failed_minor + 1); ++i) min_minor = std::min(min_minor, mn(i));
      if (o.beta && pa.exists() && pa.epsilon > 0) max_beta = std::max(max_beta, ev.beta_required(an.zeta_blocks()));
    }
    // Rounding of the floating-point samples is ~1e-15; the bounds must not exceed them.
    CHECK(ve.worst <= min_eps + 1e-12);
    CHECK(ve.worst <= by_method(a.epsilon, BoxMethod::Corners).worst + 1e-12);
    CHECK(vm.worst <= min_minor + 1e-12);
    CHECK(vm.worst <= by_method(a.minors, BoxMethod::Corners).worst + 1e-12);
    if (o.beta && std::isfinite(max_beta)) {
      const BoxWorstCase& vb = by_method(a.beta, BoxMethod::Verified);
      CHECK(vb.worst >= max_beta * (1 - 1e-12));
      CHECK(vb.worst >= by_method(a.beta, BoxMethod::Corners).worst * (1 - 1e-12));
    }
    ++compared;
  }
  CHECK(compared == 8);
}

TEST_CASE("p* bracket: proven below, a real counterexample above", "[envelope]") {
  const Scenario s = load_preset("bantam");
  const EnvelopeAnalyzer an(s);
  const PStarResult p = an.p_star(BoxCondition::Dominance);
  REQUIRE(p.status == PStarStatus::Bracketed);
  CHECK(an.verify(deviation_box(s, p.p_star), BoxCondition::Dominance).status == VerifyStatus::Proved);
  REQUIRE(p.p_fail_refuted);
  // The counterexample lies in Θ(p_fail) and fails there in plain floating point too.
  const ParameterBox fail_box = deviation_box(s, p.p_fail);
  CHECK((p.counterexample.array() >= fail_box.lambda_lo.array()).all());
  CHECK((p.counterexample.array() <= fail_box.lambda_hi.array()).all());
  PointEvaluator ev(s);
  CHECK_FALSE(ev.evaluate(p.counterexample).dominance_passed());
}

TEST_CASE("p* from counterexample hints equals p* from the branch and bound alone, and every refutation is real",
          "[envelope]") {
  // Second method: the same bisection whose tests ignore the hint (the branch and bound decides
  // every box), over random scenarios of 2 and 3 states.
  std::mt19937_64 gen(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int hinted_refutations = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Scenario s = random_scenario(gen, trial % 2 == 0);
    const EnvelopeAnalyzer an(s);
    const PStarOptions o;
    const PStarResult hinted = an.p_star(BoxCondition::Dominance, o);
    const PStarResult plain = bisect_p_star(BoxCondition::Dominance, o, [&](double p, const PStarHint&) {
      return an.verify(deviation_box(s, p, o.shape), BoxCondition::Dominance, o.max_boxes);
    });
    INFO("trial " << trial);
    CHECK(hinted.status == plain.status);
    CHECK(hinted.p_star == plain.p_star);
    CHECK(hinted.p_fail == plain.p_fail);
    CHECK(hinted.tests == plain.tests);
    CHECK(hinted.boxes <= plain.boxes);
    if (hinted.p_fail_refuted) {
      const ParameterBox box = deviation_box(s, hinted.p_fail);
      CHECK((hinted.counterexample.array() >= box.lambda_lo.array()).all());
      CHECK((hinted.counterexample.array() <= box.lambda_hi.array()).all());
      PointEvaluator ev(s);
      CHECK_FALSE(ev.evaluate(hinted.counterexample).dominance_passed());
    }
    // Any hint, even a random one, leaves a proof a proof and a refutation a refutation.
    for (double p : {0.5 * hinted.p_star, hinted.p_star, 0.5 * (hinted.p_star + hinted.p_fail), hinted.p_fail}) {
      const ParameterBox box = deviation_box(s, p);
      Eigen::VectorXd hint(s.m());
      for (Eigen::Index j = 0; j < s.m(); ++j)
        hint(j) = box.lambda_lo(j) + u(gen) * (box.lambda_hi(j) - box.lambda_lo(j));
      const VerifyResult with = an.verify(box, BoxCondition::Dominance, 400'000, &hint);
      const VerifyResult without = an.verify(box, BoxCondition::Dominance);
      CHECK((with.status == VerifyStatus::Proved) == (without.status == VerifyStatus::Proved));
      if (with.status == VerifyStatus::Counterexample && with.boxes == 0) {
        ++hinted_refutations;
        PointEvaluator ev(s);
        CHECK_FALSE(ev.evaluate(with.counterexample).dominance_passed());
      }
    }
  }
  CHECK(hinted_refutations > 0);
}

TEST_CASE("a dominance test warm-started from a larger box's undecided test agrees with the test from scratch",
          "[envelope]") {
  // Second method: the same test from scratch with the full budget, and the point evaluator at
  // every counterexample.  Random 2- and 3-state scenarios and a shaped 3x8 loop; the larger box
  // just inside p* (a proof that a small budget leaves undecided) or beyond p_fail.
  std::mt19937_64 gen(78);
  int warm_proofs = 0;
  for (int trial = 0; trial < 9; ++trial) {
    const Scenario s = trial == 8 ? testing::shaped_loop(3, 8) : random_scenario(gen, trial % 2 == 0);
    const EnvelopeAnalyzer an(s);
    const PStarResult full = an.p_star(BoxCondition::Dominance);
    if (full.status != PStarStatus::Bracketed) continue;
    for (double p_big : {0.999 * full.p_star, std::min(0.95, full.p_fail + 0.05)}) {
      for (long budget : {8L, 64L, 512L}) {
        const VerifyResult big = an.verify(deviation_box(s, p_big), BoxCondition::Dominance, budget);
        if (!big.open) continue;
        CHECK(big.budget_exhausted);
        for (double f : {0.3, 0.6, 0.9, 0.99}) {
          const double p = f * p_big;
          const ParameterBox box = deviation_box(s, p);
          const VerifyResult warm = an.verify(box, BoxCondition::Dominance, 400'000, nullptr, big.open.get());
          const VerifyResult scratch = an.verify(box, BoxCondition::Dominance);
          INFO("trial " << trial << ", budget " << budget << ", p = " << p << ": " << warm.message);
          if (scratch.status != VerifyStatus::Undecided) CHECK(warm.status == scratch.status);
          if (warm.status == VerifyStatus::Proved && warm.message.find("left undecided") != std::string::npos)
            ++warm_proofs;
          if (warm.status == VerifyStatus::Counterexample) {
            CHECK((warm.counterexample.array() >= box.lambda_lo.array()).all());
            CHECK((warm.counterexample.array() <= box.lambda_hi.array()).all());
            PointEvaluator ev(s);
            CHECK_FALSE(ev.evaluate(warm.counterexample).dominance_passed());
          }
        }
      }
    }
  }
  CHECK(warm_proofs > 10);
}

TEST_CASE("p* with a box budget that runs out says so, and is below the p* of the full budget", "[envelope]") {
  const Scenario s = load_preset("bantam");
  const EnvelopeAnalyzer an(s);
  const PStarResult full = an.p_star(BoxCondition::Dominance);
  REQUIRE(full.status == PStarStatus::Bracketed);
  CHECK_FALSE(full.p_fail_budget_exhausted);
  int exhausted = 0;
  for (long budget : {1L, 2L, 4L, 8L}) {
    PStarOptions o;
    o.max_boxes = budget;
    const PStarResult small = an.p_star(BoxCondition::Dominance, o);
    INFO("max_boxes = " << budget);
    // What a small budget proves, the full one proves too: never a larger p*.
    CHECK(small.p_star <= full.p_star);
    if (small.status != PStarStatus::Bracketed) continue;
    // An undecided end that is not a counterexample is the budget's (or the rounding limit's):
    // the budget's is named.
    if (small.p_fail_budget_exhausted) {
      ++exhausted;
      CHECK_FALSE(small.p_fail_refuted);
      CHECK_THAT(small.message, Catch::Contains("box budget of " + std::to_string(budget)));
      // A box the small budget could not decide is decided by the full one at the same p.
      CHECK(an.verify(deviation_box(s, small.p_fail), BoxCondition::Dominance).status != VerifyStatus::Undecided);
    }
  }
  CHECK(exhausted > 0);
}

TEST_CASE("the sweep does not depend on the thread count", "[envelope]") {
  const Scenario s = load_preset("bantam");
  const EnvelopeAnalyzer an(s);
  EnvelopeOptions o;
  o.max_deviation = 0.4;
  o.steps = 4;
  o.samples = 3000;
  o.verified = false;
  o.seed = 17;
  o.threads = 1;
  const EnvelopeResult one = an.sweep(o);
  o.threads = 3;
  const EnvelopeResult three = an.sweep(o);
  REQUIRE(one.levels.size() == three.levels.size());
  for (std::size_t k = 0; k < one.levels.size(); ++k) {
    CHECK(one.levels[k].fraction_dominance == three.levels[k].fraction_dominance);
    CHECK(one.levels[k].sampled_min_epsilon == three.levels[k].sampled_min_epsilon);
    CHECK(one.levels[k].sampled_max_beta == three.levels[k].sampled_max_beta);
  }
}

TEST_CASE("the sweep's sampled max of beta_required and its fraction below beta are those of every point in full",
          "[envelope]") {
  // The sweep evaluates β_required in full only where it may exceed its running maximum; the
  // second method evaluates every sampled point in full (PointEvaluator::beta_required), from
  // the same streams.  β is set between the smallest and the largest value, so that the count
  // below it is neither empty nor everything.
  for (const Scenario& base : {load_preset("bantam"), testing::shaped_loop(1, 2), testing::shaped_loop(4, 5)}) {
    Scenario s = base;
    EnvelopeOptions o;
    o.max_deviation = 0.3;
    o.steps = 2;
    o.samples = 2 * kEnvelopeSampleBlock + 100;
    o.verified = false;
    o.corners = false;
    o.seed = 5;
    // Every point's β_required in full, per level.
    auto full_values = [&](const EnvelopeAnalyzer& an, double p) {
      const ParameterBox box = deviation_box(an.scenario(), p);
      PointEvaluator ev(an.scenario());
      std::vector<double> values;
      const long blocks = (o.samples + kEnvelopeSampleBlock - 1) / kEnvelopeSampleBlock;
      const Eigen::Index m = box.lambda_lo.size();
      Eigen::VectorXd x(m);
      for (long c = 0; c < blocks; ++c) {
        RandomStream stream(o.seed, static_cast<std::uint64_t>(c));
        for (long i = c * kEnvelopeSampleBlock; i < std::min<long>(o.samples, (c + 1) * kEnvelopeSampleBlock); ++i) {
          for (Eigen::Index j = 0; j < m; ++j)
            x(j) = box.lambda_lo(j) + stream.uniform01() * (box.lambda_hi(j) - box.lambda_lo(j));
          const PointAnalysis& pa = ev.evaluate(x);
          values.push_back(pa.dominance_passed() ? ev.beta_required(an.zeta_blocks())
                                                 : std::numeric_limits<double>::infinity());
        }
      }
      return values;
    };
    std::vector<double> v0 = full_values(EnvelopeAnalyzer(s), o.max_deviation);
    std::sort(v0.begin(), v0.end());
    REQUIRE(std::isfinite(v0.front()));
    s.gains.beta = Eigen::VectorXd::Constant(s.gains.beta.size(), v0[v0.size() / 3]);
    const EnvelopeAnalyzer an(s);
    const EnvelopeResult r = an.sweep(o);
    REQUIRE(r.levels.size() == 3);
    for (const EnvelopeLevel& lv : r.levels) {
      const std::vector<double> v = full_values(an, lv.p);
      double max = -std::numeric_limits<double>::infinity();
      long below = 0;
      for (double b : v) {
        max = std::max(max, b);
        below += b < an.beta_given() ? 1 : 0;
      }
      INFO(s.name << " p = " << lv.p);
      CHECK(lv.sampled_max_beta == max);
      CHECK(lv.fraction_beta == static_cast<double>(below) / static_cast<double>(o.samples));
      if (lv.p == o.max_deviation) CHECK((below > 0 && below < o.samples));
    }
  }
}

TEST_CASE("sampled fractions agree with the closed-form probability", "[envelope]") {
  // X = B diag(λ) with B = [[1, c], [b, 1]], K = I: the minors λ1 and λ1 λ2 (1 − bc) are positive
  // and ε = 1 − |c λ2/λ1 − b| (see the 2x2 test above), so with b = 0.2, c = 0.3 dominance holds
  // exactly where λ2 < 4 λ1.  For λ uniform on [1 − p, 1 + p]² that has the probability
  //   P = [∫_{1−p}^{(1+p)/4} (4 λ1 − (1 − p)) dλ1 + 2p ((1 + p) − (1 + p)/4)] / (2p)²   (p > 3/5).
  const double b = 0.2, c = 0.3, p = 0.9;
  Eigen::Matrix2d B;
  B << 1.0, c, b, 1.0;
  const Scenario s = two_by_two(B, Eigen::Matrix2d::Identity(), 0.1);
  const EnvelopeAnalyzer an(s);
  EnvelopeOptions o;
  o.max_deviation = p;
  o.steps = 1;
  o.samples = 20000;
  o.corners = o.verified = o.beta = false;
  o.seed = 5;
  const EnvelopeLevel l = an.sweep(o).levels.at(1);
  const double lo = 1.0 - p, hi = 1.0 + p, knee = hi / 4.0;
  const double exact = (2.0 * (knee * knee - lo * lo) - lo * (knee - lo) + 2.0 * p * (hi - knee)) / (4.0 * p * p);
  const double sigma = std::sqrt(exact * (1.0 - exact) / static_cast<double>(o.samples));
  CHECK(l.fraction_minors == 1.0);
  CHECK(std::abs(l.fraction_dominance - exact) <= 5.0 * sigma);
  // No sample can lie below the exact minimum of ε over the box (at a corner of r = λ2/λ1).
  const double r_lo = lo / hi, r_hi = hi / lo;
  const double eps_min = 1.0 - std::max(std::fabs(c * r_lo - b), std::fabs(c * r_hi - b));
  CHECK(l.sampled_min_epsilon >= eps_min - 1e-12);
}

TEST_CASE("bad deviations are input errors", "[envelope]") {
  const Scenario s = load_preset("bantam");
  CHECK_THROWS_AS(deviation_box(s, -0.1), InputError);
  CHECK_THROWS_AS(deviation_box(s, 1.0), InputError);
  BoxShape shape;
  shape.minus = Eigen::VectorXd::Ones(2);
  CHECK_THROWS_AS(deviation_box(s, 0.1, shape), InputError);
}

TEST_CASE("p*_beta with a large beta: below p*, and the counterexample really violates (33)", "[envelope]") {
  Scenario s = load_preset("bantam");
  // A β large enough to hold near the nominal point: 3× the nominal β_required.
  PointEvaluator ev0(s);
  {
    const EnvelopeAnalyzer an0(s);
    ev0.evaluate(Eigen::VectorXd::Ones(s.m()));
    s.gains.beta = Eigen::VectorXd::Constant(s.n(), 3.0 * ev0.beta_required(an0.zeta_blocks()));
  }
  const EnvelopeAnalyzer an(s);
  PStarOptions po;
  po.tolerance = 1e-3;
  const PStarResult pd = an.p_star(BoxCondition::Dominance, po);
  const PStarResult pb = an.p_star(BoxCondition::Beta, po);
  REQUIRE(pb.status == PStarStatus::Bracketed);
  CHECK(pb.p_star > 0.0);
  CHECK(pb.p_star <= pd.p_fail);
  REQUIRE(pb.p_fail_refuted);
  PointEvaluator ev(s);
  const PointAnalysis& p = ev.evaluate(pb.counterexample);
  CHECK((!p.dominance_passed() || ev.beta_required(an.zeta_blocks()) >= an.beta_given() * (1 - 1e-9)));
}

TEST_CASE("p* bisection ends for a tolerance below the spacing of doubles", "[envelope]") {
  // A condition proven exactly for p <= 0.3: with tolerance 1e-300 the bracket stops at two
  // adjacent doubles around 0.3 (about 54 halvings), not in an endless loop.
  const double edge = 0.3;
  PStarOptions o;
  o.tolerance = 1e-300;
  const PStarResult r = bisect_p_star(BoxCondition::Dominance, o, [&](double p, const PStarHint&) {
    VerifyResult v;
    v.status = p <= edge ? VerifyStatus::Proved : VerifyStatus::Counterexample;
    return v;
  });
  CHECK(r.status == PStarStatus::Bracketed);
  CHECK(r.p_star == edge);
  CHECK(r.p_fail == std::nextafter(edge, 1.0));
  CHECK(r.tests < 70);
}

TEST_CASE("the vertex descent ends on a vertex no single flip improves; separable: the exact minimum", "[envelope]") {
  // Second method: enumeration of the vertices and of the single flips.
  std::mt19937_64 gen(41);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int d = 1 + trial % 9;
    Eigen::VectorXd lo(d), hi(d), a(d);
    for (int j = 0; j < d; ++j) {
      lo(j) = u(gen);
      hi(j) = lo(j) + (trial % 5 == 0 && j == 0 ? 0.0 : 0.5 + u(gen) * 0.4);  // a side of zero width too
      a(j) = u(gen);
    }
    const Eigen::MatrixXd Q = Eigen::MatrixXd::NullaryExpr(d, d, [&](Eigen::Index, Eigen::Index) { return u(gen); });
    // Multilinear: a·x + Σ_{i<j} Q_ij x_i x_j.
    auto value = [&](const double* x) {
      double v = 0.0;
      for (int i = 0; i < d; ++i) {
        v += a(i) * x[i];
        for (int j = i + 1; j < d; ++j) v += Q(i, j) * x[i] * x[j];
      }
      return v;
    };
    INFO("trial " << trial << ", d = " << d);
    Eigen::VectorXd v = descend_vertices(value, lo, hi, 1000);
    for (int j = 0; j < d; ++j) CHECK((v(j) == lo(j) || v(j) == hi(j)));
    const double at = value(v.data());
    for (int j = 0; j < d; ++j) {
      Eigen::VectorXd w = v;
      w(j) = v(j) == lo(j) ? hi(j) : lo(j);
      CHECK(value(w.data()) >= at);
    }
    // Separable (Q = 0): every coordinate at its own best end.
    auto linear = [&](const double* x) {
      double s = 0.0;
      for (int j = 0; j < d; ++j) s += a(j) * x[j];
      return s;
    };
    const Eigen::VectorXd s = descend_vertices(linear, lo, hi);
    for (int j = 0; j < d; ++j)
      if (lo(j) < hi(j)) CHECK(s(j) == (a(j) >= 0.0 ? lo(j) : hi(j)));
  }
}

TEST_CASE("p* with the smear split, the relevant margins and the searches equals p* of the plain branch and bound",
          "[envelope]") {
  // Second method: each bisection test decided by the branch and bound alone, with every margin
  // judged for monotonicity, the widest side split and no counterexample search.
  std::mt19937_64 gen(78);
  for (int trial = 0; trial < 8; ++trial) {
    const Scenario s = random_scenario(gen, trial % 2 == 0);
    const EnvelopeAnalyzer an(s);
    const PStarOptions o;
    const PStarResult fast = an.p_star(BoxCondition::Dominance, o);
    const Eigen::MatrixXd& B = an.scenario().B;
    const Eigen::MatrixXd& K = an.K();
    const PStarResult plain = bisect_p_star(BoxCondition::Dominance, o, [&](double p, const PStarHint&) {
      const ParameterBox box = deviation_box(s, p, o.shape);
      VerifyResult r;
      const MinorBoxMinimum mm = leading_minor_box_minimum(B, K, box.lambda_lo, box.lambda_hi);
      for (const Interval& k : mm.minimum)
        if (k.hi <= 0.0) {
          r.status = VerifyStatus::Counterexample;
          return r;
        }
      DominanceBounder f(B, K);
      BoxBounder bounder = [&](const double* lo, const double* hi, BoxBound& out) {
        out.relevant_below = std::numeric_limits<double>::infinity();
        f(lo, hi, out);
        out.influence.fill(0.0);
      };
      BranchAndBoundOptions bo;
      bo.threshold = 0.0;
      bo.max_boxes = 2'000'000;
      const BranchAndBoundResult b = branch_and_bound_minimize(bounder, box.lambda_lo, box.lambda_hi, bo);
      r.status = b.status == BranchAndBoundStatus::Proved           ? VerifyStatus::Proved
                 : b.status == BranchAndBoundStatus::Counterexample ? VerifyStatus::Counterexample
                                                                    : VerifyStatus::Undecided;
      return r;
    });
    INFO("trial " << trial << ": " << plain.message);
    CHECK_FALSE(plain.p_fail_budget_exhausted);
    CHECK(fast.status == plain.status);
    CHECK(fast.p_star == plain.p_star);
    CHECK(fast.p_fail == plain.p_fail);
  }
}

TEST_CASE("a bracket refined on a share of the budget stays a valid bracket, and the verdicts do not change",
          "[envelope]") {
  // Second method: the same analysis with 64 times the budget.
  std::mt19937_64 gen(79);
  for (int trial = 0; trial < 6; ++trial) {
    const Scenario s = random_scenario(gen, trial % 2 == 0);
    const EnvelopeAnalyzer an(s);
    BoxAnalysisOptions small, large;
    small.corners = large.corners = small.optimized = large.optimized = false;
    small.max_boxes = 2 * kBracketBudgetShare;
    large.max_boxes = 64 * small.max_boxes;
    const ParameterBox box = scenario_box(s);
    const BoxAnalysis a = an.analyze(box, small), b = an.analyze(box, large);
    INFO("trial " << trial);
    for (auto quantity : {&BoxAnalysis::epsilon, &BoxAnalysis::beta}) {
      const BoxWorstCase& x = by_method(a.*quantity, BoxMethod::Verified);
      const BoxWorstCase& y = by_method(b.*quantity, BoxMethod::Verified);
      const bool lower_is_worse = quantity == &BoxAnalysis::epsilon;
      // Both brackets contain the true extreme value, so they overlap.
      if (lower_is_worse) {
        CHECK(x.worst <= y.attained);
        CHECK(y.worst <= x.attained);
      } else {
        CHECK(x.worst >= y.attained);
        CHECK(y.worst >= x.attained);
      }
      if (!x.undecided && !y.undecided) CHECK(x.holds == y.holds);
    }
  }
}
