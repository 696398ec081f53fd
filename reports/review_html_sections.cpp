// The review report's sections on the scenario and on the certificate's results: summary,
// point, box, envelope, design and Monte Carlo (reports/review_html_parts.hpp).
#include "reports/review_html_parts.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/allocation.hpp"
#include "reports/envelope_report.hpp"
#include "reports/simulation_report.hpp"

namespace sjacert::review_parts {

namespace {

// --- the scenario section -------------------------------------------------------------------

struct Parameter {
  std::string key;    ///< dotted TOML key
  std::string value;  ///< HTML
};

std::vector<Parameter> scenario_parameters(const Configuration& c) {
  const Scenario& s = c.scenario;
  auto v = [](const Eigen::VectorXd& x) { return vector_html(x); };
  auto m = [](const Eigen::MatrixXd& M) { return matrix_html(M); };
  auto d = [](double x) { return h(fmt::format("{:.10g}", x)); };
  std::vector<Parameter> p{
      {"plant.A", m(s.A)},
      {"plant.B", m(s.B)},
      {"plant.B_hat", m(s.B_hat)},
      {"sja.theta1_hat", v(s.theta_hat.theta1)},
      {"sja.theta2_hat", v(s.theta_hat.theta2)},
      {"sja.theta1", v(s.theta_true.theta1)},
      {"sja.theta2", v(s.theta_true.theta2)},
      {"reference.A_m", m(s.reference.A_m)},
      {"reference.B_m", v(s.reference.B_m)},
      {"reference.input", h(fmt::format("{} (amplitude {:g}, frequency {:g} rad/s, phase {:g} rad, step time {:g} s)",
                                        to_string(s.reference.input.kind), s.reference.input.amplitude,
                                        s.reference.input.frequency, s.reference.input.phase,
                                        s.reference.input.step_time))},
      {"gust.enabled", s.gust.enabled ? "true" : "false"}};
  if (s.gust.enabled) {
    p.push_back({"gust.U_ds", d(s.gust.U_ds) + " m/s"});
    p.push_back({"gust.H", d(s.gust.H) + " m"});
    p.push_back({"gust.V0", d(s.gust.V0) + " m/s"});
    p.push_back({"gust.onset", d(s.gust.onset) + " s"});
    p.push_back({"gust.direction", v(s.gust.direction)});
  }
  p.push_back({"gains.k_s", v(s.gains.k_s)});
  p.push_back({"gains.beta", v(s.gains.beta)});
  p.push_back({"gains.gamma", d(s.gains.gamma)});
  p.push_back({"controller.epsilon_sat", d(s.controller.epsilon_sat) + " deg"});
  p.push_back({"controller.mu1_sign", h(std::string(to_string(s.controller.mu1_sign)))});
  p.push_back({"controller.allocation",
               (s.controller.allocation ? std::string("given: ") : std::string("K = pinv(B_hat) (eq. (15)): ")) +
                   m(allocation_matrix(s))});
  if (s.controller.state_order)
    p.push_back({"controller.state_order",
                 h(fmt::format("{} (the state order of the certificate)", fmt::join(*s.controller.state_order, ", ")))});
  if (s.uncertainty.theta1.is_symmetric()) p.push_back({"uncertainty.theta1_deviation", v(s.uncertainty.theta1.minus)});
  else {
    p.push_back({"uncertainty.theta1_deviation_minus", v(s.uncertainty.theta1.minus)});
    p.push_back({"uncertainty.theta1_deviation_plus", v(s.uncertainty.theta1.plus)});
  }
  if (s.uncertainty.theta2.is_symmetric()) p.push_back({"uncertainty.theta2_deviation", v(s.uncertainty.theta2.minus)});
  else {
    p.push_back({"uncertainty.theta2_deviation_minus", v(s.uncertainty.theta2.minus)});
    p.push_back({"uncertainty.theta2_deviation_plus", v(s.uncertainty.theta2.plus)});
  }
  if (!s.uncertainty.source.empty()) p.push_back({"uncertainty.source", h(s.uncertainty.source)});
  p.push_back({"initial.x0", v(s.x0)});
  p.push_back({"initial.xm0", v(s.xm0)});
  const SimulationSettings& sim = c.run.simulation;
  p.push_back({"simulation.horizon", d(sim.horizon) + " s"});
  p.push_back({"simulation.integrator", h(std::string(to_string(sim.integrator)))});
  p.push_back({"simulation.step", d(sim.step) + " s"});
  p.push_back({"simulation.record_interval", d(sim.record_interval) + " s"});
  p.push_back({"simulation.divergence_bound", d(sim.divergence_bound)});
  p.push_back({"montecarlo.cases", std::to_string(c.run.montecarlo.cases)});
  p.push_back({"montecarlo.seed", std::to_string(c.run.montecarlo.seed)});
  p.push_back({"montecarlo.tail_fraction", d(c.run.montecarlo.criterion.tail_fraction)});
  p.push_back({"montecarlo.converged_tolerance", d(c.run.montecarlo.criterion.tolerance)});
  return p;
}
}  // namespace

std::string scenario_section(const ReviewResult& r, const json& cert) {
  const Configuration& c = r.configuration;
  const Scenario& s = c.scenario;
  std::string o = "<section id=\"scenario\">\n<h2>2. Scenario</h2>\n";
  o += fmt::format("<p><strong>{}</strong>: {} <span class=\"muted\">(source: {}; SHA-256 of the resolved scenario "
                   "<code>{}</code>)</span></p>\n",
                   h(s.name), h(s.description), h(s.source), h(text(at(cert, {"scenario", "sha256"}))));
  if (auto it = c.comments.find(""); it != c.comments.end() && !it->second.empty())
    o += "<p class=\"muted\">" + source_html(it->second) + "</p>\n";
  o += "<h3>Known inconsistencies of the source, and what sjacert does about each</h3>\n<ul class=\"notes\">\n";
  for (const json& n : at(cert, {"scenario", "notes"})) o += "<li>" + h(text(n)) + "</li>\n";
  o += "</ul>\n";
  o += "<h3>Every matrix, gain and setting, with its source</h3>\n"
       "<p class=\"muted\">The source column is the comment above the key in the configuration (the preset cites "
       "the paper's equation or table; <strong class=\"assumption\">ASSUMPTION</strong> marks what the paper does "
       "not give); a key without a comment of its own shows, in italics, the comment above the keys before it.</p>\n";
  o += "<table class=\"params\"><thead><tr><th>key</th><th>value</th><th>source</th></tr></thead><tbody>\n";
  // A comment block applies to the keys below it up to the next comment: a key without a
  // comment of its own takes the last one of its table (or the table's own comment).
  std::string previous_after, last_source, last_key, last_table;
  for (const Parameter& p : scenario_parameters(c)) {
    const std::string table = p.key.substr(0, p.key.find('.'));
    if (table != last_table) {
      last_source.clear();
      last_key.clear();
      last_table = table;
    }
    std::string source;
    if (auto it = c.comments.find(p.key); it != c.comments.end()) {
      source = source_html(it->second);
      last_source = source;
      last_key = p.key;
    } else if (!previous_after.empty()) {
      source = source_html(previous_after);
      last_source = source;
      last_key = p.key;
    } else if (!last_source.empty()) {
      source = fmt::format("<em>the comment above <code>{}</code>:</em> {}", h(last_key), last_source);
    } else if (auto t = c.comments.find("[" + table + "]"); t != c.comments.end()) {
      source = "<em>" + source_html(t->second) + "</em>";
    } else {
      source = "<span class=\"na\">(no source comment)</span>";
    }
    auto after = c.comments.find(p.key + "#after");
    previous_after = after == c.comments.end() ? std::string() : after->second;
    o += fmt::format("<tr><td><code>{}</code></td><td>{}</td><td>{}</td></tr>\n", h(p.key), p.value, source);
  }
  o += "</tbody></table>\n</section>\n";
  return o;
}

// --- the results sections (read from the certificate) ----------------------------------------

std::string kind_counts(const json& verdict) {
  const json& k = at(verdict, {"counts"});
  std::string o;
  for (const char* kind : {"proofs", "sampled", "optimized"})
    o += fmt::format("{}: {} hold, {} fail; ", kind, format_json_value(at(k, {kind, "hold"})),
                     format_json_value(at(k, {kind, "fail"})));
  return o + fmt::format("{} not covered", format_json_value(at(k, {"not_covered"})));
}

std::string summary_section(const json& cert) {
  std::string o = "<section id=\"summary\">\n<h2>1. Verdict summary</h2>\n";
  const json& counts = at(cert, {"counts"});
  const json& verdict = at(cert, {"verdict"});
  o += fmt::format("<p class=\"bottom-line {}\" id=\"bottom-line\" data-status=\"{}\"><strong>{}</strong></p>\n",
                   verdict.value("certified", false) ? "holds" : "fails", h(text(at(verdict, {"status"}))),
                   h(pretty(text(at(verdict, {"line"})))));
  if (!at(verdict, {"changes"}).empty()) {
    o += "<ul class=\"changes\">";
    for (const json& c : at(verdict, {"changes"})) o += "<li>" + h(pretty(text(c))) + "</li>";
    o += "</ul>\n";
  }
  o += "<p class=\"counts\">" + h(kind_counts(verdict)) + "</p>\n";
  o += fmt::format("<p class=\"counts\">{} hold, {} fail, {} not covered. A verdict is only as strong as its "
                   "guarantee: <em>exact</em> and <em>verified</em> are proofs, <em>optimized</em> is a value attained "
                   "somewhere, <em>sampled</em> is evidence.</p>\n",
                   format_json_value(at(counts, {"holds"})), format_json_value(at(counts, {"fails"})), format_json_value(at(counts, {"not_covered"})));
  o += "<table id=\"verdicts\" class=\"verdicts\"><thead><tr><th>condition</th><th>verdict</th>"
       "<th>value</th><th>guarantee</th><th>why</th></tr></thead><tbody>\n";
  for (const json& v : at(cert, {"summary"})) {
    const std::string cond = text(at(v, {"condition"})), status = text(at(v, {"status"}));
    const std::string kind = text(at(v, {"guarantee"}));
    o += fmt::format(
        "<tr class=\"verdict {}\" id=\"verdict-{}\" data-condition=\"{}\" data-status=\"{}\" data-value=\"{}\" "
        "data-guarantee=\"{}\"><td>{} <span class=\"eq\">{}</span></td><td>{}</td><td class=\"value\">{}</td>"
        "<td title=\"{}\">{}<div class=\"muted small\">{}</div></td><td class=\"why\">{}</td></tr>\n",
        h(status), h(cond), h(cond), h(status), h(exact_number(at(v, {"value"}))), h(kind),
        h(pretty(text(at(v, {"title"})))), h(text(at(v, {"equation"}))), badge(status),
        h(pretty(text(at(v, {"value_text"})))), h(text(at(v, {"guarantee_text"}))), h(guarantee_label(kind)),
        kind == "sampled" || kind == "none" ? h(text(at(v, {"guarantee_text"}))) : std::string(),
        fold(pretty(text(at(v, {"message"})))));
  }
  o += "</tbody></table>\n</section>\n";
  return o;
}

std::string point_section(const json& cert) {
  const json& p = at(cert, {"results", "point"});
  std::string o = "<section id=\"point\">\n<h2>3. Point certification at &theta;&#770;</h2>\n";
  if (!present(p)) return o + absent_section(p) + "</section>\n";
  const json& d = at(p, {"decomposition"});
  o += "<p>" + h(text(at(p, {"message"}))) + "</p>\n";
  o += "<div class=\"grid\">";
  o += "<div><h4>X = &Omega;K (18)</h4>" + matrix_html(at(p, {"X"})) + "</div>";
  o += "<div><h4>S (20)</h4>" + matrix_html(at(d, {"S"})) + "</div>";
  o += "<div><h4>T (20)</h4>" + matrix_html(at(d, {"T"})) + "</div>";
  o += "</div>\n";
  o += "<table class=\"kv\">\n";
  auto row = [&](const std::string& k, const std::string& v, const std::string& g) {
    o += fmt::format("<tr><th>{}</th><td>{}</td><td class=\"muted\">{}</td></tr>\n", k, v, h(g));
  };
  row("leading minors &Delta;<sub>k</sub>", vector_html(at(d, {"minors"})), "exact");
  row("pivots, threshold", vector_html(at(d, {"pivots"})) + ", " + hnum(at(d, {"pivot_threshold"})), "exact");
  row("||X &minus; ST||<sub>F</sub>", hnum(at(d, {"residual"})), "exact");
  row("Assumption 3", h(text(at(p, {"assumption3", "message"}))), "exact");
  const json& dm = at(p, {"dominance"});
  row("dominance margins m<sub>i</sub> (21)", vector_html(at(dm, {"margins"})), "exact");
  row("&epsilon; = min m<sub>i</sub>, Q = max m<sub>i</sub>", hnum(at(dm, {"epsilon"})) + ", " + hnum(at(dm, {"Q"})),
      "exact");
  const json& b = at(p, {"beta"});
  const json& zn = at(b, {"details", "zeta_Nd1"});
  const json& zd = at(b, {"details", "zeta_dNd1"});
  row("&zeta;<sub>Nd1</sub> (24)",
      fmt::format("{} (sup attained at t = {} s; gust off: {})", hnum(at(b, {"zeta_Nd1"})), hnum(at(zn, {"attained_at"}), 4),
                  hnum(at(b, {"zeta_Nd1_no_gust"}))),
      text(at(zn, {"guarantee"})));
  row("&zeta;<sub>Ṅd1</sub> (24)",
      fmt::format("{} (sup attained at t = {} s; gust off: {})", hnum(at(b, {"zeta_dNd1"})), hnum(at(zd, {"attained_at"}), 4),
                  hnum(at(b, {"zeta_dNd1_no_gust"}))),
      text(at(zd, {"guarantee"})));
  row("&beta;<sub>required</sub> = (&zeta;<sub>Nd1</sub> + &zeta;<sub>Ṅd1</sub>/&gamma;)/&epsilon; (33)",
      fmt::format("{} against diag(&beta;) = {}; margins &beta;<sub>ii</sub>/required = {}", hnum(at(b, {"required"})),
                  vector_html(at(b, {"given"})), vector_html(at(b, {"margins"}), 4)),
      "as zeta");
  const json& k = at(p, {"ks"});
  row("k<sub>s</sub> condition (46)",
      fmt::format("&rho;<sub>2</sub> = ||M||<sub>2</sub> = {}, &lambda;<sub>0</sub> = {}, needs &lambda;<sub>0</sub> &gt; {} "
                  "(margin {})",
                  hnum(at(k, {"rho2"})), hnum(at(k, {"lambda0"})), hnum(at(k, {"required"})), hnum(at(k, {"margin"}))),
      "exact");
  row("k<sub>s</sub> window for (46)", h(text(at(k, {"scaling", "message"}))), text(at(k, {"scaling", "guarantee"})));
  row("W &succ; 0", fmt::format("&lambda;<sub>min</sub>(W) = {}", hnum(at(k, {"W_min_eig"}))), "exact");
  row("k<sub>s</sub> window for W &succ; 0", h(text(at(k, {"W_scaling", "message"}))),
      text(at(k, {"W_scaling", "guarantee"})));
  o += "</table>\n";
  const json& step = at(cert, {"results", "step_stability"});
  if (present(step))
    o += "<p class=\"muted\">Simulation step: " + h(text(at(step, {"message"}))) + "</p>\n";
  // The flight computer's sample period and delay, next to the step check (section 10).
  const json& sampled = at(cert, {"results", "robustness", "sampled_data"});
  if (present(sampled))
    o += "<p class=\"muted\">Flight computer: every case converges up to a sample period of " +
         (at(sampled, {"max_sample_period"}).is_null() ? std::string("none") : hnum(at(sampled, {"max_sample_period"}), 4) + " s") +
         " and a delay of " +
         (at(sampled, {"max_delay"}).is_null() ? std::string("none") : hnum(at(sampled, {"max_delay"}), 4) + " s") +
         " (sampled; <a href=\"#robustness-sampled-data\">section 10</a>).</p>\n";
  return o + "</section>\n";
}

std::string box_section(const json& cert) {
  const json& b = at(cert, {"results", "box"});
  std::string o = "<section id=\"box\">\n<h2>4. Box certification</h2>\n";
  if (!present(b)) return o + absent_section(b) + "</section>\n";
  o += fmt::format("<p>Box &Theta;(p) with p = {}: &lambda; = &theta;1*/&theta;&#770;1 in [1 &minus; p, 1 + p] per "
                   "array. {}</p>\n",
                   hnum(at(b, {"deviation"})), h(text(at(b, {"message"}))));
  o += "<table class=\"data\"><thead><tr><th>condition</th><th>method</th><th>worst</th><th>attained</th>"
       "<th>verdict</th><th>at &lambda;</th><th>guarantee</th></tr></thead><tbody>\n";
  for (const json& c : at(b, {"conditions"})) {
    const bool verified = at(c, {"method"}) == "verified";
    const bool holds = at(c, {"holds"}).is_boolean() && at(c, {"holds"}).get<bool>();
    const bool cex = at(c, {"counterexample"}).is_boolean() && at(c, {"counterexample"}).get<bool>();
    const std::string v = verified ? (holds ? "proven" : cex ? "refuted" : "undecided")
                                   : (holds ? "holds at the points evaluated" : "fails at a point");
    o += fmt::format("<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td "
                     "class=\"muted\">{}</td></tr>\n",
                     holds ? "ok" : "bad", h(text(at(c, {"name"}))), h(text(at(c, {"method"}))),
                     at(c, {"worst"}).is_null() ? h(text(at(c, {"worst_text"}))) : hnum(at(c, {"worst"})),
                     at(c, {"attained"}).is_null() ? "undefined" : hnum(at(c, {"attained"})), h(v), vector_html(at(c, {"at", "lambda"}), 5),
                     h(text(at(c, {"guarantee"}))));
  }
  o += "</tbody></table>\n";
  for (const auto& [name, key] : {std::pair{"p* (minors and &epsilon; &gt; 0)", "p_star_detail"},
                                  std::pair{"p*<sub>&beta;</sub> (&beta; bound (33))", "p_star_beta_detail"}}) {
    const json& d = at(b, {key});
    o += fmt::format("<p><strong>{}</strong>: {} <span class=\"muted\">[{}]</span>", name, h(text(at(d, {"message"}))),
                     h(text(at(d, {"guarantee"}))));
    if (at(d, {"counterexample_lambda"}).is_array())
      o += fmt::format("<br>counterexample at p = {}: &lambda; = {}", hnum(at(d, {"p_fail"})),
                       vector_html(at(d, {"counterexample_lambda"}), 8));
    o += "</p>\n";
  }
  o += "<p class=\"muted\">" + h(text(at(b, {"not_covered"}))) + ".</p>\n";
  return o + "</section>\n";
}

std::string figures_html(const std::vector<ReviewFigure>& figures, const std::string& section) {
  std::string o;
  int k = 0;
  for (const ReviewFigure& f : figures) {
    if (f.section != section) continue;
    const std::string name = f.file.substr(f.file.find_last_of('/') + 1);
    const std::string id = name.substr(0, name.find('.'));
    o += fmt::format("<figure id=\"figure-{}\" class=\"figure\" data-file=\"{}\">\n{}\n<figcaption>{} "
                     "<span class=\"muted\">({})</span></figcaption>\n</figure>\n",
                     h(id), h(f.file), inline_svg(f.svg, fmt::format("{}-{}-", section, k), id), h(id), h(f.file));
    ++k;
  }
  return o;
}

std::string envelope_section(const json& cert, const std::vector<ReviewFigure>& figures) {
  const json& e = at(cert, {"results", "envelope"});
  std::string o = "<section id=\"envelope\">\n<h2>5. Uncertainty envelope</h2>\n";
  if (!present(e)) return o + absent_section(e) + "</section>\n";
  o += "<p>" + h(text(at(e, {"message"}))) + "</p>\n";
  o += figures_html(figures, "envelope");
  o += "<table class=\"data\"><thead><tr><th>p</th><th>min minor (verified)</th><th>&epsilon; corners</th>"
       "<th>&epsilon; verified</th><th>&beta;<sub>req</sub> corners</th><th>&beta;<sub>req</sub> verified</th>"
       "<th>f minors</th><th>f &epsilon;</th><th>f &beta;</th><th>f converged</th></tr></thead><tbody>\n";
  for (const json& l : at(e, {"levels"})) {
    o += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                     "<td>{}</td><td>{}</td></tr>\n",
                     hnum(at(l, {"p"}), 4), hnum(at(l, {"minors_verified_bound"})), hnum(at(l, {"epsilon_corners", "worst"})),
                     hnum(at(l, {"epsilon_verified", "worst"})), hnum(at(l, {"beta_corners", "worst"})),
                     hnum(at(l, {"beta_verified", "worst"})), hnum(at(l, {"sampled", "fraction_minors"}), 4),
                     hnum(at(l, {"sampled", "fraction_dominance"}), 4), hnum(at(l, {"sampled", "fraction_beta"}), 4),
                     hnum(at(l, {"simulation", "fraction_converged"}), 4));
  }
  o += "</tbody></table>\n";
  const json& levels = at(e, {"levels"});
  if (levels.is_array() && !levels.empty())
    o += fmt::format("<p class=\"muted\">f = sampled fractions: {}; {}</p>\n",
                     h(text(at(levels[0], {"sampled", "guarantee"}))),
                     h(text(at(levels[0], {"simulation", "guarantee"}))));
  return o + "</section>\n";
}

