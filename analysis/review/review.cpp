#include "analysis/review/review.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "analysis/certificate/parameter_point.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// Progress over stages of known relative cost: the time left is the remaining planned cost at
/// the speed observed so far.
class StageClock {
 public:
  StageClock(std::vector<std::pair<ReviewStage, double>> stages, std::function<void(const ReviewProgress&)> sink)
      : stages_(std::move(stages)), sink_(std::move(sink)), start_(Clock::now()) {
    for (const auto& [stage, weight] : stages_) total_ += weight;
  }

  void begin(ReviewStage stage) {
    while (index_ < stages_.size() && stages_[index_].first != stage) done_ += stages_[index_++].second;
    report(0.0);
  }
  void report(double fraction) const {
    if (!sink_ || index_ >= stages_.size()) return;
    fraction = std::clamp(fraction, 0.0, 1.0);
    ReviewProgress p;
    p.stage = stages_[index_].first;
    p.stage_index = static_cast<int>(index_);
    p.stages = static_cast<int>(stages_.size());
    p.stage_fraction = fraction;
    p.elapsed = seconds_since(start_);
    const double done = done_ + fraction * stages_[index_].second;
    p.seconds_left = done > 0.0 ? p.elapsed * (total_ - done) / done : 0.0;
    sink_(p);
  }
  void end() {
    report(1.0);
    if (index_ < stages_.size()) done_ += stages_[index_++].second;
  }
  double elapsed() const { return seconds_since(start_); }

 private:
  std::vector<std::pair<ReviewStage, double>> stages_;
  std::function<void(const ReviewProgress&)> sink_;
  Clock::time_point start_;
  std::size_t index_ = 0;
  double done_ = 0.0, total_ = 0.0;
};

std::string num(double v) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  return fmt::format("{:.6g}", v);
}

ConditionVerdict verdict(ReviewCondition condition, std::string title, std::string equation) {
  ConditionVerdict v;
  v.condition = condition;
  v.title = std::move(title);
  v.equation = std::move(equation);
  v.value = kNaN;
  return v;
}

void not_covered(ConditionVerdict& v, std::string why) {
  v.status = VerdictStatus::NotCovered;
  v.guarantee = GuaranteeKind::None;
  v.guarantee_text = "none";
  v.value = kNaN;
  v.value_text = "-";
  v.message = std::move(why);
}

void set_value(ConditionVerdict& v, std::string name, double value, std::string text) {
  v.value_name = std::move(name);
  v.value = value;
  v.value_text = std::move(text);
}

constexpr const char* kExact = "exact (algebraic)";

// ---------------------------------------------------------------------------------------
// Verdicts.  The only place of the review that reads the pass/fail fields of the analysis
// results (so that a change of those types touches this section alone).
// ---------------------------------------------------------------------------------------

