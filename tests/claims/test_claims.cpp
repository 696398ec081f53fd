// The claims suite: every claim the tool prints — proven, verified, certified, a certified
// radius, converged — checked over random scenarios (tests/claims/random_scenarios.hpp; fixed
// seeds; n = 1, m = n, a zero column of B̂, equal arrays and a perturbed B̂ included) by another
// method: the point code at sampled points and vertices, the point certification at the
// counterexamples, dense sampling against p*, simulation against the certified radius, a
// replay against the Monte Carlo verdict.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "analysis/region/attraction_region.hpp"
#include "analysis/region/basin.hpp"
#include "analysis/certificate/certification.hpp"
#include "analysis/box/envelope.hpp"
#include "analysis/box/rigorous_bounders.hpp"
#include "analysis/certificate/gain_conditions.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "analysis/simulation/simulation.hpp"
#include "claims/random_scenarios.hpp"
#include "model/enum_names.hpp"
#include "solvers/branch_and_bound.hpp"

using namespace sjacert;
using sjacert::testing::ClaimShape;
using sjacert::testing::kClaimShapes;
using sjacert::testing::random_claim_scenario;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const BoxWorstCase* verified(const std::vector<BoxWorstCase>& list) {
  for (const BoxWorstCase& w : list)
    if (w.method == BoxMethod::Verified) return &w;
  return nullptr;
}

/// The point code's values at one λ, as `analyze` computes them (the point evaluator, ζ⁺ and
/// the point tests of analysis/certificate/gain_conditions.hpp).
struct PointValues {
  bool exists = false;
  double min_minor = kInf;
  double epsilon = -kInf;
  double beta_required = kInf;
  double ks_margin = -kInf, W_min_eig = -kInf;
};
PointValues point_values(const EnvelopeAnalyzer& an, PointEvaluator& ev, const Eigen::VectorXd& lambda) {
  PointValues v;
  const PointAnalysis& p = ev.evaluate(lambda);
  const int valid = p.exists() ? an.scenario().n() : p.failed_minor + 1;
  for (int k = 0; k < valid; ++k) v.min_minor = std::min(v.min_minor, ev.st().minors()(k));
  v.exists = p.exists();
  if (!p.exists()) return v;
  v.epsilon = p.epsilon;
  if (p.epsilon > 0.0) v.beta_required = ev.beta_required(an.zeta_blocks());
  KsConditionOptions o;
  o.compute_scalings = false;
  const Scenario& s = an.scenario();
  const KsConditionResult k = ks_condition(s.A, s.gains.gamma, s.gains.k_s, ev.st().S_inv(), ev.st().T(), o);
  v.ks_margin = k.margin;
  v.W_min_eig = k.W_min_eig;
  return v;
}

Eigen::VectorXd uniform_point(std::mt19937_64& gen, const ParameterBox& box) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd x(box.lambda_lo.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) x(j) = box.lambda_lo(j) + u(gen) * (box.lambda_hi(j) - box.lambda_lo(j));
  return x;
}

Eigen::VectorXd vertex(const ParameterBox& box, unsigned long v) {
  Eigen::VectorXd x(box.lambda_lo.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) x(j) = (v >> j) & 1u ? box.lambda_hi(j) : box.lambda_lo(j);
  return x;
}

SjaParameters theta_at(const Scenario& s, const Eigen::VectorXd& lambda) {
  SjaParameters t = s.theta_hat;
  t.theta1 = s.theta_hat.theta1.cwiseProduct(lambda);
  return t;
}

/// Box analysis with the verified method only (the claims concern it) and a small budget:
/// undecided outcomes claim nothing and are skipped by the checks.
BoxAnalysisOptions claims_box_options() {
  BoxAnalysisOptions o;
  o.corners = false;
  o.optimized = false;
  // Loose brackets and a small budget keep each scenario cheap; the bounds stay bounds.
  o.epsilon_tolerance = 1e-3;
  o.beta_relative_tolerance = 1e-2;
  o.max_boxes = 1'500;
  return o;
}

}  // namespace

