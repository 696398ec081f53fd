// The verdicts of a design review, one per condition (analysis/review/review.hpp: review_verdicts).
// The only place of the review that reads the pass/fail fields of the analysis results (so that a
// change of those types touches this file alone).
#include "analysis/review/review.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "analysis/certificate/parameter_point.hpp"
#include "analysis/simulation/physical_limits.hpp"
#include "model/number_text.hpp"

namespace sjacert {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Why a stage has no result: the scenario rules it out (ReviewResult::not_run), or it was
/// skipped on request.
std::string not_run_message(const ReviewResult& r, ReviewStage stage, std::string_view name) {
  if (const auto it = r.not_run.find(stage); it != r.not_run.end()) return "not run: " + it->second;
  return fmt::format("not run: the {} stage was skipped", name);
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
  // Not `= "-"`: inlined here, GCC 12 reports a false -Wrestrict overlap in basic_string's
  // replace of a one-character literal (https://gcc.gnu.org/bugzilla/show_bug.cgi?id=105329).
  v.value_text.assign(1, '-');
  v.message = std::move(why);
}

void set_value(ConditionVerdict& v, std::string name, double value, std::string text) {
  v.value_name = std::move(name);
  v.value = value;
  v.value_text = std::move(text);
}

constexpr const char* kExact = "exact (algebraic)";

void point_verdicts(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict dec = verdict(ReviewCondition::Decomposition, "S*T decomposition at theta_hat", "Lemma 1, (20)");
  ConditionVerdict dom = verdict(ReviewCondition::Dominance, "diagonal dominance of T at theta_hat", "(21)");
  ConditionVerdict beta = verdict(ReviewCondition::BetaBound, "beta bound at theta_hat", "(33)");
  ConditionVerdict ks = verdict(ReviewCondition::KsCondition, "k_s condition at theta_hat", "(46)");
  ConditionVerdict w = verdict(ReviewCondition::WTest, "W > 0 (exact test of the same Lyapunov function) at theta_hat",
                               "(44) corrected, docs/paper-notes.md §3");
  if (!r.point) {
    for (ConditionVerdict* v : {&dec, &dom, &beta, &ks, &w}) not_covered(*v, not_run_message(r, ReviewStage::Point, "point"));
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
  set_value(dec, "min_leading_minor", min_minor, "min leading minor = " + format_number(min_minor));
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
  set_value(dom, "epsilon", p.dominance.epsilon, "epsilon = " + format_number(p.dominance.epsilon));
  dom.message = p.dominance.message.empty() ? fmt::format("epsilon = min_i m_i = {}, Q = {}", format_number(p.dominance.epsilon),
                                                          format_number(p.dominance.Q))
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
            fmt::format("beta_required = {} vs min beta_ii = {}", format_number(b.required), format_number(beta_min)));
  beta.message = b.message;
  out.push_back(beta);

  const KsConditionResult& k = p.ks;
  ks.status = k.passed ? VerdictStatus::Holds : VerdictStatus::Fails;
  ks.guarantee = GuaranteeKind::Exact;
  ks.guarantee_text = kExact;
  set_value(ks, "margin", k.margin,
            fmt::format("lambda0 - rho2^2/(4 lambda_min(k_s)) = {}", format_number(k.margin)));
  ks.message = fmt::format("rho2 = {}, lambda0 = {}, needs lambda0 > {}; scaling c*k_s: {}", format_number(k.rho2), format_number(k.lambda0),
                           format_number(k.required), k.scaling.message);
  out.push_back(ks);

  w.status = k.W_passed ? VerdictStatus::Holds : VerdictStatus::Fails;
  w.guarantee = GuaranteeKind::Exact;
  w.guarantee_text = kExact;
  set_value(w, "W_min_eig", k.W_min_eig, "lambda_min(W) = " + format_number(k.W_min_eig));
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
    for (ConditionVerdict* v : {&a3, &dom, &beta, &ks}) not_covered(*v, not_run_message(r, ReviewStage::Box, "box"));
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
              fmt::format("min leading minor >= {} on the box p = {:.4g}", format_number(vm->worst), p_box));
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
    dom.message = fmt::format("worst epsilon over the box in [{}, {}]; {}", format_number(ve->worst), format_number(ve->attained),
                              b.p_star.message);
  }
  out.push_back(dom);

  const BoxWorstCase* vb = verified_of(b.analysis.beta);
  decide(beta, vb);
  if (vb) {
    beta.guarantee = GuaranteeKind::Verified;  // verified over the box and in time
    set_value(beta, "p_star_beta", p_star_value(b.p_star_beta),
              fmt::format("{} vs box {:.4g}", p_star_text("p*_beta", b.p_star_beta), p_box));
    beta.message = fmt::format("worst beta_required over the box <= {} against min beta_ii = {}; {}", format_number(vb->worst),
                               format_number(b.analysis.beta_given), b.p_star_beta.message);
  }
  out.push_back(beta);

  // (46) at the configured k_s, proven over the box by interval branch and bound (or refuted).
  const BoxWorstCase* vk = verified_of(b.analysis.ks);
  const BoxWorstCase* vw = verified_of(b.analysis.W);
  decide(ks, vk);
  if (vk) {
    // p*_cert is the deviation up to which every condition holds: name the one that limits it
    // when it is not (46), so that a row that holds on the box does not read as contradicted.
    const PStarResult& pc = b.p_star_certificate;
    const bool other = pc.status != PStarStatus::BeyondMaximum && pc.failing != BoxCheck::Ks && pc.failing != BoxCheck::None;
    set_value(ks, "p_star_certificate", p_star_value(pc),
              fmt::format("{}{} vs box {:.4g}", p_star_text("p*_cert", pc),
                          other ? fmt::format(" (limited by {}, not (46))", to_string(pc.failing)) : std::string(), p_box));
    ks.message = fmt::format("worst (46) margin lambda0 - rho2^2/(4 lambda_min(k_s)) over the box >= {}; W > 0 over the "
                             "box: {}; {}",
                             format_number(vk->worst),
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
  ConditionVerdict limits = verdict(ReviewCondition::PhysicalLimits,
                                    "peaks of u and v within the physical limits in the Monte Carlo study",
                                    "sja.u_limit, sja.v_limit");
  if (!r.monte_carlo) {
    not_covered(guard, not_run_message(r, ReviewStage::MonteCarlo, "Monte Carlo"));
    not_covered(mc, not_run_message(r, ReviewStage::MonteCarlo, "Monte Carlo"));
    not_covered(limits, not_run_message(r, ReviewStage::MonteCarlo, "Monte Carlo"));
    out.push_back(guard);
    out.push_back(mc);
    out.push_back(limits);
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
              fmt::format("clipped in {}/{} cases, up to {} s", clipped, m.total, format_number(worst_clip)));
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

    const LimitsCheck lc = check_limits(r.configuration.scenario, m);
    if (lc.status == LimitsStatus::NotSet) {
      not_covered(limits, lc.message);
    } else {
      limits.status = lc.status == LimitsStatus::Within ? VerdictStatus::Holds : VerdictStatus::Fails;
      limits.guarantee = GuaranteeKind::Sampled;
      limits.guarantee_text = sampled;
      const double use = std::max(lc.u_set ? lc.u_use : 0.0, lc.v_set ? lc.v_use : 0.0);
      set_value(limits, "max_limit_use", use,
                fmt::format("{}/{} cases exceed; up to {} % of a limit", lc.exceeded, lc.runs, format_number(100.0 * use)));
      limits.message = lc.message;
    }
    out.push_back(limits);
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
              fmt::format("step {} s, largest stable {} s", format_number(s.step), format_number(s.max_stable_step)));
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
                     b.min_beyond_limit ? ">= " : "", format_number(b.min_radius), b.directions.size(), r.seed);
}