void point_verdicts(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict dec = verdict(ReviewCondition::Decomposition, "S*T decomposition at theta_hat", "Lemma 1, (20)");
  ConditionVerdict dom = verdict(ReviewCondition::Dominance, "diagonal dominance of T at theta_hat", "(21)");
  ConditionVerdict beta = verdict(ReviewCondition::BetaBound, "beta bound at theta_hat", "(33)");
  ConditionVerdict ks = verdict(ReviewCondition::KsCondition, "k_s condition at theta_hat", "(46)");
  ConditionVerdict w = verdict(ReviewCondition::WTest, "W > 0 (exact test of the same Lyapunov function) at theta_hat",
                               "(44) corrected, docs/paper-notes.md §3");
  if (!r.point) {
    for (ConditionVerdict* v : {&dec, &dom, &beta, &ks, &w}) not_covered(*v, "not run: the point stage was skipped");
    for (ConditionVerdict* v : {&dec, &dom, &beta, &ks, &w}) out.push_back(*v);
    return;
  }
  const CertificationResult& p = *r.point;
  const StDecomposition& d = p.decomposition;
  const bool exists = d.exists();
  dec.status = exists ? VerdictStatus::Holds : VerdictStatus::Fails;
  dec.guarantee = GuaranteeKind::Exact;
  dec.guarantee_text = kExact;
  const double min_minor = d.minors.size() ? d.minors.minCoeff() : kNaN;
  set_value(dec, "min_leading_minor", min_minor, "min leading minor = " + num(min_minor));
  dec.message = d.message;
  out.push_back(dec);
  if (!exists || !p.conditions_evaluated) {
    for (ConditionVerdict* v : {&dom, &beta, &ks, &w}) {
      not_covered(*v, "not evaluated: no S*T factorization exists at theta_hat");
      out.push_back(*v);
    }
    return;
  }
  dom.status = p.dominance.passed() ? VerdictStatus::Holds : VerdictStatus::Fails;
  dom.guarantee = GuaranteeKind::Exact;
  dom.guarantee_text = kExact;
  set_value(dom, "epsilon", p.dominance.epsilon, "epsilon = " + num(p.dominance.epsilon));
  dom.message = p.dominance.message.empty() ? fmt::format("epsilon = min_i m_i = {}, Q = {}", num(p.dominance.epsilon),
                                                          num(p.dominance.Q))
                                            : p.dominance.message;
  out.push_back(dom);

  const BetaConditionResult& b = p.beta;
  beta.status = b.passed ? VerdictStatus::Holds : VerdictStatus::Fails;
  beta.guarantee = GuaranteeKind::Verified;
  beta.guarantee_text = fmt::format(
      "zeta by proven bounds in time: {} samples on [0, {:.4g}] s, a rigorous interpolation bound between them and a "
      "rigorous tail bound after",
      p.samples, p.horizon);
  const double beta_min = b.given.size() ? b.given.minCoeff() : kNaN;
  set_value(beta, "beta_required", b.required,
            fmt::format("beta_required = {} vs min beta_ii = {}", num(b.required), num(beta_min)));
  beta.message = b.message;
  out.push_back(beta);

  const KsConditionResult& k = p.ks;
  ks.status = k.passed ? VerdictStatus::Holds : VerdictStatus::Fails;
  ks.guarantee = GuaranteeKind::Exact;
  ks.guarantee_text = kExact;
  set_value(ks, "margin", k.margin,
            fmt::format("lambda0 - rho2^2/(4 lambda_min(k_s)) = {}", num(k.margin)));
  ks.message = fmt::format("rho2 = {}, lambda0 = {}, needs lambda0 > {}; scaling c*k_s: {}", num(k.rho2), num(k.lambda0),
                           num(k.required), k.scaling.message);
  out.push_back(ks);

  w.status = k.W_passed ? VerdictStatus::Holds : VerdictStatus::Fails;
  w.guarantee = GuaranteeKind::Exact;
  w.guarantee_text = kExact;
  set_value(w, "W_min_eig", k.W_min_eig, "lambda_min(W) = " + num(k.W_min_eig));
  w.message = "scaling c*k_s: " + k.W_scaling.message;
  out.push_back(w);
}

const BoxWorstCase* verified_of(const std::vector<BoxWorstCase>& list) {
  for (const BoxWorstCase& w : list)
    if (w.method == BoxMethod::Verified) return &w;
  return nullptr;
}

std::string p_star_text(const char* name, const PStarResult& p) {
  switch (p.status) {
    case PStarStatus::FailsAtNominal: return fmt::format("{}: none (fails at p = 0)", name);
    case PStarStatus::BeyondMaximum: return fmt::format("{} >= {:.6g}", name, p.p_star);
    case PStarStatus::Bracketed: return fmt::format("{} = {:.6g}", name, p.p_star);
  }
  return name;
}

double p_star_value(const PStarResult& p) { return p.status == PStarStatus::FailsAtNominal ? kNaN : p.p_star; }