TEST_CASE("claims: every verified bound bounds the point values at sampled points and vertices", "[claims]") {
  std::mt19937_64 gen(20261219);
  int scenarios = 0, compared = 0;
  for (int trial = 0; trial < 96; ++trial) {
    const Scenario s = random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)]);
    const EnvelopeAnalyzer an(s);
    const ParameterBox box = scenario_box(s);
    const BoxAnalysis a = an.analyze(box, claims_box_options());
    const BoxWorstCase *vm = verified(a.minors), *ve = verified(a.epsilon), *vb = verified(a.beta),
                       *vk = verified(a.ks), *vw = verified(a.W);
    REQUIRE(vm);
    REQUIRE(ve);
    REQUIRE(vb);
    REQUIRE(vk);
    REQUIRE(vw);
    PointEvaluator ev(an.scenario());
    std::vector<Eigen::VectorXd> points;
    for (int k = 0; k < 200; ++k) points.push_back(uniform_point(gen, box));
    if (s.m() <= 10)
      for (unsigned long v = 0; v < (1ul << s.m()); ++v) points.push_back(vertex(box, v));
    INFO("trial " << trial << ": n = " << s.n() << ", m = " << s.m() << ", p = " << box.p);
    for (const Eigen::VectorXd& x : points) {
      const PointValues p = point_values(an, ev, x);
      // Lower bounds: never above the value (rounding of the point code ~1e-15 relative).
      CHECK(vm->worst <= p.min_minor + 1e-12 * (1.0 + std::abs(p.min_minor)));
      if (!p.exists) continue;
      if (std::isfinite(ve->worst)) CHECK(ve->worst <= p.epsilon + 1e-12);
      if (std::isfinite(vk->worst)) CHECK(vk->worst <= p.ks_margin + 1e-9 * (1.0 + std::abs(p.ks_margin)));
      if (std::isfinite(vw->worst)) CHECK(vw->worst <= p.W_min_eig + 1e-9 * (1.0 + std::abs(p.W_min_eig)));
      // The upper bound of β_required: never below the value.
      if (std::isfinite(vb->worst) && std::isfinite(p.beta_required))
        CHECK(vb->worst >= p.beta_required * (1.0 - 1e-12));
      ++compared;
    }
    ++scenarios;
  }
  CHECK(scenarios == 96);
  CHECK(compared > 96 * 150);
}

TEST_CASE("claims: W > 0 proven over a box holds at every sampled point, and a refuted W fails at its point",
          "[claims]") {
  // The decision of λ_min(W) > 0 (proofs by the leading minors of the Schur complement of W's γ
  // block, or by the eigenvalue bound), at several γ and scalings of k_s so that W's margin
  // crosses 0 over the boxes; second method: λ_min(W) of the point code at 200 uniform points
  // and the vertices (m <= 8), and at each counterexample.
  std::mt19937_64 gen(5151);
  int proofs = 0, refutations = 0, points = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const Scenario s = random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)]);
    const EnvelopeAnalyzer an(s);
    const Scenario& sc = an.scenario();
    const ParameterBox box = scenario_box(sc);
    PointEvaluator ev(sc);
    std::vector<Eigen::VectorXd> sample;
    for (int k = 0; k < 200; ++k) sample.push_back(uniform_point(gen, box));
    if (sc.m() <= 8)
      for (unsigned long v = 0; v < (1ul << sc.m()); ++v) sample.push_back(vertex(box, v));
    for (double gamma : {0.05, 0.3, 1.5}) {
      for (double scale : {0.3, 1.0, 4.0}) {
        const Eigen::VectorXd k_s = scale * sc.gains.k_s;
        auto w_min_eig = [&](const Eigen::VectorXd& lambda) {
          if (!ev.evaluate(lambda).exists()) return -kInf;
          KsConditionOptions o;
          o.compute_scalings = false;
          return ks_condition(sc.A, gamma, k_s, ev.st().S_inv(), ev.st().T(), o).W_min_eig;
        };
        LyapunovBounder h(sc.B, an.K(), sc.A, gamma, k_s, LyapunovMargin::W);
        BranchAndBoundOptions o;
        o.threshold = 0.0;
        o.max_boxes = 20'000;
        const BranchAndBoundResult b =
            branch_and_bound_minimize([&](const double* lo, const double* hi, BoxBound& out) { h(lo, hi, out); },
                                      box.lambda_lo, box.lambda_hi, o);
        INFO("trial " << trial << ": n = " << sc.n() << ", m = " << sc.m() << ", gamma = " << gamma
                      << ", k_s scaled by " << scale << ": " << b.message);
        if (b.status == BranchAndBoundStatus::Proved) {
          ++proofs;
          for (const Eigen::VectorXd& x : sample) {
            const double w = w_min_eig(x);
            CHECK(w > -1e-9 * (1.0 + std::abs(w)));
            ++points;
          }
        } else if (b.status == BranchAndBoundStatus::Counterexample) {
          ++refutations;
          const double w = w_min_eig(b.point);
          CHECK(w <= 1e-9 * (1.0 + std::abs(w)));
        }
      }
    }
  }
  CHECK(proofs > 20);
  CHECK(refutations > 20);
  CHECK(points > 20 * 200);
}

