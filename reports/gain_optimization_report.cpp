#include "reports/gain_optimization_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include <fmt/format.h>

#include "model/enum_names.hpp"
#include "model/validation.hpp"
#include "reports/json_util.hpp"
#include "reports/number_format.hpp"
#include "reports/plot.hpp"

namespace sjacert {

namespace {

std::string algorithm_name(const GainOptimizationOptions& o) {
  return fmt::format("{}+{}", to_string(o.global), to_string(o.local));
}

/// A TOML float literal with the shortest decimal that reads back exactly.
/// "[0.1, 0.15, 2.3]" with 4 significant digits, for tables.
std::string short_vector(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += fmt::format("{}{:.4g}", i ? ", " : "", v(i));
  return out + "]";
}

std::string box_text(const DeviationBox& b) {
  const double d1 = b.theta1.max_deviation(), d2 = b.theta2.max_deviation();
  const bool sym = b.theta1.is_symmetric() && b.theta2.is_symmetric();
  if (sym && d1 == d2) return fmt::format("+/-{:.4g} %", 100.0 * d1);
  return fmt::format("theta1 up to {:.4g} %, theta2 up to {:.4g} %", 100.0 * d1, 100.0 * d2);
}

std::string set_guarantee(const CaseSetCost& c, const DeviationBox& box) {
  return fmt::format("sampled ({} cases, seed {}, theta within {})", c.total, c.seed, box_text(box));
}

nlohmann::json tuning_json(const Tuning& t, bool with_allocation) {
  nlohmann::json j = {{"ks", to_json(t.gains.k_s)},
                      {"beta", to_json(t.gains.beta)},
                      {"gamma", t.gains.gamma},
                      {"epsilon_sat", t.epsilon_sat}};
  if (with_allocation) {
    j["allocation"] = to_json(t.K);
    j["Z"] = to_json(t.Z);
  }
  return j;
}

nlohmann::json cost_json(const Scenario& sc, const CaseSetCost& c, const DeviationBox& box) {
  auto use = [](const Eigen::VectorXd& limit, double v) { return limit.size() ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"cost", number_or_null(c.cost)},
          {"tracking", number_or_null(c.tracking)},
          {"effort", number_or_null(c.effort)},
          {"voltage", number_or_null(c.voltage)},
          {"clipped", number_or_null(c.clipped)},
          {"tracking_integral_quantile", number_or_null(c.tracking_integral)},
          {"worst_tracking_integral", number_or_null(c.worst_tracking_integral)},
          {"peak_u", number_or_null(c.peak_u)},
          {"peak_v", number_or_null(c.peak_v)},
          {"clipped_time", c.clipped_time},
          {"u_limit_use", use(sc.u_limit, c.u_limit_use)},
          {"v_limit_use", use(sc.v_limit, c.v_limit_use)},
          {"limits_exceeded", c.limits_exceeded},
          {"worst_tail_error", number_or_null(c.worst_tail_error)},
          {"worst_index", c.worst_index},
          {"converged", c.converged},
          {"failed", c.failed},
          {"unstable_step", c.unstable_step},
          {"total", c.total},
          {"seed", c.seed},
          {"quantile", c.quantile},
          {"guarantee", set_guarantee(c, box)}};
}

nlohmann::json bounds_json(const RelativeBounds& b) {
  if (b.is_symmetric()) return to_json(b.minus);
  return {{"minus", to_json(b.minus)}, {"plus", to_json(b.plus)}};
}

nlohmann::json certificate_json(const CertificateSummary& c) {
  nlohmann::json j = {{"points", c.points},
                      {"decomposition", c.decomposition},
                      {"dominance", c.dominance},
                      {"beta_with_gust", c.beta_with_gust},
                      {"beta_without_gust", c.beta_without_gust},
                      {"ks_paper", c.ks_paper},
                      {"ks_W", c.ks_W},
                      {"beta_required_with_gust", number_or_null(c.beta_required_with_gust)},
                      {"beta_required_without_gust", number_or_null(c.beta_required_without_gust)},
                      {"ks_margin", number_or_null(c.ks_margin)},
                      {"W_min_eig", number_or_null(c.W_min_eig)},
                      {"guarantee", c.guarantee},
                      {"p_star", nullptr}};
  if (c.p_star) {
    j["p_star"] = *c.p_star;
    j["p_star_guarantee"] = c.p_star_guarantee;
  }
  return j;
}

std::string holds(int count, int points) {
  if (points == 1) return count == 1 ? "yes" : "no";
  return fmt::format("{}/{}", count, points);
}

/// "k_s[1] [0.02, 200], ..., gamma [0.003, 30] (start/100 .. start*100 ...)": each entry's range,
/// then where the ranges come from.
std::string bounds_text(const std::vector<VariableRange>& ranges) {
  std::vector<std::string> items, sources;
  for (const VariableRange& v : ranges) {
    items.push_back(v.fixed() ? fmt::format("{} = {:.4g} (fixed)", v.name, v.min)
                              : fmt::format("{} [{:.4g}, {:.4g}]", v.name, v.min, v.max));
    if (std::find(sources.begin(), sources.end(), v.source) == sources.end()) sources.push_back(v.source);
  }
  return fmt::format("{} (from {})", fmt::join(items, ", "), fmt::join(sources, "; "));
}

std::vector<double> finite_positive(std::vector<double> v) {
  for (double& x : v)
    if (!(std::isfinite(x) && x > 0.0)) x = std::numeric_limits<double>::quiet_NaN();
  return v;
}

}  // namespace