void box_verdicts(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict a3 = verdict(ReviewCondition::Assumption3, "Assumption 3: leading minors of X(lambda) > 0 over the box",
                                "Assumption 3, Lemma 1");
  ConditionVerdict dom = verdict(ReviewCondition::BoxDominance, "minors and dominance over the configured box (p*)",
                                 "(21) over the box");
  ConditionVerdict beta = verdict(ReviewCondition::BoxBeta, "beta bound over the configured box (p*_beta)",
                                  "(33) over the box");
  ConditionVerdict ks = verdict(ReviewCondition::BoxKs, "k_s condition over the configured box (p*_cert)",
                                "(46) over the box");
  if (!r.box) {
    for (ConditionVerdict* v : {&a3, &dom, &beta, &ks}) not_covered(*v, "not run: the box stage was skipped");
    for (ConditionVerdict* v : {&a3, &dom, &beta, &ks}) out.push_back(*v);
    return;
  }
  const BoxReview& b = *r.box;
  const double p_box = b.analysis.box.p;
  auto decide = [](ConditionVerdict& v, const BoxWorstCase* w) {
    if (!w) return not_covered(v, "no verified method was run");
    v.status = w->holds ? VerdictStatus::Holds : w->counterexample ? VerdictStatus::Fails : VerdictStatus::NotCovered;
    v.guarantee = GuaranteeKind::Verified;
    v.guarantee_text = w->guarantee;
  };
  const BoxWorstCase* vm = verified_of(b.analysis.minors);
  decide(a3, vm);
  if (vm) {
    set_value(a3, "min_leading_minor_lower_bound", vm->worst,
              fmt::format("min leading minor >= {} on the box p = {:.4g}", num(vm->worst), p_box));
    if (r.point)
      a3.message = fmt::format("{}; at theta_hat: {}", vm->holds ? "proven on the whole box" : vm->counterexample ? "a vertex has a minor <= 0" : "undecided",
                               r.point->assumption3.message);
  }
  out.push_back(a3);

  const BoxWorstCase* ve = verified_of(b.analysis.epsilon);
  decide(dom, ve);
  if (ve) {
    dom.status = vm && vm->holds && ve->holds ? VerdictStatus::Holds : dom.status;
    set_value(dom, "p_star", p_star_value(b.p_star),
              fmt::format("{} vs box {:.4g}", p_star_text("p*", b.p_star), p_box));
    dom.message = fmt::format("worst epsilon over the box in [{}, {}]; {}", num(ve->worst), num(ve->attained),
                              b.p_star.message);
  }
  out.push_back(dom);

  const BoxWorstCase* vb = verified_of(b.analysis.beta);
  decide(beta, vb);
  if (vb) {
    beta.guarantee = GuaranteeKind::Verified;  // verified over the box and in time
    set_value(beta, "p_star_beta", p_star_value(b.p_star_beta),
              fmt::format("{} vs box {:.4g}", p_star_text("p*_beta", b.p_star_beta), p_box));
    beta.message = fmt::format("worst beta_required over the box <= {} against min beta_ii = {}; {}", num(vb->worst),
                               num(b.analysis.beta_given), b.p_star_beta.message);
  }
  out.push_back(beta);

  // (46) at the configured k_s, proven over the box by interval branch and bound (or refuted).
  const BoxWorstCase* vk = verified_of(b.analysis.ks);
  const BoxWorstCase* vw = verified_of(b.analysis.W);
  decide(ks, vk);
  if (vk) {
    set_value(ks, "p_star_certificate", p_star_value(b.p_star_certificate),
              fmt::format("{} vs box {:.4g}", p_star_text("p*_cert", b.p_star_certificate), p_box));
    ks.message = fmt::format("worst (46) margin lambda0 - rho2^2/(4 lambda_min(k_s)) over the box >= {}; W > 0 over the "
                             "box: {}; {}",
                             num(vk->worst),
                             !vw ? "not analysed" : vw->holds ? "proven" : vw->counterexample ? "refuted" : "undecided",
                             b.p_star_certificate.message);
  }
  out.push_back(ks);
}

