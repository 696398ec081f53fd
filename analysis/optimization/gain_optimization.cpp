#include "analysis/optimization/gain_optimization.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "analysis/certificate/certification.hpp"
#include "analysis/optimization/gain_constraints.hpp"
#include "analysis/optimization/gain_point_certificate.hpp"
#include "analysis/optimization/gain_variables.hpp"
#include "model/allocation.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/state_order.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

using namespace gain_search;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Corners are enumerated only up to this many arrays (2^16 certificate points).
constexpr int kMaxCornerArrays = 16;

DeviationBox symmetric_box(const Scenario& s, double d) {
  const RelativeBounds b = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), d));
  return {b, b};
}

}  // namespace

double estimated_seconds_left(const GainOptimizationProgress& p, double study_seconds, double evaluation_seconds,
                              std::int64_t train_cases, std::int64_t validate_cases) {
  const double left = static_cast<double>(std::max(0, p.budget - p.evaluations));
  const double validation = 2.0 * study_seconds * static_cast<double>(validate_cases) /
                            static_cast<double>(std::max<std::int64_t>(train_cases, 1));
  return left * evaluation_seconds + validation + (p.certificate_repeated ? p.certificate_seconds : 0.0);
}

// ------------------------------------------------------------------------------------------

std::string_view certificate_condition_label(CertificateCondition c) {
  switch (c) {
    case CertificateCondition::Decomposition: return "the S*T decomposition (Lemma 1)";
    case CertificateCondition::Dominance: return "dominance epsilon > 0 (21)";
    case CertificateCondition::BetaWithGust: return "the beta bound (33) with the gust";
    case CertificateCondition::BetaWithoutGust: return "the beta bound (33) with the gust off";
    case CertificateCondition::KsPaper: return "the k_s condition (46)";
    case CertificateCondition::KsW: return "the k_s condition W > 0";
    case CertificateCondition::PStar: return "p* >= optimize.min_p_star";
  }
  return "?";
}

void GainOptimizationOptions::validate(const Scenario& s) const {
  problem.validate("");
  simulation.validate("");
  criterion.validate("", "");
  if (global == GlobalAlgorithm::None && local == LocalAlgorithm::None)
    fail_constraint("", "algorithm", "none+none", "at least one of the global and local stages is needed");
  const double minimum_budget = global == GlobalAlgorithm::None || local == LocalAlgorithm::None ? 2.0 : 3.0;
  if (!(budget >= minimum_budget))
    fail_constraint("", "budget", std::to_string(budget),
                    fmt::format("must be >= {} with {} (the start and one evaluation per stage)", minimum_budget,
                                minimum_budget > 2.0 ? "a global and a local stage" : "one stage"));
  if (!(global_share > 0.0 && global_share < 1.0))
    fail_constraint("", "global_share", global_share, "must lie in (0, 1)");
  require_non_negative("", "xtol_abs", xtol_abs);
  require_non_negative("", "ftol_rel", ftol_rel);
  require_in("", "initial_step", initial_step, 0.0, 0.5, "must lie in (0, 0.5]");
  require_non_negative("", "overfit_tolerance", overfit_tolerance);
  require_at_least("", "threads", threads, 0.0);
  if (problem.vary_epsilon_sat) {
    const double floor = s.theta_hat.theta2.minCoeff();
    if (!(problem.epsilon_sat.max < floor))
      fail_constraint("", "optimize.epsilon_sat_bounds", problem.epsilon_sat.max,
                      fmt::format("the maximum must stay below min theta2_hat = {} (the guard (6))", format_value(floor)));
  }
  if (problem.vary_allocation && s.m() <= s.n())
    fail_constraint("", "optimize.vary_allocation", "true",
                    fmt::format("needs more arrays than states (m = {}, n = {}): K = pinv(B_hat) is the only right "
                                "inverse",
                                s.m(), s.n()));
  if (problem.certificate_points == CertificatePoints::Corners && s.m() > kMaxCornerArrays &&
      (problem.ks_condition != KsConstraint::Off || problem.beta_condition != BetaConstraint::Off))
    fail_constraint("", "optimize.certificate_points", "corners",
                    fmt::format("2^{} corners are too many (at most {} arrays)", s.m(), kMaxCornerArrays));
}

