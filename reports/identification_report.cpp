#include "reports/identification_report.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "model/sja_actuator.hpp"
#include "reports/json_util.hpp"
#include "reports/number_format.hpp"
#include "reports/plot.hpp"

namespace sjacert {

namespace {

nlohmann::json interval_json(const ConfidenceInterval& i) {
  if (!std::isfinite(i.lower) || !std::isfinite(i.upper)) return nullptr;
  return nlohmann::json::array({i.lower, i.upper});
}

nlohmann::json solver_json(const LeastSquaresSummary& s) {
  return {{"termination", s.termination},
          {"iterations", s.iterations},
          {"initial_cost", number_or_null(s.initial_cost)},
          {"final_cost", number_or_null(s.final_cost)},
          {"message", s.message}};
}

nlohmann::json parameter_json(const ParameterEstimate& p) {
  return {{"value", number_or_null(p.value)},
          {"std", number_or_null(p.std_error)},
          {"model_error", number_or_null(p.model_error)},
          {"interval", interval_json(p.interval)},
          {"status", p.status}};
}

nlohmann::json runs_json(const RunsTest& t) {
  return {{"runs", t.runs}, {"positive", t.positive}, {"negative", t.negative},
          {"expected", number_or_null(t.expected)}, {"p_value", number_or_null(t.p_value)}};
}

/// The parameters without an interval, with why ("theta1[3] (not_identifiable)").
std::vector<std::string> unidentified(const IdentificationResult& r) {
  std::vector<std::string> out;
  auto add = [&](const ParameterEstimate& p, const std::string& name) {
    if (p.status == ParameterStatus::NotIdentifiable || p.status == ParameterStatus::AtBound)
      out.push_back(fmt::format("{} ({})", name, to_string(p.status)));
  };
  for (const ArrayEstimate& a : r.arrays) {
    add(a.theta1, fmt::format("theta1[{}]", a.index));
    add(a.theta2, fmt::format("theta2[{}]", a.index));
  }
  if (r.gust_scale) add(*r.gust_scale, "gust_scale");
  return out;
}

bool is_bench(const IdentificationResult& r) { return r.method != IdentificationMethod::FlightPredictionError; }

std::string estimate_text(const ParameterEstimate& p) {
  switch (p.status) {
    case ParameterStatus::Estimated:
      if (!std::isfinite(p.interval.lower) || !std::isfinite(p.interval.upper))
        return fmt::format("{} ± {} (no valid interval)", format_number(p.value, 5), format_number(p.std_error, 2));
      if (p.model_error > 0.0)
        return fmt::format("{} ± {}, model {} [{}, {}]", format_number(p.value, 5), format_number(p.std_error, 2), format_number(p.model_error, 2),
                           format_number(p.interval.lower, 5), format_number(p.interval.upper, 5));
      return fmt::format("{} ± {} [{}, {}]", format_number(p.value, 5), format_number(p.std_error, 2), format_number(p.interval.lower, 5),
                         format_number(p.interval.upper, 5));
    case ParameterStatus::Held: return fmt::format("{} (held)", format_number(p.value, 5));
    case ParameterStatus::AtBound: return fmt::format("{} (at bound 0, no interval)", format_number(p.value, 5));
    case ParameterStatus::NotIdentifiable: return fmt::format("not identifiable ({})", format_number(p.value, 5));
  }
  return "?";
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string toml_array(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += fmt::format("{}{:.17g}", i ? ", " : "", v(i));
  return out + "]";
}

/// The curve u(v) = θ2 − θ1/v on [v_lo, v_hi].
PlotSeries curve(double th1, double th2, double v_lo, double v_hi, std::string label, int color, bool dashed) {
  PlotSeries s;
  constexpr int kPoints = 300;
  for (int k = 0; k < kPoints; ++k) {
    const double v = v_lo + (v_hi - v_lo) * k / (kPoints - 1);
    s.x.push_back(v);
    s.y.push_back(sja_deflection(th1, th2, v));
  }
  s.label = std::move(label);
  s.color = color;
  s.dashed = dashed;
  return s;
}

/// The fitted curve and the curves at the interval ends of θ1 (θ2 at its estimate) and of θ2.
void add_curves(PlotSpec& spec, const ArrayEstimate& a, double level, double v_lo, double v_hi) {
  spec.series.push_back(curve(a.theta1.value, a.theta2.value, v_lo, v_hi, "fit", 1, false));
  const double pct = 100.0 * level;
  if (a.theta1.status == ParameterStatus::Estimated) {
    spec.series.push_back(curve(a.theta1.interval.lower, a.theta2.value, v_lo, v_hi,
                                fmt::format("theta1 {:g} % ends", pct), 3, true));
    spec.series.push_back(curve(a.theta1.interval.upper, a.theta2.value, v_lo, v_hi, "", 3, true));
  }
  if (a.theta2.status == ParameterStatus::Estimated) {
    spec.series.push_back(curve(a.theta1.value, a.theta2.interval.lower, v_lo, v_hi,
                                fmt::format("theta2 {:g} % ends", pct), 9, true));
    spec.series.push_back(curve(a.theta1.value, a.theta2.interval.upper, v_lo, v_hi, "", 9, true));
  }
}

}  // namespace

IdentificationGuarantee identification_guarantee(const IdentificationResult& r) {
  IdentificationGuarantee g;
  const double pct = 100.0 * r.level;
  const std::string loss = r.loss == RobustLoss::None ? "no robust loss"
                                                      : fmt::format("{} loss", to_string(r.loss));
  switch (r.method) {
    case IdentificationMethod::Bench:
      g.estimates = fmt::format(
          "estimated: weighted least squares of model (2) per array ({}), Levenberg-Marquardt (Ceres) with "
          "theta >= 0; a local minimum{}",
          loss, r.loss == RobustLoss::None ? ", which is the global one (the model is linear in theta)" : "");
      g.intervals =
          r.loss == RobustLoss::None
              ? fmt::format("{:g} % confidence intervals, Student t with samples - 2 degrees of freedom per array; "
                            "exact when the errors of u are independent Gaussian with variance proportional to "
                            "1/weight and v is exact",
                            pct)
              : fmt::format("{:g} % confidence intervals, Student t with samples - 2 degrees of freedom and Huber's "
                            "M-estimator variance; asymptotic, for independent errors of u symmetric about 0 and v "
                            "exact",
                            pct);
      break;
    case IdentificationMethod::BenchErrorsInVariables:
      g.estimates = fmt::format(
          "estimated: errors-in-variables least squares of model (2) per array ({}, variance ratio "
          "sigma_v^2/sigma_u^2 = {:g}, one true voltage per sample), Levenberg-Marquardt (Ceres); a local minimum",
          loss, r.variance_ratio);
      g.intervals = fmt::format(
          "{:g} % confidence intervals, Student t with samples - 2 degrees of freedom; asymptotic, for independent "
          "Gaussian errors of u and v with the stated variance ratio",
          pct);
      break;
    case IdentificationMethod::FlightPredictionError:
      g.estimates = fmt::format(
          "estimated: one-step prediction error of the exact discrete plant (1), (2), (4) with 1/v linear between "
          "samples (record interval up to {} s), least squares (Ceres); the problem is linear, so the minimum is the "
          "global one",
          format_number(r.record_interval, 3));
      g.intervals = fmt::format(
          "half-width max(t se, model-error allowance): se the Newey-West standard error ({} lags), t the {:g} % "
          "Student quantile with {} degrees of freedom, and the allowance sqrt((J^T J)^-1) times the residual norm, "
          "which bounds the error of the estimate for any error of the data (model error of the log, noise) of "
          "which the fit absorbs no more than it leaves in the residuals; deterministic under that condition, for "
          "A, B, the gust and v at the samples exact",
          r.hac_bandwidth, pct, r.dof);
      break;
  }
  return g;
}

std::string null_direction_text(const NullDirection& d) {
  struct Term {
    double c;
    std::string name;
  };
  std::vector<Term> terms;
  for (Eigen::Index j = 0; j < d.theta1.size(); ++j) terms.push_back({d.theta1(j), fmt::format("theta1[{}]", j + 1)});
  for (Eigen::Index j = 0; j < d.theta2.size(); ++j) terms.push_back({d.theta2(j), fmt::format("theta2[{}]", j + 1)});
  terms.push_back({d.gust_scale, "gust_scale"});
  std::stable_sort(terms.begin(), terms.end(), [](const Term& a, const Term& b) { return std::fabs(a.c) > std::fabs(b.c); });
  // The sign of a direction is arbitrary: make the largest component positive.
  const double sign = !terms.empty() && terms.front().c < 0.0 ? -1.0 : 1.0;
  std::string out;
  for (const Term& t : terms) {
    if (std::fabs(t.c) < 0.01) continue;
    out += fmt::format("{}{:+.3f} {}", out.empty() ? "" : " ", sign * t.c, t.name);
  }
  return out;
}

nlohmann::json identification_json(const IdentificationResult& r) {
  nlohmann::json arrays = nlohmann::json::array();
  for (const ArrayEstimate& a : r.arrays) {
    nlohmann::json j = {{"index", a.index},
                        {"theta1", number_or_null(a.theta1.value)},
                        {"theta2", number_or_null(a.theta2.value)},
                        {"theta1_std", number_or_null(a.theta1.std_error)},
                        {"theta2_std", number_or_null(a.theta2.std_error)},
                        {"correlation", number_or_null(a.correlation)},
                        {"theta1_interval", interval_json(a.theta1.interval)},
                        {"theta2_interval", interval_json(a.theta2.interval)},
                        {"theta1_status", a.theta1.status},
                        {"theta2_status", a.theta2.status},
                        {"theta1_model_error", number_or_null(a.theta1.model_error)},
                        {"theta2_model_error", number_or_null(a.theta2.model_error)},
                        {"outliers", a.outlier_lines},
                        {"outlier_samples", a.outlier_samples}};
    if (is_bench(r)) {
      j["samples"] = a.samples;
      j["dof"] = a.dof;
      j["t_quantile"] = number_or_null(a.t_quantile);
      j["sigma"] = number_or_null(a.sigma);
      j["rms_residual"] = number_or_null(a.rms_residual);
      j["loss_scale"] = number_or_null(a.loss_scale);
      j["residual_runs"] = runs_json(a.residual_runs);
      j["solver"] = solver_json(a.solver);
    }
    arrays.push_back(std::move(j));
  }
  nlohmann::json nulls = nlohmann::json::array();
  for (const NullDirection& d : r.null_space)
    nulls.push_back({{"theta1", to_json(d.theta1)},
                     {"theta2", to_json(d.theta2)},
                     {"gust_scale", d.gust_scale},
                     {"description", null_direction_text(d)}});
  const IdentificationGuarantee g = identification_guarantee(r);
  nlohmann::json out = {{"method", r.method},
                        {"status", r.status},
                        {"message", r.message},
                        {"source", r.source},
                        {"level", r.level},
                        {"loss", r.loss},
                        {"arrays", std::move(arrays)},
                        {"rms_residual", number_or_null(r.rms_residual)},
                        {"residuals", r.residuals},
                        {"free_parameters", r.free_parameters},
                        {"rank", r.rank},
                        {"null_space", std::move(nulls)},
                        {"covariance", r.covariance},
                        {"solver", solver_json(r.solver)},
                        {"identifiable", r.identifiable()},
                        {"guarantee", {{"estimates", g.estimates}, {"intervals", g.intervals}}}};
  if (r.method == IdentificationMethod::BenchErrorsInVariables) out["variance_ratio"] = r.variance_ratio;
  if (!is_bench(r)) {
    out["flight"] = {{"dof", r.dof},
                     {"residual_lag1_correlation", number_or_null(r.residual_lag1_correlation)},
                     {"whiteness_z", number_or_null(r.whiteness.z)},
                     {"whiteness_p_value", number_or_null(r.whiteness.p_value)},
                     {"residual_norm", number_or_null(r.residual_norm)},
                     {"hac_bandwidth", r.hac_bandwidth},
                     {"sigma", number_or_null(r.sigma)},
                     {"t_quantile", number_or_null(r.t_quantile)},
                     {"record_interval", number_or_null(r.record_interval)},
                     {"quadrature_step", number_or_null(r.quadrature_step)},
                     {"quadrature_steps", r.quadrature_steps}};
    if (r.gust_scale) out["gust_scale"] = parameter_json(*r.gust_scale);
  }
  return out;
}

std::string identification_text(const IdentificationResult& r) {
  std::string out;
  out += fmt::format("identify: {} ({}, {})\n", r.source, to_string(r.method),
                     r.loss == RobustLoss::None ? "no robust loss" : fmt::format("{} loss", to_string(r.loss)));
  out += fmt::format("status: {} - {}\n\n", to_string(r.status), r.message);
  const double pct = 100.0 * r.level;
  out += fmt::format("{:>5}  {:<44}  {:<44}  {:>6}", "array", fmt::format("theta1 ± std [{:g} % interval]", pct),
                     fmt::format("theta2 ± std [{:g} % interval] (deg)", pct), "corr");
  if (is_bench(r)) out += fmt::format("  {:>7}  {:>9}  {:>9}  {}", "samples", "rms [deg]", "loss a", "outliers (lines)");
  out += "\n";
  for (const ArrayEstimate& a : r.arrays) {
    out += fmt::format("{:>5}  {:<44}  {:<44}  {:>6}", a.index, estimate_text(a.theta1), estimate_text(a.theta2),
                       format_number(a.correlation, 3));
    if (is_bench(r)) {
      std::string lines;
      for (int l : a.outlier_lines) lines += (lines.empty() ? "" : ",") + std::to_string(l);
      out += fmt::format("  {:>7}  {:>9}  {:>9}  {}", a.samples, format_number(a.rms_residual, 3), format_number(a.loss_scale, 3),
                         lines.empty() ? "-" : lines);
    }
    out += "\n";
  }
  if (r.gust_scale && r.gust_scale->status != ParameterStatus::Held)
    out += fmt::format("gust scale: {}\n", estimate_text(*r.gust_scale));
  out += fmt::format("\nrms residual: {} over {} residuals", format_number(r.rms_residual, 4), r.residuals);
  if (!is_bench(r))
    out += fmt::format(" (state units); sigma {} with {} degrees of freedom; gust integral in {} steps",
                       format_number(r.sigma, 4), r.dof, r.quadrature_steps);
  out += "\n";
  if (!is_bench(r)) {
    out += fmt::format("residuals: lag-1 autocorrelation {} (whiteness z = {}, p = {}); norm {}, the scale of the "
                       "model-error allowance\n",
                       format_number(r.whiteness.correlation, 3), format_number(r.whiteness.z, 3), format_number(r.whiteness.p_value, 2),
                       format_number(r.residual_norm, 4));
  } else {
    for (const ArrayEstimate& a : r.arrays)
      if (a.residual_runs.p_value < 0.05)
        out += fmt::format("array {}: {} runs of residual signs in the order of v, {} expected (p = {})\n", a.index,
                           a.residual_runs.runs, format_number(a.residual_runs.expected, 3), format_number(a.residual_runs.p_value, 2));
  }
  out += fmt::format("identifiability: Jacobian rank {} of {} free parameters", r.rank, r.free_parameters);
  const std::vector<std::string> missing = unidentified(r);
  if (missing.empty() && r.null_space.empty()) {
    out += r.rank == r.free_parameters
               ? ", every estimated parameter identifiable\n"
               : ", every estimated parameter identifiable (the missing rank is in the nuisance parameters)\n";
  } else {
    if (!missing.empty()) {
      out += "; without an interval:";
      for (std::size_t i = 0; i < missing.size(); ++i) out += (i ? ", " : " ") + missing[i];
    }
    if (!r.null_space.empty()) {
      out += fmt::format("; not determined by the data along {} direction{} (relative units dtheta/theta):\n",
                         r.null_space.size(), r.null_space.size() == 1 ? "" : "s");
      for (const NullDirection& d : r.null_space) out += "  " + null_direction_text(d) + "\n";
    } else {
      out += "\n";
    }
  }
  out += "covariance: " + r.covariance + "\n";
  out += fmt::format("solver: {}, {} iterations, final cost {} ({})\n", to_string(r.solver.termination),
                     r.solver.iterations, format_number(r.solver.final_cost, 4), r.solver.message);
  const IdentificationGuarantee g = identification_guarantee(r);
  out += "\nguarantee: " + g.estimates + ".\n";
  out += "intervals: " + g.intervals + ".\n";
  return out;
}

std::string identified_box_toml(const IdentifiedBox& box) {
  std::string out;
  out += "# SJA parameter box identified by sjacert; layer it over a scenario, e.g.\n";
  out += "#   sjacert certify --config scenario.toml --config box.toml\n";
  out += "# theta*/theta_hat lies in [1 - minus, 1 + plus] per array.\n";
  out += "# " + box.message + "\n\n";
  out += "[sja]\n";
  out += "theta1_hat = " + toml_array(box.theta_hat.theta1) + "\n";
  out += "theta2_hat = " + toml_array(box.theta_hat.theta2) + "\n\n";
  out += "[uncertainty]\n";
  out += "source = " + toml_string(box.uncertainty.source) + "\n";
  out += "theta1_deviation_minus = " + toml_array(box.uncertainty.theta1.minus) + "\n";
  out += "theta1_deviation_plus = " + toml_array(box.uncertainty.theta1.plus) + "\n";
  out += "theta2_deviation_minus = " + toml_array(box.uncertainty.theta2.minus) + "\n";
  out += "theta2_deviation_plus = " + toml_array(box.uncertainty.theta2.plus) + "\n";
  return out;
}

Figures bench_identification_figures(const IdentificationResult& r, const BenchData& data) {
  Figures out;
  for (const ArrayEstimate& a : r.arrays) {
    const auto& samples = data.arrays[static_cast<std::size_t>(a.index - 1)];
    PlotSpec spec;
    spec.title = fmt::format("Array {}: bench data, fit theta1 = {}, theta2 = {} ({:g} % intervals)", a.index,
                             format_number(a.theta1.value, 4), format_number(a.theta2.value, 4), 100.0 * r.level);
    spec.x_label = "v [V^2]";
    spec.y_label = "u [deg]";
    spec.legend_bottom = true;
    double v_lo = samples.front().v, v_hi = samples.front().v;
    PlotSeries kept, outliers;
    kept.points = outliers.points = true;
    kept.color = 2;
    outliers.color = 4;
    kept.label = "bench samples";
    outliers.label = "outliers";
    for (std::size_t i = 0; i < samples.size(); ++i) {
      v_lo = std::min(v_lo, samples[i].v);
      v_hi = std::max(v_hi, samples[i].v);
      const bool down = std::find(a.outlier_samples.begin(), a.outlier_samples.end(), static_cast<int>(i)) !=
                        a.outlier_samples.end();
      PlotSeries& s = down ? outliers : kept;
      s.x.push_back(samples[i].v);
      s.y.push_back(samples[i].u);
    }
    add_curves(spec, a, r.level, v_lo, v_hi);
    spec.series.push_back(std::move(kept));
    if (!outliers.x.empty()) spec.series.push_back(std::move(outliers));
    out.emplace_back(fmt::format("identify_array{}.svg", a.index), render_svg(spec));
  }
  return out;
}

Figures flight_identification_figures(const IdentificationResult& r, const Scenario& sc) {
  Figures out;
  const std::vector<double> t(r.t.data(), r.t.data() + r.t.size());
  for (Eigen::Index i = 0; i < r.x_measured.cols(); ++i) {
    PlotSpec spec;
    spec.title = fmt::format("State x{}: flight log and one-step prediction of the fit", i + 1);
    spec.x_label = "t [s]";
    spec.y_label = fmt::format("x{} [{}]", i + 1, sc.state_units);
    PlotSeries measured, model;
    measured.x = model.x = t;
    for (Eigen::Index k = 0; k < r.t.size(); ++k) {
      measured.y.push_back(r.x_measured(k, i));
      model.y.push_back(r.x_model(k, i));
    }
    measured.label = "recorded";
    measured.color = 2;
    model.label = "one-step prediction";
    model.color = 1;
    model.dashed = true;
    spec.series.push_back(std::move(measured));
    spec.series.push_back(std::move(model));
    out.emplace_back(fmt::format("identify_state_x{}.svg", i + 1), render_svg(spec));
  }
  for (const ArrayEstimate& a : r.arrays) {
    if (!(std::isfinite(a.theta1.value) && std::isfinite(a.theta2.value))) continue;
    PlotSpec spec;
    spec.title = fmt::format("Array {} from the flight log: theta1 = {}, theta2 = {} ({:g} % intervals)", a.index,
                             format_number(a.theta1.value, 4), format_number(a.theta2.value, 4), 100.0 * r.level);
    spec.x_label = "v [V^2]";
    spec.y_label = "u [deg]";
    spec.legend_bottom = true;
    // The range of the SJA curve figure (Fig. 2) for the scenario's estimates.
    const int c = a.index - 1;
    const double v_lo = sc.theta_hat.theta1(c) / (2.0 * sc.theta_hat.theta2(c));
    const double v_hi = sc.theta_hat.theta1(c) / sc.controller.epsilon_sat;
    add_curves(spec, a, r.level, v_lo, v_hi);
    out.emplace_back(fmt::format("identify_array{}.svg", a.index), render_svg(spec));
  }
  return out;
}

}  // namespace sjacert