void simulation_verdicts(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict guard = verdict(ReviewCondition::GuardClipping, "guard (6) never clips in the Monte Carlo study", "(6)");
  ConditionVerdict mc = verdict(ReviewCondition::MonteCarlo, "every Monte Carlo case converges", "section 4");
  ConditionVerdict step = verdict(ReviewCondition::StepStability, "RK4 step inside the stability region of the loop",
                                  "docs/paper-notes.md §2");
  if (!r.monte_carlo) {
    not_covered(guard, "not run: the Monte Carlo stage was skipped");
    not_covered(mc, "not run: the Monte Carlo stage was skipped");
    out.push_back(guard);
    out.push_back(mc);
  } else {
    const MonteCarloResult& m = *r.monte_carlo;
    const std::string sampled = fmt::format("sampled ({} cases, seed {})", m.total, m.seed);
    std::int64_t clipped = 0;
    double worst_clip = 0.0;
    for (const MonteCarloCase& c : m.cases) {
      if (c.simulation.summary.clipped_time > 0.0) ++clipped;
      worst_clip = std::max(worst_clip, c.simulation.summary.clipped_time);
    }
    guard.status = clipped == 0 ? VerdictStatus::Holds : VerdictStatus::Fails;
    guard.guarantee = GuaranteeKind::Sampled;
    guard.guarantee_text = sampled;
    set_value(guard, "max_clipped_time", worst_clip,
              fmt::format("clipped in {}/{} cases, up to {} s", clipped, m.total, num(worst_clip)));
    guard.message = clipped == 0
                        ? "u_d stayed below theta2_hat - epsilon_sat in every case: the unclipped loop the proof covers"
                        : "the guard clipped u_d: the certificate covers the unclipped loop only, so these runs are outside it";
    out.push_back(guard);

    mc.status = m.converged == m.total ? VerdictStatus::Holds : VerdictStatus::Fails;
    mc.guarantee = GuaranteeKind::Sampled;
    mc.guarantee_text = sampled;
    const double bound = r.failure ? r.failure->upper_bound : kNaN;
    set_value(mc, "failure_probability_upper_bound", bound,
              fmt::format("{}/{} converged; failure probability <= {:.3g} % (95 %)", m.converged, m.total, 100.0 * bound));
    mc.message = r.failure ? r.failure->message : std::string();
    if (m.unstable_step > 0)
      mc.message = fmt::format("{} of {} cases ran with an RK4 step outside the stability region of their loop and "
                               "count as not converged (numerical results){}{}",
                               m.unstable_step, m.total, mc.message.empty() ? "" : "; ", mc.message);
    out.push_back(mc);
  }
  if (!r.step) {
    not_covered(step, "not run");
  } else {
    const StepStabilityResult& s = *r.step;
    step.status = s.status == StepStability::Unstable ? VerdictStatus::Fails
                  : s.status == StepStability::Stable ? VerdictStatus::Holds
                                                      : VerdictStatus::NotCovered;
    step.guarantee = s.status == StepStability::NotFixedStep ? GuaranteeKind::None : GuaranteeKind::Exact;
    step.guarantee_text = s.status == StepStability::NotFixedStep
                              ? "none (adaptive integrator)"
                              : fmt::format("exact eigenvalue test of the linear part at {} parameter points (a "
                                            "necessary condition for the nonlinear loop)",
                                            s.points);
    set_value(step, "max_stable_step", s.max_stable_step,
              fmt::format("step {} s, largest stable {} s", num(s.step), num(s.max_stable_step)));
    step.message = s.message;
  }
  out.push_back(step);
}

/// The guarantee of a region failure: the conditions decided algebraically are exact; (33)
/// rests on the proven bounds of ζ in time (verified); the guard bound and V(0) at the origin
/// are rigorous bounds, so "no certified set" is exact for the method (the proof cannot be
/// made), not a claim that the loop leaves a set.
GuaranteeKind region_failure_guarantee(RegionStatus status) {
  return status == RegionStatus::BetaFails ? GuaranteeKind::Verified : GuaranteeKind::Exact;
}