std::string optimization_guarantee(const GainOptimizationResult& r) {
  const GainOptimizationOptions& o = r.options;
  std::string stages;
  if (o.global != GlobalAlgorithm::None) stages = fmt::format("global {}", to_string(o.global));
  if (o.local != LocalAlgorithm::None) stages += fmt::format("{}local {}", stages.empty() ? "" : " + ", to_string(o.local));
  return fmt::format("optimized ({}, {} evaluations of {} training cases, seed {}; a local optimum of the sampled "
                     "cost, no claim of global optimality)",
                     stages, r.evaluations, r.training_start.total, o.seed);
}

std::string gain_optimization_text(const Scenario& sc, const GainOptimizationResult& r) {
  const GainOptimizationOptions& o = r.options;
  const OptimizeSettings& p = o.problem;
  std::string out;
  // A lost certificate condition is the first thing a reader must see.
  if (!r.certificate_lost.empty()) {
    std::vector<std::string> lost;
    for (CertificateCondition c : r.certificate_lost) lost.emplace_back(certificate_condition_label(c));
    out += fmt::format("CERTIFICATE LOST: the best gains fail {}, which the start gains satisfy; they are not a "
                       "certified tuning (verdict {})\n",
                       fmt::join(lost, ", "), to_string(r.status));
  }
  out += fmt::format("Gain optimization of '{}': {}, {} evaluations (budget {}), seed {}\n", sc.name,
                     algorithm_name(o), r.evaluations, o.budget, o.seed);
  out += fmt::format("  variables   {} ({} scale)\n", fmt::join(r.variable_names, ", "), to_string(p.scale));
  out += fmt::format("  bounds      {}\n", bounds_text(r.ranges));
  if (!r.start_outside_bounds.empty())
    out += fmt::format("  note        the start lies outside the bounds in {}: it stays a candidate (not moved); the "
                       "search explores the box from its projection\n",
                       fmt::join(r.start_outside_bounds, ", "));
  if (!r.best_at_bounds.empty())
    out += fmt::format("  note        the best tuning lies on the bounds in {}: the optimum may lie outside the box\n",
                       fmt::join(r.best_at_bounds, ", "));
  out += fmt::format("  cost        {:g}-quantile over the cases of {:g}*int||e||^2dt/{:.4g} + {:g}*peak|u|/{:.4g} deg + "
                     "{:g}*peak v/{:.4g} + {:g}*clipped fraction (scales: the start on the training set)\n",
                     p.quantile, p.weight_tracking, r.scales.tracking, p.weight_peak_u, r.scales.peak_u,
                     p.weight_peak_v, r.scales.peak_v, p.weight_clipped);
  out += fmt::format("  training    {}\n", set_guarantee(r.training_start, r.train_box));
  out += fmt::format("  validation  {}\n\n", set_guarantee(r.validation_start, r.validate_box));

  out += fmt::format("  {:<12} {:<34} {}\n", "", "start", "best (optimized)");
  out += fmt::format("  {:<12} {:<34} {}\n", "k_s", short_vector(r.start.gains.k_s), short_vector(r.best.gains.k_s));
  out += fmt::format("  {:<12} {:<34} {}\n", "beta", short_vector(r.start.gains.beta), short_vector(r.best.gains.beta));
  out += fmt::format("  {:<12} {:<34.4g} {:.4g}\n", "gamma", r.start.gains.gamma, r.best.gains.gamma);
  if (p.vary_epsilon_sat)
    out += fmt::format("  {:<12} {:<34.4g} {:.4g}\n", "epsilon_sat", r.start.epsilon_sat, r.best.epsilon_sat);
  if (p.vary_allocation)
    out += fmt::format("  {:<12} {:<34} {}\n", "max|Z|", "0", fmt::format("{:.4g}", r.best.Z.cwiseAbs().maxCoeff()));

  const CaseSetCost* cols[4] = {&r.training_start, &r.training_best, &r.validation_start, &r.validation_best};
  out += fmt::format("\n  {:<28} {:>21}   {:>21}\n", "", "training", "validation");
  out += fmt::format("  {:<28} {:>10} {:>10}   {:>10} {:>10}\n", "", "start", "best", "start", "best");
  auto row = [&](const std::string& name, auto text) {
    out += fmt::format("  {:<28} {:>10} {:>10}   {:>10} {:>10}\n", name, text(*cols[0]), text(*cols[1]), text(*cols[2]),
                       text(*cols[3]));
  };
  auto g4 = [](double v) { return fmt::format("{:.4g}", v); };
  row("cost", [&](const CaseSetCost& c) { return g4(c.cost); });
  row(fmt::format("  tracking (x{:g})", p.weight_tracking), [&](const CaseSetCost& c) { return g4(c.tracking); });
  row(fmt::format("  effort peak|u| (x{:g})", p.weight_peak_u), [&](const CaseSetCost& c) { return g4(c.effort); });
  row(fmt::format("  voltage peak v (x{:g})", p.weight_peak_v), [&](const CaseSetCost& c) { return g4(c.voltage); });
  row(fmt::format("  clipped (x{:g})", p.weight_clipped), [&](const CaseSetCost& c) { return g4(c.clipped); });
  row(fmt::format("int||e||^2 dt, q{:g}", p.quantile), [&](const CaseSetCost& c) { return g4(c.tracking_integral); });
  row("int||e||^2 dt, worst", [&](const CaseSetCost& c) { return g4(c.worst_tracking_integral); });
  row("converged", [](const CaseSetCost& c) { return fmt::format("{}/{}", c.converged, c.total); });
  row("diverged or stopped", [](const CaseSetCost& c) { return fmt::format("{}", c.failed - c.unstable_step); });
  if (std::any_of(std::begin(cols), std::end(cols), [](const CaseSetCost* c) { return c->unstable_step > 0; }))
    row("UNSTABLE RK4 step (failed)", [](const CaseSetCost& c) { return fmt::format("{}", c.unstable_step); });
  row("peak |u|, worst [deg]", [&](const CaseSetCost& c) { return g4(c.peak_u); });
  row("peak v, worst", [&](const CaseSetCost& c) { return g4(c.peak_v); });
  row("clipped time, worst [s]", [&](const CaseSetCost& c) { return g4(c.clipped_time); });
  if (sc.u_limit.size()) row("|u|/u_limit, worst", [&](const CaseSetCost& c) { return g4(c.u_limit_use); });
  if (sc.v_limit.size()) row("v/v_limit, worst", [&](const CaseSetCost& c) { return g4(c.v_limit_use); });
  if (sc.u_limit.size() || sc.v_limit.size())
    row("cases over a limit", [](const CaseSetCost& c) { return fmt::format("{}/{}", c.limits_exceeded, c.total); });
  row("tail max||e||, worst", [](const CaseSetCost& c) { return fmt::format("{:.3e}", c.worst_tail_error); });

  if (!r.constraints.empty()) {
    out += fmt::format("\n  constraints c <= 0     start        best{}\n",
                       p.keep_certificate ? "   (kept: a certificate condition of the start, optimize.keep_certificate)"
                                          : "");
    for (const ConstraintValue& c : r.constraints)
      out += fmt::format("    {:>+10.3g} {:<2} {:>+10.3g} {:<2}   {} [{}]\n", c.start, c.start <= 0.0 ? "ok" : "NO",
                         c.best, c.best <= 0.0 ? "ok" : "NO", c.description, c.guarantee);
  }

  const CertificateSummary& a = r.certificate_start;
  const CertificateSummary& b = r.certificate_best;
  out += fmt::format("\n  certificate conditions ({})\n", a.guarantee);
  out += fmt::format("    {:<30} {:>7} {:>7}\n", "", "start", "best");
  auto lost = [&](CertificateCondition c) {
    return std::find(r.certificate_lost.begin(), r.certificate_lost.end(), c) != r.certificate_lost.end();
  };
  auto cert = [&](CertificateCondition c, const std::string& name, int ca, int cb, const std::string& detail) {
    out += fmt::format("    {:<30} {:>7} {:>7} {:<4}  {}\n", name, holds(ca, a.points), holds(cb, b.points),
                       lost(c) ? "LOST" : "", detail);
  };
  cert(CertificateCondition::Decomposition, "S*T decomposition (Lemma 1)", a.decomposition, b.decomposition, "");
  cert(CertificateCondition::Dominance, "dominance epsilon > 0 (21)", a.dominance, b.dominance, "");
  cert(CertificateCondition::BetaWithGust, "beta bound (33), gust on", a.beta_with_gust, b.beta_with_gust,
       fmt::format("needs every beta_ii > {} / {}", g4(a.beta_required_with_gust), g4(b.beta_required_with_gust)));
  cert(CertificateCondition::BetaWithoutGust, "beta bound (33), gust off", a.beta_without_gust, b.beta_without_gust,
       fmt::format("needs every beta_ii > {} / {}", g4(a.beta_required_without_gust),
                   g4(b.beta_required_without_gust)));
  cert(CertificateCondition::KsPaper, "k_s condition (46)", a.ks_paper, b.ks_paper,
       fmt::format("margin lambda0 - rho2^2/(4 lambda_min(k_s)) = {} / {}", g4(a.ks_margin), g4(b.ks_margin)));
  cert(CertificateCondition::KsW, "k_s condition W > 0", a.ks_W, b.ks_W,
       fmt::format("lambda_min(W) = {} / {}", g4(a.W_min_eig), g4(b.W_min_eig)));
  if (a.p_star && b.p_star)
    out += fmt::format("    {:<30} {:>7.4f} {:>7.4f} {:<4}  {}\n", "p* (minors and dominance)", *a.p_star, *b.p_star,
                       lost(CertificateCondition::PStar) ? "LOST" : "", a.p_star_guarantee);

  out += fmt::format("\n  search      {} ({}; constraints: global {}, local {})\n", r.search.message,
                     to_string(r.search.status), r.search.global_constraint_handling,
                     r.search.local_constraint_handling);
  out += fmt::format("  gains       {}\n", optimization_guarantee(r));
  out += fmt::format("  validation  {}\n", r.generalization_message);
  out += fmt::format("verdict: {}\n", r.message);
  return out;
}