TEST_CASE("claims: what certify proves over the box holds at every sampled point, and its counterexamples fail",
          "[claims]") {
  std::mt19937_64 gen(4242);
  int proofs = 0, refutations = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Scenario s = random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)]);
    const EnvelopeAnalyzer an(s);
    const Certifier certifier(s);
    const ParameterBox box = scenario_box(s);
    const BoxAnalysis a = an.analyze(box, claims_box_options());
    INFO("trial " << trial << ": n = " << s.n() << ", m = " << s.m() << ", p = " << box.p);
    struct Claim {
      const BoxWorstCase* w;
      BoxCheck check;
    };
    const Claim claims[] = {{verified(a.minors), BoxCheck::Minors}, {verified(a.epsilon), BoxCheck::Dominance},
                            {verified(a.beta), BoxCheck::Beta},     {verified(a.ks), BoxCheck::Ks},
                            {verified(a.W), BoxCheck::W}};
    // Whether `analyze` (the point certification) says the condition holds at θ*.
    auto holds_at = [&](const CertificationResult& r, BoxCheck c) {
      switch (c) {
        case BoxCheck::Minors: return r.decomposition.exists();
        case BoxCheck::Dominance: return r.conditions_evaluated && r.dominance.passed();
        case BoxCheck::Beta: return r.conditions_evaluated && r.beta.passed;
        case BoxCheck::Ks: return r.conditions_evaluated && r.ks.passed;
        case BoxCheck::W: return r.conditions_evaluated && r.ks.W_passed;
        case BoxCheck::None: break;
      }
      return false;
    };
    std::vector<CertificationResult> sampled;
    for (int k = 0; k < 12; ++k) sampled.push_back(certifier.analyze(theta_at(s, uniform_point(gen, box))));
    // Vertices too, where the worst cases mostly are.
    for (int k = 0; k < 4; ++k) {
      Eigen::VectorXd v = uniform_point(gen, box);
      for (Eigen::Index j = 0; j < v.size(); ++j)
        v(j) = 2.0 * v(j) < box.lambda_lo(j) + box.lambda_hi(j) ? box.lambda_lo(j) : box.lambda_hi(j);
      sampled.push_back(certifier.analyze(theta_at(s, v)));
    }
    for (const Claim& c : claims) {
      REQUIRE(c.w);
      INFO("condition " << to_string(c.check));
      if (c.w->holds) {
        ++proofs;
        for (const CertificationResult& r : sampled) CHECK(holds_at(r, c.check));
      }
      if (c.w->counterexample && c.w->at.size() == s.m()) {
        ++refutations;
        const CertificationResult r = certifier.analyze(theta_at(s, c.w->at));
        // A condition undefined at the point (no S*T, or ε <= 0 for beta) fails there too.
        CHECK_FALSE(holds_at(r, c.check));
      }
    }
    // The verdict: certified iff every condition of Theorem 1 is proven.
    const bool all = verified(a.minors)->holds && verified(a.epsilon)->holds && verified(a.beta)->holds &&
                     verified(a.ks)->holds;
    CHECK(a.certified == all);
    if (a.certified)
      for (const CertificationResult& r : sampled) CHECK(r.certified());
  }
  CHECK(proofs > 100);
  CHECK(refutations > 50);
}