std::string basin_sentence(const RegionScalePoint& p, const RegionSweepResult& r) {
  if (!p.basin) return "basins not simulated";
  const BasinResult& b = *p.basin;
  if (b.status == BasinStatus::NotSimulated) return "basin not simulated (the stable RK4 step exceeds region.max_run_steps)";
  if (b.status == BasinStatus::OriginFails) return "simulated basin: the loop fails near the origin";
  return fmt::format("simulated basin at theta_hat: min ||e(0)|| {}{} over {} directions (sampled, seed {})",
                     b.min_beyond_limit ? ">= " : "", num(b.min_radius), b.directions.size(), r.seed);
}

void region_verdicts(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict reg = verdict(ReviewCondition::Region, "certified attraction region at the configured gains (c = 1)",
                                 "(46)-(49) with the guard (6)");
  if (!r.region || r.region->points.empty() || r.region->points.front().scale != 1.0) {
    not_covered(reg, "not run: the region stage was skipped");
    out.push_back(reg);
    return;
  }
  const RegionSweepResult& g = *r.region;
  const RegionScalePoint& c1 = g.points.front();  // c = 1: the configured k_s

  // The region at theta_hat for the configured gains: either test gives a certified set.
  const bool paper = c1.point_paper.status == RegionStatus::Certified;
  const bool W = c1.point_W.status == RegionStatus::Certified;
  const auto first = [](const std::optional<double>& c) { return c ? num(*c) : std::string("none"); };
  const std::string grid = g.points.size() == 1 ? std::string("c = 1 only")
                                                : fmt::format("c in [{}, {}], {} scales", num(g.points.front().scale),
                                                              num(g.points.back().scale), g.points.size());
  if ((paper || W) && r.configuration.scenario.controller.mu1_sign != Mu1Sign::Convergent) {
    // The sets rest on the proof, whose premise the printed sign of (16) breaks.
    reg.status = VerdictStatus::Fails;
    reg.guarantee = GuaranteeKind::Exact;
    reg.guarantee_text = kExact;
    set_value(reg, "certified_radius", kNaN, "no certificate (controller.mu1_sign = \"paper\")");
    reg.message = std::string(kPaperSignMessage) + "; " + basin_sentence(c1, g);
  } else if (paper || W) {
    const CertifiedSet& best = W && (!paper || c1.point_W.radius >= c1.point_paper.radius) ? c1.point_W : c1.point_paper;
    reg.status = VerdictStatus::Holds;
    reg.guarantee = GuaranteeKind::Verified;
    reg.guarantee_text = "certified by the Lyapunov argument with the guard (exact radius for V(0) over the ball); "
                         "beta_required (33) rests on proven bounds of zeta in time";
    set_value(reg, "certified_radius", best.radius,
              fmt::format("||e(0)|| < {} ({} test, {} limit)", num(best.radius), best.test == LyapunovTest::W ? "W" : "(46)",
                          to_string(best.binding)));
    reg.message = fmt::format("(46): {}; W: {}; {}", paper ? "R = " + num(c1.point_paper.radius) : c1.point_paper.message,
                              W ? "R = " + num(c1.point_W.radius) : c1.point_W.message, basin_sentence(c1, g));
  } else {
    reg.status = VerdictStatus::Fails;
    reg.guarantee = region_failure_guarantee(c1.point_W.status);
    reg.guarantee_text = reg.guarantee == GuaranteeKind::Verified
                             ? "beta_required (33) rests on proven bounds of zeta in time"
                             : kExact;
    set_value(reg, "certified_radius", kNaN, fmt::format("no certified set ({})", to_string(c1.point_W.status)));
    reg.message = fmt::format("{}; first certified scale on the grid ({}): (46) {}, W {}; {}", c1.point_W.message, grid,
                              first(g.first_certified_scale), first(g.first_certified_scale_W), basin_sentence(c1, g));
  }
  out.push_back(reg);
}