nlohmann::json gain_optimization_json(const Scenario& sc, const GainOptimizationResult& r) {
  const GainOptimizationOptions& o = r.options;
  const OptimizeSettings& p = o.problem;
  nlohmann::json best = tuning_json(r.best, p.vary_allocation);
  best["guarantee"] = optimization_guarantee(r);
  nlohmann::json constraints = nlohmann::json::array();
  for (const ConstraintValue& c : r.constraints)
    constraints.push_back({{"name", c.kind},
                           {"origin", c.origin},
                           {"description", c.description},
                           {"guarantee", c.guarantee},
                           {"start", number_or_null(c.start)},
                           {"best", number_or_null(c.best)},
                           {"holds_start", c.start <= 0.0},
                           {"holds_best", c.best <= 0.0}});
  nlohmann::json history = nlohmann::json::array();
  for (const SearchRecord& h : r.history)
    history.push_back({{"evaluation", h.evaluation},
                       {"cost", number_or_null(h.cost)},
                       {"violation", number_or_null(h.violation)},
                       {"best_cost", number_or_null(h.best_cost)},
                       {"best_violation", number_or_null(h.best_violation)}});
  auto bounds = [](const std::optional<GainBounds>& b) {
    return b ? nlohmann::json::array({b->min, b->max}) : nlohmann::json(nullptr);
  };
  nlohmann::json ranges = nlohmann::json::array();
  for (const VariableRange& v : r.ranges)
    ranges.push_back({{"name", v.name}, {"start", v.start}, {"min", v.min}, {"max", v.max}, {"source", v.source}});
  nlohmann::json variables = {{"names", r.variable_names},
                              {"scale", p.scale},
                              {"bound_factor", p.bound_factor},
                              {"k_s_bounds", bounds(p.k_s)},
                              {"beta_bounds", bounds(p.beta)},
                              {"gamma_bounds", bounds(p.gamma)},
                              {"ranges", ranges},
                              {"start_outside_bounds", r.start_outside_bounds},
                              {"best_at_bounds", r.best_at_bounds}};
  if (p.vary_epsilon_sat) variables["epsilon_sat_bounds"] = bounds(p.epsilon_sat);
  if (p.vary_allocation) variables["allocation_bound"] = p.allocation_bound;
  nlohmann::json lost = nlohmann::json::array();
  for (CertificateCondition c : r.certificate_lost) lost.push_back(c);
  return {{"scenario", sc.name},
          {"status", r.status},
          {"certificate_lost", lost},
          {"message", r.message},
          {"generalization", {{"verdict", r.generalization}, {"message", r.generalization_message}}},
          {"algorithm", algorithm_name(o)},
          {"search",
           {{"global", o.global},
            {"local", o.local},
            {"budget", o.budget},
            {"global_share", o.global_share},
            {"xtol_abs", o.xtol_abs},
            {"ftol_rel", o.ftol_rel},
            {"initial_step", o.initial_step},
            {"seed", o.seed},
            {"status", r.search.status},
            {"message", r.search.message},
            {"global_result", r.search.global_result},
            {"local_result", r.search.local_result},
            {"global_constraint_handling", r.search.global_constraint_handling},
            {"local_constraint_handling", r.search.local_constraint_handling}}},
          {"evaluations", r.evaluations},
          {"variables", variables},
          {"start", [&] {
             nlohmann::json j = tuning_json(r.start, p.vary_allocation);
             j["guarantee"] = "as given (the scenario's gains)";
             return j;
           }()},
          {"best", best},
          {"cost_definition",
           {{"quantile", p.quantile},
            {"weight_tracking", p.weight_tracking},
            {"weight_peak_u", p.weight_peak_u},
            {"weight_peak_v", p.weight_peak_v},
            {"weight_clipped", p.weight_clipped},
            {"failure_cost", p.failure_cost},
            {"unconverged_cost", p.unconverged_cost},
            {"scales",
             {{"tracking", r.scales.tracking},
              {"peak_u", r.scales.peak_u},
              {"peak_v", r.scales.peak_v},
              {"defaulted", r.scales.defaulted}}}}},
          {"training",
           {{"cases", r.training_start.total},
            {"seed", r.training_start.seed},
            {"theta1_deviation", bounds_json(r.train_box.theta1)},
            {"theta2_deviation", bounds_json(r.train_box.theta2)},
            {"start", cost_json(sc, r.training_start, r.train_box)},
            {"best", cost_json(sc, r.training_best, r.train_box)}}},
          {"validation",
           {{"cases", r.validation_start.total},
            {"seed", r.validation_start.seed},
            {"theta1_deviation", bounds_json(r.validate_box.theta1)},
            {"theta2_deviation", bounds_json(r.validate_box.theta2)},
            {"start", cost_json(sc, r.validation_start, r.validate_box)},
            {"best", cost_json(sc, r.validation_best, r.validate_box)}}},
          {"constraints", constraints},
          {"certificate", {{"start", certificate_json(r.certificate_start)}, {"best", certificate_json(r.certificate_best)}}},
          {"replay_case", r.replay_case},
          {"history", history}};
}