void region_verdicts(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict reg = verdict(ReviewCondition::Region, "certified attraction region at the configured gains (c = 1)",
                                 "(46)-(49) with the guard (6)");
  if (!r.region || r.region->points.empty() || r.region->points.front().scale != 1.0) {
    not_covered(reg, not_run_message(r, ReviewStage::Region, "region"));
    out.push_back(reg);
    return;
  }
  const RegionSweepResult& g = *r.region;
  const RegionScalePoint& c1 = g.points.front();  // c = 1: the configured k_s

  // The region at theta_hat for the configured gains: either test gives a certified set.
  const bool paper = c1.point_paper.status == RegionStatus::Certified;
  const bool W = c1.point_W.status == RegionStatus::Certified;
  const auto first = [](const std::optional<double>& c) { return c ? format_number(*c) : std::string("none"); };
  const std::string grid = g.points.size() == 1 ? std::string("c = 1 only")
                                                : fmt::format("c in [{}, {}], {} scales", format_number(g.points.front().scale),
                                                              format_number(g.points.back().scale), g.points.size());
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
              fmt::format("||e(0)|| < {} ({} test, {} limit)", format_number(best.radius), best.test == LyapunovTest::W ? "W" : "(46)",
                          to_string(best.binding)));
    reg.message = fmt::format("(46): {}; W: {}; {}", paper ? "R = " + format_number(c1.point_paper.radius) : c1.point_paper.message,
                              W ? "R = " + format_number(c1.point_W.radius) : c1.point_W.message, basin_sentence(c1, g));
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
    not_covered(v, not_run_message(r, ReviewStage::Optimization, "optimization"));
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
            fmt::format("validation cost {} vs start {} ({})", format_number(vb.cost), format_number(vs.cost), to_string(o.status)));
  v.message = o.message + (o.generalization == GeneralizationVerdict::Overfit ? "; " + o.generalization_message : "");
  out.push_back(v);
}