void optimization_verdict(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict v = verdict(ReviewCondition::Optimization,
                               "gain optimization: the best gains keep the start's certificate conditions and do no worse "
                               "than the start on held-out cases",
                               "-");
  if (!r.optimization) {
    not_covered(v, "not run: the optimization stage was skipped");
    out.push_back(v);
    return;
  }
  const GainOptimizationResult& o = *r.optimization;
  const CaseSetCost& vs = o.validation_start;
  const CaseSetCost& vb = o.validation_best;
  switch (o.status) {
    case GainOptimizationStatus::Improved:
    case GainOptimizationStatus::NoImprovement: v.status = VerdictStatus::Holds; break;
    case GainOptimizationStatus::WorseOnValidation:
    case GainOptimizationStatus::Infeasible:
    case GainOptimizationStatus::CertificateLost: v.status = VerdictStatus::Fails; break;
  }
  v.guarantee = GuaranteeKind::Optimized;
  v.guarantee_text = fmt::format("optimized ({} evaluations of {} training cases, seed {}; no claim of global "
                                 "optimality); validated: sampled ({} cases, seed {})",
                                 o.evaluations, o.training_start.total, o.training_start.seed, vs.total, vs.seed);
  set_value(v, "validation_cost_best", vb.cost,
            fmt::format("validation cost {} vs start {} ({})", num(vb.cost), num(vs.cost), to_string(o.status)));
  v.message = o.message + (o.generalization == GeneralizationVerdict::Overfit ? "; " + o.generalization_message : "");
  out.push_back(v);
}

void identification_verdict(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict v = verdict(ReviewCondition::Identification, "SJA parameter identification", "(2)");
  // Identification needs measured data, which a scenario does not hold; an identified box
  // enters the review as the configured box (`sjacert identify --box-out`, then --config).
  const std::string& box_source = r.configuration.scenario.uncertainty.source;
  not_covered(v, box_source.empty()
                     ? "not run: identification needs bench or flight data (sjacert identify); the box is the "
                       "configured one"
                     : "not run here; the configured box comes from: " + box_source);
  out.push_back(v);
}

}  // namespace

std::vector<ConditionVerdict> review_verdicts(const ReviewResult& r) {
  std::vector<ConditionVerdict> v;
  point_verdicts(r, v);
  box_verdicts(r, v);
  simulation_verdicts(r, v);
  region_verdicts(r, v);
  optimization_verdict(r, v);
  identification_verdict(r, v);
  std::stable_sort(v.begin(), v.end(), [](const ConditionVerdict& a, const ConditionVerdict& b) {
    return static_cast<int>(a.condition) < static_cast<int>(b.condition);
  });
  return v;
}

bool review_stage_available(ReviewStage) { return true; }