std::string design_section(const json& cert) {
  const json& d = at(cert, {"results", "design"});
  std::string o = "<section id=\"design\">\n<h2>6. State orderings and allocation designs</h2>\n";
  if (!present(d)) return o + absent_section(d) + "</section>\n";
  o += "<p>" + h(text(at(d, {"message"}))) + "</p>\n";
  o += fmt::format("<p>As given: p* = {} (verified). Best: {} in order {}, p* = {} ({}).</p>\n",
                   hnum(at(d, {"nominal_p_star"})), h(text(at(d, {"best", "kind"}))), vector_html(at(d, {"best", "order"})),
                   hnum(at(d, {"best", "p_star"})), h(text(at(d, {"best", "guarantee"}))));
  const json& ords = at(d, {"orderings"});
  if (ords.is_array() && !ords.empty()) {
    const json& search = at(d, {"orderings_search"});
    if (present(search)) o += "<p>" + h(text(at(search, {"message"}))) + "</p>\n";
    o += "<table class=\"data\"><thead><tr><th>state order</th><th>p* (verified)</th></tr></thead><tbody>\n";
    for (const json& x : ords) {
      const json& proven = at(x, {"proven"});
      const std::string value = proven.is_boolean() && !proven.get<bool>()
                                    ? "&lt; " + hnum(at(x, {"p_star_bound"})) + " (not proven: vertex bound)"
                                    : hnum(at(x, {"p_star"}));
      o += fmt::format("<tr><td>{}</td><td>{}</td></tr>\n", vector_html(at(x, {"order"})), value);
    }
    o += "</tbody></table>\n";
  }
  const json& a = at(d, {"allocation"});
  if (a.is_object()) {
    o += fmt::format("<p>Allocation K = pinv(B&#770;) + N Z, searched in order {}: estimate {} ({}), verified p* = {} "
                     "(pseudoinverse in the same order: {}); search: {}.</p>\n",
                     vector_html(at(a, {"order"})), hnum(at(a, {"p_star_estimate"})),
                     h(text(at(a, {"p_star_estimate_guarantee"}))), hnum(at(a, {"p_star"})),
                     hnum(at(a, {"p_star_pseudoinverse_same_order"})), h(text(at(a, {"search", "message"}))));
    o += "<div class=\"grid\"><div><h4>K (original state order, usable as controller.allocation)</h4>" +
         matrix_html(at(a, {"K"})) + "</div></div>\n";
  }
  const json& v = at(d, {"validation"});
  if (v.is_object())
    o += fmt::format("<p><strong>Validation</strong> ({}): {}; worst tail error {}.</p>\n", h(text(at(v, {"guarantee"}))),
                     h(text(at(v, {"message"}))), hnum(at(v, {"worst_tail_error"})));
  else
    o += "<p class=\"absent\">Validation: not run.</p>\n";
  return o + "</section>\n";
}

