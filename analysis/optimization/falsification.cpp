#include "analysis/optimization/falsification.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/global_minimize.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// The objective of a run that did not complete: beyond any finite measure (NLopt minimises
/// −measure and needs finite values).
constexpr double kLost = 1e300;

/// The searched variables in order, with their ranges, and how a point becomes a scenario.
struct SearchSpace {
  std::vector<FalsifyVariable> variables;
  bool gust = false, initial = false, reference = false;
  int m = 0, n = 0;

  Eigen::VectorXd lower() const {
    Eigen::VectorXd v(static_cast<Eigen::Index>(variables.size()));
    for (std::size_t k = 0; k < variables.size(); ++k) v(static_cast<Eigen::Index>(k)) = variables[k].lower;
    return v;
  }
  Eigen::VectorXd upper() const {
    Eigen::VectorXd v(static_cast<Eigen::Index>(variables.size()));
    for (std::size_t k = 0; k < variables.size(); ++k) v(static_cast<Eigen::Index>(k)) = variables[k].upper;
    return v;
  }

  /// The configured scenario with the point x applied (x's order is variables').
  Scenario apply(const Scenario& base, const Eigen::Ref<const Eigen::VectorXd>& x) const {
    Scenario s = base;
    Eigen::Index k = 0;
    for (int j = 0; j < m; ++j) s.theta_true.theta1(j) = base.theta_hat.theta1(j) * x(k++);
    for (int j = 0; j < m; ++j) s.theta_true.theta2(j) = base.theta_hat.theta2(j) * x(k++);
    if (gust) {
      s.gust.onset = x(k++);
      s.gust.U_ds = x(k++);
      s.gust.H = x(k++);
    }
    if (initial)
      for (int i = 0; i < n; ++i) s.x0(i) = x(k++);
    if (reference) s.reference.input.amplitude = x(k++);
    return s;
  }
};

SearchSpace search_space(const Scenario& s, const FalsifyOptions& o, const DeviationBox& box) {
  SearchSpace sp;
  sp.m = s.m();
  sp.n = s.n();
  auto add = [&](std::string name, double a, double b, double value) {
    sp.variables.push_back({std::move(name), std::min(a, b), std::max(a, b), value});
  };
  for (int j = 0; j < sp.m; ++j)
    add(fmt::format("theta1_ratio[{}]", j), 1.0 - box.theta1.minus(j), 1.0 + box.theta1.plus(j), 1.0);
  for (int j = 0; j < sp.m; ++j)
    add(fmt::format("theta2_ratio[{}]", j), 1.0 - box.theta2.minus(j), 1.0 + box.theta2.plus(j), 1.0);
  sp.gust = s.gust.enabled && o.gust_factor > 0.0;
  if (sp.gust) {
    add("gust.onset", 0.0, 0.5 * o.simulation.horizon, s.gust.onset);
    add("gust.U_ds", 0.0, o.gust_factor * s.gust.U_ds, s.gust.U_ds);
    add("gust.H", 0.5 * s.gust.H, 2.0 * s.gust.H, s.gust.H);
  }
  sp.initial = o.initial_error > 0.0;
  if (sp.initial)
    for (int i = 0; i < sp.n; ++i)
      add(fmt::format("x0[{}]", i), s.x0(i) - o.initial_error, s.x0(i) + o.initial_error, s.x0(i));
  sp.reference = o.reference_factor > 0.0 && s.reference.input.kind != ReferenceInput::Kind::Zero;
  if (sp.reference) {
    const double a = s.reference.input.amplitude;
    add("reference.input.amplitude", a * (1.0 - o.reference_factor), a * (1.0 + o.reference_factor), a);
  }
  // The configured value may lie outside a searched range (e.g. an onset beyond T/2): clamp it.
  for (FalsifyVariable& v : sp.variables) v.value = std::clamp(v.value, v.lower, v.upper);
  return sp;
}

}  // namespace

double run_measure(FalsifyMeasure measure, const SimulationResult& r) {
  const bool done = r.status == SimulationStatus::Completed;
  switch (measure) {
    case FalsifyMeasure::TailError: return done ? r.summary.tail_max_error : kInf;
    case FalsifyMeasure::TrackingIntegral:
      return done ? r.summary.rms_error * r.summary.rms_error * r.summary.end_time : kInf;
    case FalsifyMeasure::PeakU: return r.summary.peak_u;
    case FalsifyMeasure::PeakV: return r.summary.peak_v;
    case FalsifyMeasure::ClippedTime: return r.summary.clipped_time;
  }
  return kInf;
}