TEST_CASE("claims: p* is bracketed by the sampled failure nearest the nominal point", "[claims]") {
  std::mt19937_64 gen(777);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int bracketed = 0;
  for (int trial = 0; trial < 48; ++trial) {
    const Scenario s = random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)]);
    const EnvelopeAnalyzer an(s);
    PStarOptions po;
    po.max_deviation = 0.9;
    po.tolerance = 1e-3;
    po.max_boxes = 1'500;
    const PStarResult ps = an.p_star(BoxCondition::Dominance, po);
    INFO("trial " << trial << ": n = " << s.n() << ", m = " << s.m() << ": " << ps.message);
    PointEvaluator ev(an.scenario());
    // Points at every scale of the box: λ = 1 + p·w with w uniform in [−1, 1]^m, p uniform.
    double nearest_failure = kInf;
    for (int k = 0; k < 600; ++k) {
      const double p = po.max_deviation * u(gen);
      Eigen::VectorXd x(s.m());
      for (int j = 0; j < s.m(); ++j) x(j) = 1.0 + p * (2.0 * u(gen) - 1.0);
      const PointAnalysis& a = ev.evaluate(x);
      if (!a.dominance_passed()) nearest_failure = std::min(nearest_failure, (x.array() - 1.0).abs().maxCoeff());
    }
    // No point of the proven box Θ(p*) fails.
    if (ps.status != PStarStatus::FailsAtNominal) CHECK(nearest_failure >= ps.p_star);
    if (ps.status == PStarStatus::Bracketed) {
      CHECK(ps.p_fail >= ps.p_star);
      if (ps.p_fail_refuted) {
        // The counterexample lies in Θ(p_fail) and fails there by the point code.
        REQUIRE(ps.counterexample.size() == s.m());
        CHECK((ps.counterexample.array() - 1.0).abs().maxCoeff() <= ps.p_fail * (1.0 + 1e-12));
        CHECK_FALSE(ev.evaluate(ps.counterexample).dominance_passed());
        ++bracketed;
      }
    }
  }
  CHECK(bracketed > 10);
}

namespace {

/// A scenario the certificate covers at θ̂ with the W test: β = 3·β_required(θ̂) and k_s scaled
/// into the W window; its radius and the runs that check it use a step inside RK4's region.
struct CertifiableCase {
  Scenario scenario;
  double radius = 0.0;
  BasinOptions basin;
};

std::optional<CertifiableCase> certifiable(std::mt19937_64& gen, ClaimShape shape) {
  testing::ClaimScenarioOptions o;
  o.max_states = 3;
  o.gust = false;
  Scenario s = random_claim_scenario(gen, shape, o);
  const PointCertifier pc(s);
  const PointCertificate c = pc.evaluate(nominal_point(s));
  if (c.status != PointCertificateStatus::Decomposed || !(c.epsilon > 0.0) || !std::isfinite(c.beta_required))
    return std::nullopt;
  s.gains.beta = Eigen::VectorXd::Constant(s.n(), 3.0 * c.beta_required);
  const TestWindows w = pc.scaling_windows(c, s.gains.k_s);
  if (w.W.none) return std::nullopt;
  const double scale = std::min(std::max(2.0 * w.W.lower, 1.0), std::isfinite(w.W.upper) ? 0.5 * w.W.upper : kInf);
  if (!(scale > w.W.lower)) return std::nullopt;
  s.gains.k_s *= scale;
  const AttractionRegionAnalyzer region(s);
  const RegionPoint point = region.prepare(nominal_point(s), s.gains.beta);
  if (point.status != RegionStatus::Certified) return std::nullopt;
  const CertifiedSet set = region.certified_set(point, s.gains.k_s, LyapunovTest::W);
  if (set.status != RegionStatus::Certified || !(set.radius > 0.0)) return std::nullopt;
  CertifiableCase k{s, set.radius, {}};
  k.basin.directions = 4;
  k.basin.simulation.horizon = 20.0;
  k.basin.max_radius = 1e3 * set.radius;
  k.basin.initial_radius = set.radius;
  k.basin.relative_tolerance = 1e-2;
  return k;
}

}  // namespace