ReviewPlan review_plan(const Configuration& c, ReviewDepth depth) {
  ReviewPlan p;
  p.depth = depth;
  const bool quick = depth == ReviewDepth::Quick;
  // Box and p*: the options of `sjacert certify` (its box budget for both).
  p.box.max_boxes = p.p_star.max_boxes;
  // Envelope: the sweep of `sjacert envelope`, with simulations per level.
  p.envelope.run = c.run;
  p.envelope.simulate = true;
  p.envelope.simulation_cases = quick ? 5 : 20;
  if (quick) {
    p.envelope.steps = 6;
    p.envelope.samples = 5000;
  }
  p.envelope.p_star.max_deviation = std::max(p.envelope.p_star.max_deviation, p.envelope.max_deviation);
  // Design: `sjacert design` (orderings and allocation, validated); quick: a short search.
  p.design.run = c.run;
  if (quick) {
    p.design.optimizer.global_max_evaluations = 80;
    p.design.optimizer.local_max_evaluations = 40;
    p.design.validation_cases = 10;
  }
  // Monte Carlo: the configured study, with at least 1000 cases for the full review.
  p.monte_carlo = monte_carlo_options(c.run);
  p.monte_carlo.recording = SeriesRecording::Record;
  if (!quick) p.monte_carlo.settings.cases = std::max<std::int64_t>(p.monte_carlo.settings.cases, 1000);
  // Region: `sjacert region` with the [region] settings (c = 1 first: the configured gains);
  // quick: c = 1 and the first directions only.
  p.region = region_sweep_options(c.run);
  if (quick) {
    p.region.scale_min = p.region.scale_max = 1.0;
    p.region.scale_steps = 1;
    p.region.settings.directions = std::min(p.region.settings.directions, kQuickRegionDirections);
  }
  // Optimization: `sjacert optimize` (quick: a few evaluations on a few cases).
  p.optimization = gain_optimization_options(c.run);
  if (quick) {
    p.optimization.budget = kQuickOptimizationBudget;
    p.optimization.problem.train_cases = std::min(p.optimization.problem.train_cases, kQuickTrainCases);
    p.optimization.problem.validate_cases = std::min(p.optimization.problem.validate_cases, kQuickValidateCases);
  }
  return p;
}

std::vector<std::pair<ReviewStage, double>> review_stage_weights(const ReviewPlan& p) {
  // Rough cost in seconds on one core of the development machine (README "Speed": a 10 s
  // bantam simulation, 10^4 RK4 steps, takes 3 ms, so about 3e-7 s per step).
  const SimulationSettings& sim = p.monte_carlo.simulation;
  const double per_simulation = 3e-7 * sim.horizon / std::max(sim.step, 1e-6);
  const double levels = p.envelope.steps + 1.0;
  return {{ReviewStage::Point, 0.2},
          {ReviewStage::StepCheck, 0.02},
          {ReviewStage::Box, 0.5},
          {ReviewStage::Envelope, levels * (static_cast<double>(p.envelope.samples) * 2e-6 +
                                            p.envelope.simulation_cases * per_simulation) + 0.3},
          {ReviewStage::Design, (p.design.optimizer.global_max_evaluations + p.design.optimizer.local_max_evaluations) * 1.5e-3 +
                                    p.design.validation_cases * per_simulation + 0.3},
          {ReviewStage::MonteCarlo, static_cast<double>(p.monte_carlo.settings.cases) * per_simulation},
          // Box points (certificates), then about 15 bisection runs per direction at theta_hat
          // and at the box's worst point for each simulated scale (for bantam the scales above
          // c ~ 10^3 are too stiff to simulate, and stop at the certificates).
          {ReviewStage::Region, static_cast<double>(p.region.settings.box_samples) * 2e-4 +
                                    std::min(p.region.scale_steps, 7) * 2.0 * p.region.settings.directions * 15.0 *
                                        per_simulation},
          // Every evaluation simulates the training set, the validation both tunings, on the
          // batched kernel (README "Speed": about 1/16 of a recorded scalar run per case).
          {ReviewStage::Optimization,
           (static_cast<double>(p.optimization.budget) * static_cast<double>(p.optimization.problem.train_cases) +
            2.0 * static_cast<double>(p.optimization.problem.validate_cases)) *
               per_simulation / 16.0}};
}