/// The worst case found by search: a case that does not converge falsifies convergence; one
/// that does proves nothing (a search finds cases), hence the guarantee "optimized".
void falsification_verdict(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict v = verdict(ReviewCondition::Falsification,
                               "the worst case found by search converges (Monte Carlo criterion)", "section 4");
  if (!r.robustness) {
    not_covered(v, not_run_message(r, ReviewStage::Robustness, "robustness"));
    out.push_back(v);
    return;
  }
  const FalsifyResult& f = r.robustness->falsification;
  const double tolerance = r.configuration.run.montecarlo.criterion.tolerance;
  v.status = f.worst_converged ? VerdictStatus::Holds : VerdictStatus::Fails;
  v.guarantee = GuaranteeKind::Optimized;
  v.guarantee_text = f.guarantee;
  const std::string measure(to_string(f.measure));
  set_value(v, "worst_" + measure, f.value,
            f.measure == FalsifyMeasure::TailError
                ? fmt::format("worst tail error {} vs tolerance {} ({} simulations)", format_number(f.value), format_number(tolerance),
                              f.simulations)
                : fmt::format("worst {} {} ({} simulations)", measure, format_number(f.value), f.simulations));
  v.message = f.message;
  out.push_back(v);
}

/// The linear part's stability at θ̂ and at the corners evaluated, with the smallest margins.
void loop_margins_verdict(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict v = verdict(ReviewCondition::LoopMargins,
                               "linear loop (sign term of mu1 removed) stable at theta_hat and the box corners, with "
                               "its margins",
                               "-");
  if (!r.robustness) {
    not_covered(v, not_run_message(r, ReviewStage::Robustness, "robustness"));
    out.push_back(v);
    return;
  }
  const LoopMarginsResult& g = r.robustness->margins;
  const std::size_t points = g.points.size();
  v.status = g.unstable_points == 0 && points > 0 ? VerdictStatus::Holds : VerdictStatus::Fails;
  // θ̂ and a finite set of corners: over the box the margins are those of the points evaluated.
  v.guarantee = GuaranteeKind::Sampled;
  v.guarantee_text = fmt::format(
      "sampled ({} points, no seed: theta_hat and {} of the theta1 box; eigenvalues of the linear closed loop and the "
      "frequency response on {} frequencies at those points only, numerical, not interval-verified)",
      points, g.corners_all ? fmt::format("every corner ({})", points - 1) : std::string("the two uniform corners"),
      r.plan.margins.frequencies);
  if (v.status == VerdictStatus::Holds) {
    set_value(v, "disk_margin", g.disk_margin,
              fmt::format("disk margin {}, delay margin {} s (worst of {} points)", format_number(g.disk_margin),
                          format_number(g.delay_margin), points));
  } else {
    double abscissa = -std::numeric_limits<double>::infinity();
    for (const MarginPoint& p : g.points) abscissa = std::max(abscissa, p.spectral_abscissa);
    set_value(v, "spectral_abscissa", points ? abscissa : kNaN,
              fmt::format("unstable at {} of {} points (max Re lambda = {})", g.unstable_points, points, format_number(abscissa)));
  }
  v.message = g.message;
  out.push_back(v);
}

/// The flight computer: every case converges with the configured sample period and delay; the
/// value is the largest sample period found (the largest delay in the text).
void sampled_data_verdict(const ReviewResult& r, std::vector<ConditionVerdict>& out) {
  ConditionVerdict v = verdict(ReviewCondition::SampledData,
                               "sampled-data implementation: every case converges with the configured sample period "
                               "and delay",
                               "-");
  if (!r.robustness) {
    not_covered(v, not_run_message(r, ReviewStage::Robustness, "robustness"));
    out.push_back(v);
    return;
  }
  const SampledRobustnessResult& d = r.robustness->sampled_data;
  v.status = d.configured_converges() ? VerdictStatus::Holds : VerdictStatus::Fails;
  v.guarantee = GuaranteeKind::Sampled;
  v.guarantee_text = d.guarantee;
  auto largest = [](const RobustnessSearch& s) {
    if (std::isnan(s.largest_passing)) return std::string("none");
    return std::isnan(s.smallest_failing) ? fmt::format(">= {} s", format_number(s.largest_passing))
                                          : fmt::format("{} s", format_number(s.largest_passing));
  };
  set_value(v, "max_sample_period", d.period.largest_passing,
            fmt::format("largest sample period {}, largest delay {}", largest(d.period), largest(d.delay)));
  v.message = fmt::format("configured sample period {} s and delay {} s: {} of {} cases converge",
                          format_number(d.configured_sample_period), format_number(d.configured_delay), d.configured_converged, d.cases);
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
  falsification_verdict(r, v);
  loop_margins_verdict(r, v);
  sampled_data_verdict(r, v);
  identification_verdict(r, v);
  std::stable_sort(v.begin(), v.end(), [](const ConditionVerdict& a, const ConditionVerdict& b) {
    return static_cast<int>(a.condition) < static_cast<int>(b.condition);
  });
  return v;
}

}  // namespace sjacert