TEST_CASE("claims: a certified radius lies inside the simulated basin, and runs from inside it converge unclipped",
          "[claims]") {
  std::mt19937_64 gen(31337);
  std::normal_distribution<double> z(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 60 && checked < 8; ++trial) {
    const std::optional<CertifiableCase> k =
        certifiable(gen, trial % 3 == 0 ? ClaimShape::OneState : trial % 3 == 1 ? ClaimShape::Ordinary : ClaimShape::SquareArrays);
    if (!k) continue;
    const Scenario& s = k->scenario;
    const SjaParameters theta = nominal_point(s);
    const StableStep step = stable_rk4_step(s, theta, k->basin.simulation.step, k->basin.stability_safety);
    if (run_steps(k->basin.simulation, step.step) > 200'000) continue;
    INFO("trial " << trial << ": n = " << s.n() << ", m = " << s.m() << ", certified radius " << k->radius);
    // 20 initial errors inside the certified ball: the guard never clips, and they converge.
    for (int r = 0; r < 20; ++r) {
      Eigen::VectorXd e0(s.n());
      for (int i = 0; i < s.n(); ++i) e0(i) = z(gen);
      e0 *= 0.99 * k->radius * std::pow(u(gen), 1.0 / s.n()) / e0.norm();
      const BasinRun run = simulate_initial_error(s, theta, e0, k->basin, step.step);
      CHECK(run.simulation.status == SimulationStatus::Completed);
      CHECK(run.simulation.summary.clipped_time == 0.0);
      CHECK(run.converged);
    }
    // The basin along each searched direction reaches at least the certified radius.
    const BasinResult basin = simulated_basin(s, theta, k->basin);
    REQUIRE(basin.status != BasinStatus::NotSimulated);
    for (const BasinDirection& d : basin.directions) CHECK(d.failing >= k->radius);
    ++checked;
  }
  CHECK(checked >= 6);
}

TEST_CASE("claims: a Monte Carlo case replayed alone gives the same verdict", "[claims]") {
  std::mt19937_64 gen(99);
  int replayed = 0;
  for (int trial = 0; trial < 6; ++trial) {
    testing::ClaimScenarioOptions o;
    o.max_states = 3;
    Scenario s = random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)], o);
    MonteCarloOptions mo;
    mo.settings.cases = 16;
    mo.settings.seed = 1000 + static_cast<std::uint64_t>(trial);
    mo.simulation.horizon = 5.0;
    const StableStep step = stable_rk4_step(s, nominal_point(s), mo.simulation.step, 1.5);
    mo.simulation.step = step.step;
    if (mo.simulation.horizon / mo.simulation.step > 100'000) continue;
    const MonteCarloResult m = run_monte_carlo(s, mo);
    SimulationOptions so;
    so.settings = mo.simulation;
    so.tail_fraction = mo.settings.criterion.tail_fraction;
    so.recording = SeriesRecording::Off;
    for (const MonteCarloCase& c : m.cases) {
      const SimulationResult alone = simulate(s, c.simulation.theta, so);
      const bool converged =
          alone.status == SimulationStatus::Completed && alone.summary.tail_max_error < mo.settings.criterion.tolerance;
      CHECK(converged == c.converged);
      CHECK(alone.status == c.simulation.status);
      CHECK(alone.summary.tail_max_error == c.simulation.summary.tail_max_error);
      ++replayed;
    }
  }
  CHECK(replayed >= 64);
}