ReviewResult run_review(const Configuration& configuration, const ReviewOptions& options) {
  ReviewResult r;
  r.configuration = configuration;
  r.plan = review_plan(configuration, options.depth);
  r.skipped = options.skip;
  r.threads = resolve_threads(options.threads);
  ReviewPlan& plan = r.plan;
  plan.envelope.threads = plan.design.threads = plan.monte_carlo.threads = options.threads;
  plan.region.threads = plan.optimization.threads = options.threads;
  const Scenario& s = r.configuration.scenario;

  std::vector<std::pair<ReviewStage, double>> stages;
  for (const auto& st : review_stage_weights(plan))
    if (!options.skip.count(st.first)) stages.push_back(st);
  StageClock clock(stages, options.progress);
  auto run = [&](ReviewStage stage, auto&& body) {
    if (options.skip.count(stage)) return;
    clock.begin(stage);
    const Clock::time_point start = Clock::now();
    body();
    r.timings.push_back({stage, seconds_since(start)});
    clock.end();
  };

  run(ReviewStage::Point, [&] { r.point = Certifier(s, plan.certification).certify(nominal_point(s)); });
  run(ReviewStage::StepCheck, [&] { r.step = check_rk4_step(s, plan.monte_carlo.simulation); });
  std::optional<EnvelopeAnalyzer> analyzer;
  auto get_analyzer = [&]() -> const EnvelopeAnalyzer& {
    if (!analyzer) analyzer.emplace(s);
    return *analyzer;
  };
  run(ReviewStage::Box, [&] {
    const EnvelopeAnalyzer& a = get_analyzer();
    BoxReview b;
    b.analysis = a.analyze(scenario_box(s), plan.box);
    b.disturbance_samples = a.samples().samples();
    PStarOptions po = plan.p_star;
    po.progress = [&](int done, int total) { clock.report(0.3 + 0.25 * done / std::max(total, 1)); };
    b.p_star = a.p_star(BoxCondition::Dominance, po);
    po.progress = [&](int done, int total) { clock.report(0.55 + 0.25 * done / std::max(total, 1)); };
    b.p_star_beta = a.p_star(BoxCondition::Beta, po);
    po.progress = [&](int done, int total) { clock.report(0.8 + 0.2 * done / std::max(total, 1)); };
    b.p_star_certificate = a.p_star(BoxCondition::Certificate, po);
    r.box = std::move(b);
  });
  run(ReviewStage::Envelope, [&] {
    EnvelopeOptions eo = plan.envelope;
    eo.progress = [&](int done, int total) { clock.report(static_cast<double>(done) / std::max(total, 1)); };
    r.envelope = get_analyzer().sweep(eo);
  });
  run(ReviewStage::Design, [&] {
    DesignOptions d = plan.design;
    d.progress = [&](int done, int total) { clock.report(static_cast<double>(done) / std::max(total, 1)); };
    r.design = design(s, d);
  });
  run(ReviewStage::MonteCarlo, [&] {
    MonteCarloOptions mo = plan.monte_carlo;
    mo.progress = [&](std::int64_t done, std::int64_t total) {
      clock.report(static_cast<double>(done) / static_cast<double>(std::max<std::int64_t>(total, 1)));
    };
    r.monte_carlo = run_monte_carlo(s, mo);
    r.failure = failure_probability_bound(r.monte_carlo->total - r.monte_carlo->converged, r.monte_carlo->total,
                                          plan.failure);
  });
  run(ReviewStage::Region, [&] {
    RegionSweepOptions ro = plan.region;
    ro.progress = [&](std::int64_t done, std::int64_t total) {
      clock.report(static_cast<double>(done) / static_cast<double>(std::max<std::int64_t>(total, 1)));
    };
    r.region = sweep_region(s, ro);
  });
  run(ReviewStage::Optimization, [&] {
    GainOptimizationOptions go = plan.optimization;
    const double per_evaluation = 1.0 / (go.budget + 2.0 * static_cast<double>(go.problem.validate_cases) /
                                                         static_cast<double>(std::max<std::int64_t>(go.problem.train_cases, 1)));
    go.progress = [&](const GainOptimizationProgress& p) {
      clock.report(p.stage == GainOptimizationStage::Validation
                       ? 1.0 - (2 - p.validation_done) * (1.0 - go.budget * per_evaluation) / 2.0
                       : p.evaluations * per_evaluation);
    };
    r.optimization = optimize_gains(s, go);
  });
  r.verdicts = review_verdicts(r);
  r.total_seconds = clock.elapsed();
  return r;
}

}  // namespace sjacert