std::string monte_carlo_section(const json& cert, const std::vector<ReviewFigure>& figures, bool quick) {
  const json& m = at(cert, {"results", "monte_carlo"});
  std::string o = "<section id=\"montecarlo\">\n<h2>7. Monte Carlo study</h2>\n";
  if (!present(m)) return o + absent_section(m) + "</section>\n";
  const json& f = at(m, {"failure_probability"});
  o += fmt::format("<p class=\"big\">{} of {} cases converged, {} diverged. Failure probability &le; <strong>{} "
                   "%</strong> at {} % confidence (one-sided Clopper&ndash;Pearson).</p>\n",
                   format_json_value(at(m, {"converged"})), format_json_value(at(m, {"total"})), format_json_value(at(m, {"diverged"})),
                   format_json_value(json(100.0 * (at(f, {"upper_bound"}).is_number() ? at(f, {"upper_bound"}).get<double>() : NAN)), 3),
                   format_json_value(json(100.0 * (at(f, {"confidence"}).is_number() ? at(f, {"confidence"}).get<double>() : NAN)), 3));
  o += "<p class=\"muted\">" + h(text(at(m, {"guarantee"}))) + " " + h(text(at(f, {"message"}))) + ". " +
       h(text(at(m, {"integrator"}))) + ", horizon " + hnum(at(m, {"horizon"})) + " s." +
       (quick ? " <strong>Quick review: the configured number of cases only.</strong>" : "") + "</p>\n";
  if (const json& l = at(m, {"limits"}); l.is_object())
    o += fmt::format("<p class=\"{}\">Physical limits: {}.</p>\n", at(l, {"status"}) == "exceeded" ? "bad" : "muted",
                     h(text(at(l, {"message"}))));
  // The cases worth a look: every non-converged one, then the largest tail errors.
  struct Row { double tail; const json* c; };
  std::vector<Row> rows;
  for (const json& c : at(m, {"cases"})) {
    const json& t = at(c, {"tail_max_error"});
    rows.push_back({t.is_number() ? t.get<double>() : INFINITY, &c});
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.tail > b.tail; });
  std::size_t shown = 0, failed = 0;
  for (const Row& r : rows) failed += at(*r.c, {"converged"}) == true ? 0 : 1;
  const std::size_t limit = std::max<std::size_t>(failed, 10);
  o += fmt::format("<table class=\"data\"><caption>{} cases with the largest tail error{}</caption><thead><tr><th>case</th>"
                   "<th>max deviation</th><th>status</th><th>final ||e||</th><th>tail max ||e||</th><th>RMS ||e||</th>"
                   "<th>peak |u| [deg]</th><th>peak v</th><th>guard clipped [s]</th><th>verdict</th></tr></thead><tbody>\n",
                   std::min(limit, rows.size()), failed ? " (every case that did not converge first)" : "");
  for (const Row& r : rows) {
    if (shown++ >= limit) break;
    const json& c = *r.c;
    const bool conv = at(c, {"converged"}) == true;
    o += fmt::format("<tr class=\"{}\"><td>{}</td><td>{} %</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                     "<td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     conv ? "ok" : "bad", hnum(at(c, {"index"})),
                     format_json_value(json(100.0 * (at(c, {"max_relative_deviation"}).is_number() ? at(c, {"max_relative_deviation"}).get<double>() : NAN)), 3),
                     h(text(at(c, {"status"}))), hnum(at(c, {"final_error"}), 4), hnum(at(c, {"tail_max_error"}), 4),
                     hnum(at(c, {"rms_error"}), 4), hnum(at(c, {"peak_u"}), 4), hnum(at(c, {"peak_v"}), 4),
                     hnum(at(c, {"clipped_time"}), 4), conv ? "converged" : "<strong>not converged</strong>");
  }
  o += "</tbody></table>\n";
  o += fmt::format("<p class=\"muted\">Replay a case alone: <code>sjacert simulate --case K --seed {}</code> (with the "
                   "same configuration).</p>\n",
                   format_json_value(at(m, {"seed"})));
  o += figures_html(figures, "monte_carlo");
  return o + "</section>\n";
}

}  // namespace sjacert::review_parts