GainOptimizationOptions gain_optimization_options(const RunSettings& run) {
  GainOptimizationOptions o;
  o.problem = run.optimize;
  o.simulation = run.simulation;
  o.criterion = run.montecarlo.criterion;
  return o;
}

Scenario apply_tuning(const Scenario& s, const Tuning& t) {
  Scenario out = s;
  out.gains = t.gains;
  out.controller.epsilon_sat = t.epsilon_sat;
  if (t.Z.size() > 0) out.controller.allocation = t.K;
  return out;
}

Tuning scenario_tuning(const Scenario& s) {
  Tuning t;
  t.gains = s.gains;
  t.epsilon_sat = s.controller.epsilon_sat;
  t.K = allocation_matrix(s);
  return t;
}

CaseSetCost training_cost(const Scenario& s, const GainOptimizationOptions& o, const Tuning& t,
                          const CostScales& scales) {
  const MonteCarloOptions train =
      case_set_options(s, o, o.problem.train_cases, o.problem.train_seed, o.problem.train_deviation);
  return case_set_cost(run_monte_carlo(apply_tuning(s, t), train), o.problem, scales);
}

MonteCarloOptions case_set_options(const Scenario& s, const GainOptimizationOptions& o, std::int64_t cases,
                                   std::uint64_t seed, const std::optional<double>& deviation) {
  MonteCarloOptions mo;
  mo.settings.cases = cases;
  mo.settings.seed = seed;
  mo.settings.criterion = o.criterion;
  mo.simulation = o.simulation;
  mo.threads = o.threads;
  mo.recording = SeriesRecording::Off;
  if (deviation) mo.box = symmetric_box(s, *deviation);
  return mo;
}