void FalsifyOptions::validate(const Scenario& s) const {
  // The configured scenario, one point of the global search and one of the polish.
  if (budget < 3 || budget > 1'000'000) fail_constraint("", "budget", budget, "must lie in [3, 1000000]");
  require_non_negative("", "gust_factor", gust_factor);
  require_finite("", "gust_factor", gust_factor);
  require_non_negative("", "initial_error", initial_error);
  require_finite("", "initial_error", initial_error);
  if (!(reference_factor >= 0.0 && reference_factor < 1.0))
    fail_constraint("", "reference_factor", reference_factor, "must lie in [0, 1)");
  if (!(tail_fraction > 0.0 && tail_fraction <= 1.0)) fail_constraint("", "tail_fraction", tail_fraction, "must lie in (0, 1]");
  // The box and the integration, checked as a Monte Carlo study of the same box checks them.
  MonteCarloOptions mc;
  mc.settings.cases = 1;
  mc.simulation = simulation;
  mc.box = box;
  mc.validate(s);
}

FalsifyOptions falsify_options(const RunSettings& run) {
  FalsifyOptions o;
  o.simulation = run.simulation;
  o.tail_fraction = run.montecarlo.criterion.tail_fraction;
  o.seed = run.montecarlo.seed;
  return o;
}

FalsifyResult falsify(const Scenario& scenario, const FalsifyOptions& o, const ConvergenceCriterion& criterion) {
  o.validate(scenario);
  const DeviationBox box = o.box ? *o.box : scenario_deviation_box(scenario);
  const SearchSpace space = search_space(scenario, o, box);
  const int d = static_cast<int>(space.variables.size());

  FalsifyResult result;
  result.measure = o.measure;
  result.variables = space.variables;
  result.gust_searched = space.gust;
  result.initial_searched = space.initial;
  result.reference_searched = space.reference;

  SimulationOptions so;
  so.settings = o.simulation;
  so.tail_fraction = o.tail_fraction;
  so.recording = SeriesRecording::Off;
  double best = -kInf, nominal = 0.0;
  auto measure_at = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const Scenario s = space.apply(scenario, x);
    const SimulationResult r = simulate(s, s.theta_true, so);
    ++result.simulations;
    double v = run_measure(o.measure, r);
    // A run at an unstable RK4 step is a numerical artefact: it earns no credit.
    if (r.step_stability == StepStability::Unstable) {
      ++result.unstable_runs;
      v = 0.0;
    }
    if (result.simulations == 1) nominal = v;  // the first point is the configured scenario
    best = std::max(best, v);
    result.history.push_back(best);
    return v;
  };
  const Eigen::VectorXd lo = space.lower(), hi = space.upper();
  Eigen::VectorXd start(d);
  for (int k = 0; k < d; ++k) start(k) = space.variables[static_cast<std::size_t>(k)].value;

  GlobalMinimizeOptions go;
  go.global = GlobalAlgorithm::Crs2;
  go.local = LocalAlgorithm::Bobyqa;
  const SearchBudget sb = search_budget(go.global, go.local, d, o.budget, 0.7, 1);
  go.global_max_evaluations = sb.global_max_evaluations;
  go.local_max_evaluations = sb.local_max_evaluations;
  go.global_population = sb.global_population;
  go.cap_crs2_evaluations = true;
  go.initial_points = {start};
  go.global_start = start;
  go.seed = o.seed;
  go.local_xtol_rel = 1e-8;
  go.local_initial_step = 0.1;
  const GlobalMinimizeResult g = global_minimize(
      [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
        const double v = measure_at(x);
        return std::isfinite(v) ? -v : -kLost;
      },
      lo, hi, go);
  result.search_status = fmt::format("{}: {}", to_string(g.status), g.message);
  for (int k = 0; k < d; ++k) result.variables[static_cast<std::size_t>(k)].value = g.x(k);

  // The worst case again, with its time series (one more simulation, not counted).
  result.worst = space.apply(scenario, g.x);
  SimulationOptions recorded = so;
  recorded.recording = SeriesRecording::Record;
  result.worst_run = simulate(result.worst, result.worst.theta_true, recorded);
  result.value = run_measure(o.measure, result.worst_run);
  result.worst_converged = converged(result.worst_run, criterion);
  result.nominal_value = nominal;
  result.guarantee = fmt::format(
      "optimized: the worst of {} simulations chosen by a global search (CRS2, seed {}) and a local polish (BOBYQA) "
      "over {} variables; a case found by search, not a bound over the searched set: nothing is proven",
      result.simulations, o.seed, d);
  result.message = fmt::format(
      "worst {} found = {:.6g} (configured scenario: {:.6g}); the worst case {}{}", to_string(o.measure), result.value,
      result.nominal_value,
      result.worst_run.status != SimulationStatus::Completed ? "diverges"
      : result.worst_converged                              ? "converges"
                                                            : "does not converge",
      result.unstable_runs > 0 ? fmt::format("; {} runs at an unstable RK4 step earned no credit", result.unstable_runs)
                               : std::string());
  return result;
}

}  // namespace sjacert