std::string gains_toml(const Scenario& sc, const GainOptimizationResult& r) {
  const OptimizeSettings& p = r.options.problem;
  std::string out = fmt::format("# Gains for '{}' from 'sjacert optimize' (status {}).\n", sc.name, to_string(r.status));
  if (!r.certificate_lost.empty()) {
    std::vector<std::string> lost;
    for (CertificateCondition c : r.certificate_lost) lost.emplace_back(certificate_condition_label(c));
    out += fmt::format("# CERTIFICATE LOST: these gains fail {}, which the start gains satisfy.\n", fmt::join(lost, ", "));
  }
  out += fmt::format("# {}.\n", optimization_guarantee(r));
  out += fmt::format("# Validation ({} cases, seed {}): cost {:.4g}, {} of {} converged (start: {:.4g}, {} of {}).\n",
                     r.validation_best.total, r.validation_best.seed, r.validation_best.cost, r.validation_best.converged,
                     r.validation_best.total, r.validation_start.cost, r.validation_start.converged,
                     r.validation_start.total);
  out += "# Not a certificate: run 'sjacert certify' on the result.  Layer it on the scenario:\n";
  out += "#   sjacert simulate --config scenario.toml --config gains.toml\n";
  out += "\n[gains]\n";
  out += fmt::format("k_s = {}\n", toml_vector(r.best.gains.k_s));
  out += fmt::format("beta = {}\n", toml_vector(r.best.gains.beta));
  out += fmt::format("gamma = {}\n", toml_number(r.best.gains.gamma));
  if (p.vary_epsilon_sat || p.vary_allocation) {
    out += "\n[controller]\n";
    if (p.vary_epsilon_sat) out += fmt::format("epsilon_sat = {}\n", toml_number(r.best.epsilon_sat));
    if (p.vary_allocation) {
      out += "allocation = [";
      for (Eigen::Index i = 0; i < r.best.K.rows(); ++i)
        out += (i ? ",\n              " : "") + toml_vector(r.best.K.row(i).transpose());
      out += "]\n";
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> gain_optimization_figures(const Scenario& sc,
                                                                           const GainOptimizationResult& r) {
  std::vector<std::pair<std::string, std::string>> figs;
  if (r.replay_case >= 0) {
    PlotSpec spec;
    spec.title = fmt::format("Validation case {} (worst for the start): ||e(t)||, {}", r.replay_case, sc.name);
    spec.x_label = "t [s]";
    spec.y_label = fmt::format("||e|| [{}]", sc.state_units);
    spec.log_y = true;
    for (const auto& [sim, label, color] : {std::tuple{&r.replay_start, "start", 1}, std::tuple{&r.replay_best, "best", 9}}) {
      PlotSeries s;
      const TimeSeries& ts = sim->series;
      s.x.assign(ts.t.data(), ts.t.data() + ts.t.size());
      s.y.resize(static_cast<std::size_t>(ts.e.rows()));
      for (Eigen::Index k = 0; k < ts.e.rows(); ++k) s.y[static_cast<std::size_t>(k)] = ts.e.row(k).norm();
      s.label = label;
      s.color = color;
      spec.series.push_back(std::move(s));
    }
    figs.emplace_back("validation_error.svg", render_svg(spec));
  }
  {
    PlotSpec spec;
    spec.title = fmt::format("Validation: int ||e||^2 dt per case, sorted ({} cases, seed {})", r.validation_start.total,
                             r.validation_start.seed);
    spec.x_label = "case rank";
    spec.y_label = fmt::format("int ||e||^2 dt [({})^2 s]", sc.state_units);
    spec.log_y = true;
    spec.legend_bottom = true;
    for (const auto& [cost, label, color] :
         {std::tuple{&r.validation_start, "start", 1}, std::tuple{&r.validation_best, "best", 9}}) {
      PlotSeries s;
      std::vector<double> v = cost->integrals;
      std::sort(v.begin(), v.end());
      s.y = finite_positive(v);
      for (std::size_t k = 0; k < v.size(); ++k) s.x.push_back(static_cast<double>(k + 1));
      s.label = label;
      s.color = color;
      spec.series.push_back(std::move(s));
    }
    figs.emplace_back("validation_cases.svg", render_svg(spec));
  }
  if (!r.history.empty()) {
    PlotSpec spec;
    spec.title = fmt::format("Search: best cost against evaluations ({})", algorithm_name(r.options));
    spec.x_label = "evaluation";
    spec.y_label = "cost (start = about the sum of the weights)";
    spec.log_y = true;
    PlotSeries each, best;
    for (const SearchRecord& h : r.history) {
      each.x.push_back(h.evaluation);
      each.y.push_back(h.violation > 0.0 ? std::numeric_limits<double>::quiet_NaN() : h.cost);
      best.x.push_back(h.evaluation);
      best.y.push_back(h.best_violation > 0.0 ? std::numeric_limits<double>::quiet_NaN() : h.best_cost);
    }
    each.points = true;
    each.label = "feasible evaluation";
    each.color = 15;
    best.label = "best feasible";
    best.color = 9;
    spec.series.push_back(std::move(each));
    spec.series.push_back(std::move(best));
    figs.emplace_back("convergence.svg", render_svg(spec));
  }
  return figs;
}

SampledFields gain_optimization_sampled_fields() { return {true, {}, {}}; }

}  // namespace sjacert