GainOptimizationResult optimize_gains(const Scenario& s, const GainOptimizationOptions& options) {
  options.validate(s);
  require_box_analysis_size(s);  // p* of the start and the best are part of the result
  const OptimizeSettings& o = options.problem;
  GainOptimizationResult res;
  res.options = options;
  res.options.progress = nullptr;

  const MonteCarloOptions train = case_set_options(s, options, o.train_cases, o.train_seed, o.train_deviation);
  const std::optional<double> vdev = o.validate_deviation ? o.validate_deviation : o.train_deviation;
  const MonteCarloOptions validate = case_set_options(s, options, o.validate_cases, o.validate_seed, vdev);
  res.train_box = train.box ? *train.box : scenario_deviation_box(s);
  res.validate_box = validate.box ? *validate.box : scenario_deviation_box(s);

  const Variables vars(s, o);
  res.variable_names = vars.names();
  res.ranges = vars.ranges();
  res.start = vars.start(s);
  const Eigen::VectorXd x_start = vars.encode(res.start);

  GainOptimizationProgress progress;
  progress.budget = options.budget;
  auto report = [&](GainOptimizationStage stage) {
    progress.stage = stage;
    if (options.progress) options.progress(progress);
  };

  struct Evaluation {
    CaseSetCost cost;
    Eigen::VectorXd c;
  };
  auto violation = [](const Eigen::VectorXd& c) { return c.size() ? std::max(0.0, c.maxCoeff()) : 0.0; };

  // --- the start: its training study fixes the scales of the cost; it is timed by the caller
  // for the estimate, so the one-time work below comes after its report.
  const Scenario start_scenario = apply_tuning(s, res.start);
  const MonteCarloResult start_study = run_monte_carlo(start_scenario, train);
  res.scales = cost_scales(start_study, o);
  res.training_start = case_set_cost(start_study, o, res.scales);
  res.evaluations = 1;
  progress.evaluations = 1;
  progress.best_cost = res.training_start.cost;
  report(GainOptimizationStage::Start);

  // --- the certificate of the start, at the points where the conditions are imposed; with
  // keep_certificate the conditions it satisfies there become constraints.  Certificate data
  // and p* depend on K only: computed once unless the allocation is searched.
  const bool vary_K = o.vary_allocation;
  const bool requested_certificate = o.ks_condition != KsConstraint::Off || o.beta_condition != BetaConstraint::Off;
  const CertificatePoints which =
      requested_certificate || o.keep_certificate ? o.certificate_points : CertificatePoints::Nominal;
  const std::vector<SjaParameters> points = certificate_points(s, which, res.train_box);
  const auto certificate_clock = std::chrono::steady_clock::now();
  const std::vector<PointData> start_data = point_data(start_scenario, points);
  const double p_star_start = verified_p_star(s, res.start.K);
  res.certificate_start = summarize_certificate(start_scenario, start_data, which, p_star_start);
  progress.certificate_seconds = seconds_since(certificate_clock);
  progress.certificate_repeated = vary_K;

  std::vector<ConstraintSpec> specs;
  auto add = [&](ConstraintKind k, ConstraintOrigin origin) {
    for (const ConstraintSpec& c : specs)
      if (c.kind == k) return;
    specs.push_back({k, origin});
  };
  if (o.v_max) add(ConstraintKind::PeakVoltage, ConstraintOrigin::Requested);
  if (o.require_convergence) add(ConstraintKind::Convergence, ConstraintOrigin::Requested);
  if (o.ks_condition == KsConstraint::Paper) add(ConstraintKind::KsPaper, ConstraintOrigin::Requested);
  if (o.ks_condition == KsConstraint::W) add(ConstraintKind::KsW, ConstraintOrigin::Requested);
  if (o.beta_condition == BetaConstraint::WithGust) add(ConstraintKind::BetaWithGust, ConstraintOrigin::Requested);
  if (o.beta_condition == BetaConstraint::WithoutGust)
    add(ConstraintKind::BetaWithoutGust, ConstraintOrigin::Requested);
  if (o.min_p_star) add(ConstraintKind::PStar, ConstraintOrigin::Requested);
  if (o.keep_certificate) {
    const CertificateSummary& a = res.certificate_start;
    const int n = a.points;
    // ε > 0 depends on K only: it can be lost only when K is searched.
    if (vary_K && a.dominance == n) add(ConstraintKind::Dominance, ConstraintOrigin::Kept);
    if (a.ks_paper == n) add(ConstraintKind::KsPaper, ConstraintOrigin::Kept);
    if (a.ks_W == n) add(ConstraintKind::KsW, ConstraintOrigin::Kept);
    if (a.beta_with_gust == n) add(ConstraintKind::BetaWithGust, ConstraintOrigin::Kept);
    if (a.beta_without_gust == n) add(ConstraintKind::BetaWithoutGust, ConstraintOrigin::Kept);
  }
  std::sort(specs.begin(), specs.end(), [](const ConstraintSpec& a, const ConstraintSpec& b) { return a.kind < b.kind; });
  const Constraints constraints(options, specs, points);
  const int nc = constraints.size();

  const double fixed_p_star = p_star_start;
  auto constraint_values = [&](const Tuning& t, const Scenario& tuned, const MonteCarloResult& study) {
    const std::vector<PointData> data =
        constraints.needs_certificate() && vary_K ? point_data(tuned, constraints.points()) : start_data;
    const double p = o.min_p_star ? (vary_K ? estimated_p_star(s, t.K) : fixed_p_star) : 0.0;
    return constraints.values(tuned, study, data, p);
  };
  auto evaluate = [&](const Tuning& t) {
    const Scenario tuned = apply_tuning(s, t);
    const MonteCarloResult study = run_monte_carlo(tuned, train);
    Evaluation e{case_set_cost(study, o, res.scales), constraint_values(t, tuned, study)};
    ++res.evaluations;
    return e;
  };
  const auto constraint_clock = std::chrono::steady_clock::now();
  const Evaluation start{res.training_start, constraint_values(res.start, start_scenario, start_study)};
  progress.evaluation_certificate_seconds = vary_K ? seconds_since(constraint_clock) : 0.0;
  report(GainOptimizationStage::Certificate);
  const double start_violation = violation(start.c);
  progress.best_violation = start_violation;

  // --- the search
  std::map<std::vector<double>, Evaluation> seen;  // by search point, for the best's figures
  auto key_of = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return std::vector<double>(x.data(), x.data() + x.size()); };
  res.start_outside_bounds = vars.outside(res.start);
  if (res.start_outside_bounds.empty()) seen.emplace(key_of(x_start), start);  // the start point is the start
  const bool decided_infeasible = o.min_p_star && !vary_K && fixed_p_star < *o.min_p_star;
  if (decided_infeasible) {
    res.search.status = GlobalMinimizeStatus::Infeasible;
    res.search.message = fmt::format("not searched: p* = {:.6g} (verified) < {} and p* depends on the allocation "
                                     "only (set optimize.vary_allocation)",
                                     fixed_p_star, *o.min_p_star);
    res.search.x = x_start;
    res.search.f = start.cost.cost;
    res.search.c = start.c;
    res.search.max_violation = start_violation;
  } else {
    // The wrapper remembers the points it evaluated (reuse_evaluations), so every call is a
    // new point, except the start, which was evaluated above.
    ConstrainedObjective g = [&](const Eigen::Ref<const Eigen::VectorXd>& x) -> ConstrainedValue {
      const std::vector<double> key = key_of(x);
      auto it = seen.find(key);
      if (it == seen.end()) it = seen.emplace(key, evaluate(vars.decode(x, x_start, res.start))).first;
      const Evaluation& e = it->second;
      SearchRecord rec;
      rec.evaluation = static_cast<int>(res.history.size()) + 1;
      rec.cost = e.cost.cost;
      rec.violation = violation(e.c);
      const SearchRecord* prev = res.history.empty() ? nullptr : &res.history.back();
      const bool better = !prev || (rec.violation == 0.0 ? (prev->best_violation > 0.0 || rec.cost < prev->best_cost)
                                                          : (prev->best_violation > 0.0 &&
                                                             rec.violation < prev->best_violation));
      rec.best_cost = better ? rec.cost : prev->best_cost;
      rec.best_violation = better ? rec.violation : prev->best_violation;
      res.history.push_back(rec);
      progress.evaluations = std::max(progress.evaluations, rec.evaluation);
      progress.best_cost = rec.best_cost;
      progress.best_violation = rec.best_violation;
      report(GainOptimizationStage::Search);
      return ConstrainedValue{e.cost.cost, e.c};
    };
    GlobalMinimizeOptions go;
    go.global = options.global;
    go.local = options.local;
    // The start is the search's first evaluation; CRS2 and ISRES populations that a small
    // budget cannot fill are cut (solvers/global_minimize.hpp).
    const SearchBudget budget =
        search_budget(options.global, options.local, vars.size(), options.budget, options.global_share);
    go.global_max_evaluations = budget.global_max_evaluations;
    go.local_max_evaluations = budget.local_max_evaluations;
    go.global_population = budget.global_population;
    go.global_start = x_start;
    go.initial_points = {x_start};
    go.local_xtol_rel = 0.0;
    go.local_xtol_abs = options.xtol_abs;
    go.local_ftol_abs = 0.0;
    go.local_ftol_rel = options.ftol_rel;
    go.local_initial_step = options.initial_step;
    go.seed = options.seed;
    go.reuse_evaluations = true;
    res.search = constrained_minimize(g, nc, vars.lower(), vars.upper(), go);
  }

  // --- the best: the start, unless the search found a tuning that is feasible and strictly
  // better (a lower training cost, or feasible where the start is not).  The search's own best
  // may be worse: the start's projection when the start lies outside the bounds, or the least
  // violation when nothing is feasible.
  const auto found_it = seen.find(key_of(res.search.x));
  const bool found_feasible = found_it != seen.end() && violation(found_it->second.c) == 0.0;
  const bool take_found = !decided_infeasible && found_feasible &&
                          (start_violation > 0.0 || found_it->second.cost.cost < start.cost.cost);
  res.best = take_found ? vars.decode(res.search.x, x_start, res.start) : res.start;
  const Evaluation& best = take_found ? found_it->second : start;
  const bool unchanged = !take_found || same_tuning(res.best, res.start);
  if (!unchanged)
    for (Eigen::Index j = 0; j < vars.size(); ++j)
      if (vars.lower()(j) < vars.upper()(j) &&
          (res.search.x(j) <= vars.lower()(j) || res.search.x(j) >= vars.upper()(j)))
        res.best_at_bounds.push_back(vars.names()[static_cast<std::size_t>(j)]);
  res.training_best = best.cost;

  for (std::size_t j = 0; j < constraints.specs().size(); ++j) {
    const ConstraintSpec& k = constraints.specs()[j];
    res.constraints.push_back({k.kind, k.origin, constraints.description(k),
                               constraints.guarantee(k.kind, o.train_cases, o.train_seed),
                               start.c(static_cast<Eigen::Index>(j)), best.c(static_cast<Eigen::Index>(j))});
  }

  // --- validation: both tunings on the held-out set, the same scales
  const MonteCarloResult vstart = run_monte_carlo(apply_tuning(s, res.start), validate);
  res.validation_start = case_set_cost(vstart, o, res.scales);
  progress.validation_done = 1;
  report(GainOptimizationStage::Validation);
  res.validation_best = unchanged ? res.validation_start
                                  : case_set_cost(run_monte_carlo(apply_tuning(s, res.best), validate), o, res.scales);
  progress.validation_done = 2;
  report(GainOptimizationStage::Validation);

  // --- the start's worst validation case, replayed with its time series for both tunings
  res.replay_case = res.validation_start.worst_index;
  if (res.replay_case >= 0) {
    SimulationOptions so;
    so.settings = options.simulation;
    so.tail_fraction = options.criterion.tail_fraction;
    so.recording = SeriesRecording::Record;
    const SjaParameters theta = draw_case(s, res.validate_box, o.validate_seed, static_cast<std::uint64_t>(res.replay_case));
    res.replay_start = simulate(apply_tuning(s, res.start), theta, so);
    res.replay_best = unchanged ? res.replay_start : simulate(apply_tuning(s, res.best), theta, so);
  }

  // --- the certificate of the best tuning, and what it lost
  if (unchanged) {
    res.certificate_best = res.certificate_start;
  } else {
    const Scenario best_scenario = apply_tuning(s, res.best);
    const std::optional<double> p_best = vary_K ? verified_p_star(s, res.best.K) : p_star_start;
    res.certificate_best = summarize_certificate(
        best_scenario, vary_K ? point_data(best_scenario, points) : start_data, which, p_best);
    res.certificate_lost = lost_conditions(res.certificate_start, res.certificate_best, o.min_p_star);
  }

  // --- verdicts
  const double vb = res.validation_best.cost, vs = res.validation_start.cost, tb = res.training_best.cost;
  const bool larger_box = res.validate_box.theta1.max_deviation() > res.train_box.theta1.max_deviation() ||
                          res.validate_box.theta2.max_deviation() > res.train_box.theta2.max_deviation();
  const double ts = res.training_start.cost;
  const double gap_best = tb > 0.0 ? vb / tb - 1.0 : 0.0, gap_start = ts > 0.0 ? vs / ts - 1.0 : 0.0;
  std::string gap_text = fmt::format("validation cost {:.4g} vs training {:.4g} ({:+.1f} %; the start: {:+.1f} %)",
                                     vb, tb, 100.0 * gap_best, 100.0 * gap_start);
  const bool overfit = gap_best - gap_start > options.overfit_tolerance;
  res.generalization = overfit ? GeneralizationVerdict::Overfit : GeneralizationVerdict::Consistent;
  if (gap_best > 0.0)
    gap_text = "the best gains do worse on validation than on training: " + gap_text;
  else
    gap_text = "the best gains do as well or better on validation than on training: " + gap_text;
  if (overfit)
    gap_text += fmt::format(": {:.1f} points more than the start, over-fitting to the training cases{}",
                            100.0 * (gap_best - gap_start),
                            larger_box ? " (the validation box is also larger)" : "");
  else if (gap_best > 0.0)
    gap_text += fmt::format(": within {:g} points of the start's gap, the sets differ, no sign of over-fitting",
                            100.0 * options.overfit_tolerance);
  res.generalization_message = gap_text;
  const bool infeasible = decided_infeasible || (start_violation > 0.0 && !take_found);
  const std::string outside_note =
      res.start_outside_bounds.empty()
          ? std::string()
          : fmt::format(" (the start lies outside the bounds in {} and stays a candidate)",
                        fmt::join(res.start_outside_bounds, ", "));
  if (!res.certificate_lost.empty()) {
    std::vector<std::string> lost;
    for (CertificateCondition c : res.certificate_lost) lost.emplace_back(certificate_condition_label(c));
    res.status = GainOptimizationStatus::CertificateLost;
    res.message = fmt::format("certificate lost: the best gains fail {} {}, which the start gains satisfy "
                              "(optimize.keep_certificate = {}); training cost {:.4g} vs {:.4g}, validation {:.4g} vs "
                              "{:.4g}",
                              fmt::join(lost, ", "),
                              which == CertificatePoints::Nominal
                                  ? std::string("at the nominal point")
                                  : fmt::format("at the {} corners of the training box", points.size()),
                              o.keep_certificate ? "true" : "false", tb, ts, vb, vs);
  } else if (infeasible) {
    res.status = GainOptimizationStatus::Infeasible;
    res.message = decided_infeasible
                      ? "infeasible: " + res.search.message
                      : fmt::format("infeasible: no evaluated tuning meets the constraints (least violation {:.4g} "
                                    "after {} evaluations); the best is the start",
                                    std::min(res.search.max_violation, start_violation), res.evaluations);
  } else if (unchanged) {
    res.status = GainOptimizationStatus::NoImprovement;
    res.message = fmt::format("no improvement: no feasible tuning beat the start on the training set ({} "
                              "evaluations); the best is the start{}",
                              res.evaluations, outside_note);
  } else if (start_violation > 0.0) {
    res.status = GainOptimizationStatus::Improved;
    res.message = fmt::format("improved: the start violates the constraints (by {:.4g}), the optimized gains meet "
                              "them; validation cost {:.4g} vs {:.4g} for the start, training {:.4g} vs {:.4g}",
                              start_violation, vb, vs, tb, ts);
  } else if (vb > vs) {
    res.status = GainOptimizationStatus::WorseOnValidation;
    res.message = fmt::format("the optimized gains do WORSE than the start on the validation set: cost {:.4g} vs "
                              "{:.4g} (training: {:.4g} vs {:.4g})",
                              vb, vs, tb, ts);
  } else {
    res.status = GainOptimizationStatus::Improved;
    res.message = fmt::format("improved: validation cost {:.4g} vs {:.4g} for the start; training {:.4g} vs {:.4g}",
                              vb, vs, tb, ts);
  }
  return res;
}

}  // namespace sjacert
