#include "reports/simulation_report.hpp"

#include <fmt/format.h>

#include "analysis/simulation/failure_probability.hpp"
#include "analysis/simulation/sampled_data.hpp"
#include "analysis/simulation/physical_limits.hpp"
#include "reports/json_util.hpp"

namespace sjacert {

namespace {

/// The share of a limit used, or null when the limit is not set.
nlohmann::json limit_use_json(const Eigen::VectorXd& limit, double use) {
  return limit.size() ? number_or_null(use) : nlohmann::json(nullptr);
}

nlohmann::json summary_json(const Scenario& sc, const SimulationSummary& s) {
  return {{"final_error", number_or_null(s.final_error)},
          {"tail_max_error", number_or_null(s.tail_max_error)},
          {"rms_error", number_or_null(s.rms_error)},
          {"max_error", number_or_null(s.max_error)},
          {"peak_u", number_or_null(s.peak_u)},
          {"peak_v", number_or_null(s.peak_v)},
          {"u_limit_use", limit_use_json(sc.u_limit, s.u_limit_use)},
          {"v_limit_use", limit_use_json(sc.v_limit, s.v_limit_use)},
          {"clipped_time", s.clipped_time},
          {"end_time", s.end_time},
          {"steps", s.steps},
          {"rejected_steps", s.rejected_steps},
          {"forced_steps", s.forced_steps}};
}

std::string integrator_text(const SimulationSettings& s) {
  if (s.integrator == Integrator::Rk4) return fmt::format("RK4, fixed step {:g} s", s.step);
  if (s.integrator == Integrator::Exponential)
    return fmt::format("exponential (ETD2RK, linear part exact), fixed step {:g} s", s.step);
  if (s.integrator == Integrator::Auto) return fmt::format("auto (RK4 or exponential), fixed step {:g} s", s.step);
  return fmt::format("Dormand-Prince 5(4), atol {:g}, rtol {:g}, min step {:g} s", s.abs_tol,
                     s.rel_tol, s.min_step);
}

/// The integrator, and the sampled-data implementation when the controller is sampled.
std::string integrator_text(const Scenario& sc, const SimulationSettings& s) {
  if (!sc.controller.sampled()) return integrator_text(s);
  return fmt::format("RK4 between samples, steps of at most {:g} s; controller sampled every {:g} s{} with a delay of "
                     "{:g} s (zero-order hold)",
                     s.step, effective_sample_period(sc, s), sc.controller.sample_period > 0.0 ? "" : " (the RK4 step)",
                     sc.controller.delay);
}

/// "+/-35.7 %" for a symmetric box with one bound, else "-a % .. +b %" with the largest sides.
std::string bounds_text(const RelativeBounds& b) {
  if (b.minus.size() == 0) return "+/-0 %";
  if (b.is_symmetric()) return fmt::format("+/-{:.4g} %", 100.0 * b.minus.maxCoeff());
  return fmt::format("-{:.4g} % .. +{:.4g} %", 100.0 * b.minus.maxCoeff(), 100.0 * b.plus.maxCoeff());
}

/// " --deviation d" when the study's box is the symmetric ±d for both parameters and every array.
std::string replay_deviation(const DeviationBox& box) {
  const Eigen::VectorXd& d = box.theta1.minus;
  const bool uniform = box.theta1.is_symmetric() && box.theta2.is_symmetric() && box.theta2.minus == d &&
                       d.size() > 0 && (d.array() == d(0)).all();
  return uniform ? fmt::format(" --deviation {}", d(0)) : std::string();
}

nlohmann::json bounds_json(const RelativeBounds& b) {
  if (b.is_symmetric()) return to_json(b.minus);
  return {{"minus", to_json(b.minus)}, {"plus", to_json(b.plus)}};
}

}  // namespace

std::string monte_carlo_guarantee(const MonteCarloResult& r) {
  return fmt::format(
      "sampled: {} cases, seed {}, theta drawn uniformly within {} (theta1) and "
      "{} (theta2) of the estimates; a case converges when the simulation completes, at an RK4 step "
      "inside the stability region of its loop, and max ||e|| over the last {:.4g} % of the horizon is "
      "below {:g}. A sample is evidence, not a guarantee.",
      r.total, r.seed, bounds_text(r.box.theta1), bounds_text(r.box.theta2), 100.0 * r.criterion.tail_fraction,
      r.criterion.tolerance);
}

nlohmann::json failure_probability_json(const MonteCarloResult& r) {
  const FailureProbability f = r.failure_probability();
  return {{"failures", f.failures},
          {"trials", f.trials},
          {"observed", f.observed},
          {"confidence", f.confidence},
          {"upper_bound", f.upper_bound},
          {"method", "one-sided Clopper-Pearson (exact binomial) upper confidence bound; a failure is a case "
                     "that did not converge"},
          {"guarantee", fmt::format("sampled ({} cases, seed {}): evidence about the sampled distribution, not a proof",
                                    r.total, r.seed)},
          {"message", f.message}};
}

nlohmann::json simulation_json(const Scenario& sc, const SimulationResult& r) {
  return {{"scenario", sc.name},
          {"status", r.status},
          {"message", r.message},
          {"step_stability", r.step_stability},
          {"step_stability_message", step_stability_note(r)},
          {"integrator", integrator_text(sc, r.settings)},
          {"horizon", r.settings.horizon},
          {"theta1", to_json(r.theta.theta1)},
          {"theta2", to_json(r.theta.theta2)},
          {"summary", summary_json(sc, r.summary)},
          {"guarantee", "sampled: one simulation of one parameter point"}};
}

std::string simulation_text(const Scenario& sc, const SimulationResult& r) {
  const SimulationSummary& s = r.summary;
  std::string out = fmt::format("Simulation of '{}' ({}), horizon {:g} s\n", sc.name,
                                integrator_text(sc, r.settings), r.settings.horizon);
  out += fmt::format("  status              {}{}{}\n", to_string(r.status), r.message.empty() ? "" : " - ",
                     r.message);
  if (r.step_stability == StepStability::Unstable)
    out += fmt::format("  step                UNSTABLE - {}\n", step_stability_note(r));
  out += fmt::format("  final ||e||         {:.4e}\n", s.final_error);
  out += fmt::format("  max ||e|| (tail)    {:.4e}\n", s.tail_max_error);
  out += fmt::format("  RMS ||e||           {:.4e}\n", s.rms_error);
  out += fmt::format("  peak |u|            {:.4g} deg\n", s.peak_u);
  out += fmt::format("  peak v              {:.4g} V\n", s.peak_v);
  const SimulationSummary one[] = {s};
  out += fmt::format("  physical limits     {}\n", check_limits(sc, one, {}, "runs").message);
  out += fmt::format("  guard (6) clipped   {:.4g} s\n", s.clipped_time);
  out += fmt::format("  steps               {} (rejected {}, forced {})\n", s.steps, s.rejected_steps,
                     s.forced_steps);
  return out;
}

nlohmann::json monte_carlo_case_json(const Scenario& sc, const MonteCarloResult& r, const MonteCarloCase& c) {
  const SimulationSummary& s = c.simulation.summary;
  return {{"index", c.index},
          {"seed", r.seed},
          {"theta1", to_json(c.simulation.theta.theta1)},
          {"theta2", to_json(c.simulation.theta.theta2)},
          {"theta1_ratio", to_json(c.theta1_ratio)},
          {"theta2_ratio", to_json(c.theta2_ratio)},
          {"max_relative_deviation", c.max_relative_deviation},
          {"status", c.simulation.status},
          {"step_stability", c.simulation.step_stability},
          {"final_error", number_or_null(s.final_error)},
          {"tail_max_error", number_or_null(s.tail_max_error)},
          {"rms_error", number_or_null(s.rms_error)},
          {"peak_u", number_or_null(s.peak_u)},
          {"peak_v", number_or_null(s.peak_v)},
          {"u_limit_use", limit_use_json(sc.u_limit, s.u_limit_use)},
          {"v_limit_use", limit_use_json(sc.v_limit, s.v_limit_use)},
          {"clipped_time", s.clipped_time},
          {"converged", c.converged}};
}

nlohmann::json monte_carlo_json(const Scenario& sc, const MonteCarloResult& r) {
  nlohmann::json j = monte_carlo_summary_json(sc, r);
  nlohmann::json cases = nlohmann::json::array();
  for (const MonteCarloCase& c : r.cases) cases.push_back(monte_carlo_case_json(sc, r, c));
  j["cases"] = std::move(cases);
  return j;
}

void write_monte_carlo_jsonl(const Scenario& sc, const MonteCarloResult& r, const nlohmann::json& header_extra,
                             const std::function<void(const std::string&)>& line) {
  nlohmann::json head = monte_carlo_summary_json(sc, r);
  for (const auto& [k, v] : header_extra.items()) head[k] = v;
  head["case_lines"] = r.cases.size();
  line(head.dump());
  for (const MonteCarloCase& c : r.cases) line(monte_carlo_case_json(sc, r, c).dump());
}

nlohmann::json monte_carlo_summary_json(const Scenario& sc, const MonteCarloResult& r) {
  nlohmann::json worst = nullptr;
  if (r.worst_index >= 0) worst = {{"index", r.worst_index}, {"seed", r.seed},
                                   {"tail_max_error", number_or_null(r.cases[static_cast<std::size_t>(r.worst_index - r.cases.front().index)].simulation.summary.tail_max_error)}};
  return {{"scenario", sc.name},
          {"converged", r.converged},
          {"diverged", r.diverged},
          {"unstable_step", r.unstable_step},
          {"total", r.total},
          {"seed", r.seed},
          {"threads", r.threads_used},
          {"processes", r.processes},
          {"theta1_deviation", bounds_json(r.box.theta1)},
          {"theta2_deviation", bounds_json(r.box.theta2)},
          {"criterion", {{"tail_fraction", r.criterion.tail_fraction},
                         {"converged_tolerance", r.criterion.tolerance}}},
          {"integrator", integrator_text(sc, r.simulation)},
          {"horizon", r.simulation.horizon},
          {"worst", worst},
          {"failure_probability", failure_probability_json(r)},
          {"limits", limits_json(check_limits(sc, r))},
          {"guarantee", monte_carlo_guarantee(r)}};
}

std::string monte_carlo_text(const Scenario& sc, const MonteCarloResult& r, std::string_view replay_options) {
  std::string out = fmt::format("Monte Carlo of '{}': {} cases, seed {}, {} thread(s), {}, horizon {:g} s\n",
                                sc.name, r.total, r.seed, r.threads_used, integrator_text(sc, r.simulation),
                                r.simulation.horizon);
  out += fmt::format("{:>5} {:>9} {:>11} {:>11} {:>11} {:>9} {:>9} {:>9} {:>10}\n", "case", "max dev",
                     "final|e|", "tail max|e|", "RMS |e|", "peak|u|", "peak v", "clipped", "verdict");
  // A large study lists the cases that did not converge and the worst one (at most
  // kListedCases rows); --json and the CSV hold every case.
  constexpr std::size_t kListedCases = 100;
  const bool all = r.cases.size() <= kListedCases;
  std::size_t listed = 0, unlisted = 0;
  for (const MonteCarloCase& c : r.cases) {
    if (!all && ((c.converged && c.index != r.worst_index) || listed >= kListedCases)) {
      ++unlisted;
      continue;
    }
    ++listed;
    const SimulationSummary& s = c.simulation.summary;
    const char* verdict = c.simulation.step_stability == StepStability::Unstable         ? "UNSTABLE"
                          : c.simulation.status == SimulationStatus::Diverged              ? "DIVERGED"
                          : c.simulation.status == SimulationStatus::StepBudgetExhausted ? "STOPPED"
                          : c.converged ? "converged" : "NOT conv.";
    out += fmt::format("{:>5} {:>8.1f}% {:>11.3e} {:>11.3e} {:>11.3e} {:>9.3g} {:>9.3g} {:>8.3g}s {:>10}\n",
                       c.index, 100.0 * c.max_relative_deviation, s.final_error, s.tail_max_error,
                       s.rms_error, s.peak_u, s.peak_v, s.clipped_time, verdict);
  }
  if (unlisted) out += fmt::format("({} more cases not listed: --json or --out for every case)\n", unlisted);
  out += fmt::format("converged {}/{}, diverged {}", r.converged, r.total, r.diverged);
  if (r.unstable_step > 0)
    out += fmt::format(", UNSTABLE STEP {} (RK4 step {:g} s outside the stability region of their loop's linear part: "
                       "numerical results, not counted as converged)",
                       r.unstable_step, rk4_run_step(r.simulation));
  if (r.worst_index >= 0)
    out += fmt::format("; worst case {} (replay: sjacert simulate{} --case {} --seed {}{})", r.worst_index,
                       replay_options, r.worst_index, r.seed, replay_deviation(r.box));
  out += fmt::format("\n{}\n", monte_carlo_guarantee(r));
  out += fmt::format("failure probability (sampled): {}\n", r.failure_probability().message);
  out += fmt::format("physical limits: {}\n", check_limits(sc, r).message);
  return out;
}

nlohmann::json limits_json(const LimitsCheck& c) {
  auto use = [](bool set, double v) { return set ? number_or_null(v) : nlohmann::json(nullptr); };
  auto worst = [](bool set, std::int64_t k) { return set && k >= 0 ? nlohmann::json(k) : nlohmann::json(nullptr); };
  return {{"status", c.status},
          {"runs", c.runs},
          {"exceeded", c.exceeded},
          {"u_limit_use", use(c.u_set, c.u_use)},
          {"u_limit_worst", worst(c.u_set, c.u_worst)},
          {"v_limit_use", use(c.v_set, c.v_use)},
          {"v_limit_worst", worst(c.v_set, c.v_worst)},
          {"peak_u", number_or_null(c.peak_u)},
          {"peak_v", number_or_null(c.peak_v)},
          {"guarantee", fmt::format("sampled: {} runs; the share of a limit used is max over the arrays and the run of "
                                    "|u_i|/u_limit_i or v_i/v_limit_i, at every integration step",
                                    c.runs)},
          {"message", c.message}};
}

nlohmann::json failure_demonstration_json(const FailureDemonstration& d) {
  return {{"status", d.status},
          {"message", d.message},
          {"target", d.target},
          {"confidence", d.bound.confidence},
          {"cases_needed", d.cases_needed},
          {"cases_run", d.study.total},
          {"rounds", d.rounds},
          {"failures", d.bound.failures},
          {"upper_bound", d.bound.upper_bound},
          {"guarantee", fmt::format("sampled ({} cases, seed {})", d.study.total, d.study.seed)}};
}

std::string time_series_csv(const TimeSeries& ts) {
  const Eigen::Index n = ts.x.cols(), m = ts.u.cols();
  std::string out = "t";
  auto header = [&](const char* name, Eigen::Index count) {
    for (Eigen::Index i = 0; i < count; ++i) out += fmt::format(",{}{}", name, i + 1);
  };
  header("x", n); header("xm", n); header("e", n); header("u_d", m); header("u", m);
  header("v", m); header("f", n); header("clipped", m);
  out += "\n";
  for (Eigen::Index k = 0; k < ts.samples(); ++k) {
    out += fmt::format("{:.17g}", ts.t(k));
    for (const Eigen::MatrixXd* M : {&ts.x, &ts.xm, &ts.e, &ts.u_d, &ts.u, &ts.v, &ts.f})
      for (Eigen::Index i = 0; i < M->cols(); ++i) out += fmt::format(",{:.17g}", (*M)(k, i));
    for (Eigen::Index i = 0; i < ts.clipped.cols(); ++i) out += fmt::format(",{}", int(ts.clipped(k, i)));
    out += "\n";
  }
  return out;
}

std::string monte_carlo_cases_csv_header(const MonteCarloResult& r) {
  const Eigen::Index m = r.box.theta1.minus.size();
  std::string out = "index,seed";
  for (Eigen::Index i = 0; i < m; ++i) out += fmt::format(",theta1_{}", i + 1);
  for (Eigen::Index i = 0; i < m; ++i) out += fmt::format(",theta2_{}", i + 1);
  out += ",status,final_error,tail_max_error,rms_error,peak_u,peak_v,clipped_time,converged,step_stability\n";
  return out;
}

std::string monte_carlo_case_csv_row(const MonteCarloResult& r, const MonteCarloCase& c) {
  const Eigen::Index m = r.box.theta1.minus.size();
  const SimulationSummary& s = c.simulation.summary;
  std::string out = fmt::format("{},{}", c.index, r.seed);
  for (Eigen::Index i = 0; i < m; ++i) out += fmt::format(",{:.17g}", c.simulation.theta.theta1(i));
  for (Eigen::Index i = 0; i < m; ++i) out += fmt::format(",{:.17g}", c.simulation.theta.theta2(i));
  out += fmt::format(",{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{}\n", to_string(c.simulation.status),
                     s.final_error, s.tail_max_error, s.rms_error, s.peak_u, s.peak_v, s.clipped_time,
                     c.converged ? 1 : 0, to_string(c.simulation.step_stability));
  return out;
}

std::string monte_carlo_cases_csv(const MonteCarloResult& r) {
  std::string out = monte_carlo_cases_csv_header(r);
  for (const MonteCarloCase& c : r.cases) out += monte_carlo_case_csv_row(r, c);
  return out;
}

SampledFields monte_carlo_sampled_fields() { return {true, {}, {}}; }

}  // namespace sjacert
