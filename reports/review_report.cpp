#include "reports/review_report.hpp"

#include <cctype>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "model/allocation.hpp"
#include "reports/envelope_report.hpp"
#include "reports/gain_optimization_report.hpp"
#include "reports/region_report.hpp"
#include "reports/simulation_figures.hpp"
#include "reports/simulation_report.hpp"

namespace sjacert {

namespace {

using nlohmann::json;

// --- small formatting helpers ----------------------------------------------------------------

const json& at(const json& j, std::initializer_list<const char*> path) {
  static const json kNull = nullptr;
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object()) return kNull;
    const auto it = p->find(k);
    if (it == p->end()) return kNull;
    p = &*it;
  }
  return *p;
}

std::string num(const json& v, int digits = 6) {
  if (v.is_null()) return "n/a";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number()) {
    const double d = v.get<double>();
    if (std::isnan(d)) return "n/a";
    return fmt::format("{:.{}g}", d, digits);
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string text(const json& v) { return v.is_string() ? v.get<std::string>() : v.is_null() ? std::string() : v.dump(); }

std::string h(const std::string& s) { return html_escape(s); }
std::string hnum(const json& v, int digits = 6) { return h(num(v, digits)); }

std::string vector_html(const json& v, int digits = 6) {
  if (!v.is_array()) return hnum(v, digits);
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i], digits);
  return h(s + "]");
}

std::string matrix_html(const json& M, int digits = 6) {
  if (!M.is_array() || M.empty()) return "<span class=\"na\">n/a</span>";
  std::string s = "<table class=\"matrix\">";
  for (const json& row : M) {
    s += "<tr>";
    if (row.is_array())
      for (const json& x : row) s += "<td>" + hnum(x, digits) + "</td>";
    else
      s += "<td>" + hnum(row, digits) + "</td>";
    s += "</tr>";
  }
  return s + "</table>";
}

std::string matrix_html(const Eigen::MatrixXd& M, int digits = 6) {
  std::string s = "<table class=\"matrix\">";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    s += "<tr>";
    for (Eigen::Index j = 0; j < M.cols(); ++j) s += "<td>" + h(fmt::format("{:.{}g}", M(i, j), digits)) + "</td>";
    s += "</tr>";
  }
  return s + "</table>";
}

std::string vector_html(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt::format("{:.6g}", v(i));
  return h(s + "]");
}

/// Names of the paper's symbols in ASCII (as the text outputs write them) → their letters.
std::string pretty(std::string t) {
  static const std::pair<const char*, const char*> kSymbols[] = {
      {"theta_hat", "θ̂"}, {"theta1", "θ1"},    {"theta2", "θ2"},       {"epsilon_sat", "ε_sat"},
      {"epsilon", "ε"},         {"zeta_dNd1", "ζ_Ṅd1"}, {"zeta_Nd1", "ζ_Nd1"}, {"beta", "β"},
      {"lambda_min", "λ_min"},  {"lambda0", "λ0"},   {"lambda", "λ"},        {"rho2", "ρ2"},
      {"gamma", "γ"},           {"mu1", "μ1"},       {"Omega", "Ω"}};
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; };
  for (const auto& [from, to] : kSymbols) {
    const std::string f = from;
    for (std::size_t p = t.find(f); p != std::string::npos; p = t.find(f, p)) {
      const bool starts = p == 0 || !word(t[p - 1]);
      if (!starts) { p += f.size(); continue; }
      t.replace(p, f.size(), to);
      p += std::string(to).size();
    }
  }
  return t;
}

/// The summary's label of a guarantee kind.
std::string guarantee_label(const std::string& kind) {
  if (kind == "verified") return "interval-verified";
  if (kind == "none") return "—";
  return kind;
}

/// A long explanation folds into a <details> element (its first part stays visible).
std::string fold(const std::string& message, std::size_t visible = 110) {
  if (message.size() <= visible + 20) return h(message);
  std::size_t cut = message.find_first_of(";:(", visible / 2);
  if (cut == std::string::npos || cut > visible) cut = message.rfind(' ', visible);
  if (cut == std::string::npos) cut = visible;
  return "<details><summary>" + h(message.substr(0, cut)) + " &hellip;</summary>" + h(message.substr(cut)) + "</details>";
}

/// The shortest decimal that reads back to the same double (for data attributes).
std::string exact_number(const json& v) { return v.is_number() ? v.dump() : "null"; }

const char* status_label(const std::string& status) {
  if (status == "holds") return "holds";
  if (status == "fails") return "fails";
  return "not covered";
}

std::string badge(const std::string& status) {
  return fmt::format("<span class=\"badge {}\">{}</span>", h(status), status_label(status));
}

/// "not run" / "not available" block for an optional section.
std::string absent_section(const json& result) {
  const std::string status = text(at(result, {"status"}));
  return fmt::format("<p class=\"absent\" data-status=\"{}\"><strong>{}</strong> &mdash; {}</p>\n", h(status),
                     status == "not_available" ? "Not available" : "Not run", h(text(at(result, {"message"}))));
}

bool present(const json& result) {
  const std::string status = text(at(result, {"status"}));
  return result.is_object() && status != "not_run" && status != "not_available";
}

/// Comment text with ASSUMPTION markers emphasised.
std::string source_html(const std::string& comment) {
  std::string out;
  std::istringstream in(comment);
  for (std::string line; std::getline(in, line);) {
    std::size_t start = line.find_first_not_of("# ");
    line = start == std::string::npos ? std::string() : line.substr(start);
    if (line.empty()) continue;
    std::string e = h(line);
    const std::string mark = "ASSUMPTION";
    if (const auto p = e.find(mark); p != std::string::npos)
      e = e.substr(0, p) + "<strong class=\"assumption\">ASSUMPTION</strong>" + e.substr(p + mark.size());
    out += (out.empty() ? "" : " ") + e;
  }
  return out;
}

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

/// "proofs: 6 hold, 2 fail; sampled: 3 hold, 0 fail; optimized: 1 hold, 0 fail; 1 not covered".
std::string kind_counts(const json& verdict) {
  const json& k = at(verdict, {"counts"});
  std::string o;
  for (const char* kind : {"proofs", "sampled", "optimized"})
    o += fmt::format("{}: {} hold, {} fail; ", kind, num(at(k, {kind, "hold"})), num(at(k, {kind, "fail"})));
  return o + fmt::format("{} not covered", num(at(k, {"not_covered"})));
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
                   num(at(counts, {"holds"})), num(at(counts, {"fails"})), num(at(counts, {"not_covered"})));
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
    o += "<table class=\"data\"><thead><tr><th>state order</th><th>p* (verified)</th></tr></thead><tbody>\n";
    for (const json& x : ords)
      o += fmt::format("<tr><td>{}</td><td>{}</td></tr>\n", vector_html(at(x, {"order"})), hnum(at(x, {"p_star"})));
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
                   num(at(m, {"converged"})), num(at(m, {"total"})), num(at(m, {"diverged"})),
                   num(json(100.0 * (at(f, {"upper_bound"}).is_number() ? at(f, {"upper_bound"}).get<double>() : NAN)), 3),
                   num(json(100.0 * (at(f, {"confidence"}).is_number() ? at(f, {"confidence"}).get<double>() : NAN)), 3));
  o += "<p class=\"muted\">" + h(text(at(m, {"guarantee"}))) + " " + h(text(at(f, {"message"}))) + ". " +
       h(text(at(m, {"integrator"}))) + ", horizon " + hnum(at(m, {"horizon"})) + " s." +
       (quick ? " <strong>Quick review: the configured number of cases only.</strong>" : "") + "</p>\n";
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
                     num(json(100.0 * (at(c, {"max_relative_deviation"}).is_number() ? at(c, {"max_relative_deviation"}).get<double>() : NAN)), 3),
                     h(text(at(c, {"status"}))), hnum(at(c, {"final_error"}), 4), hnum(at(c, {"tail_max_error"}), 4),
                     hnum(at(c, {"rms_error"}), 4), hnum(at(c, {"peak_u"}), 4), hnum(at(c, {"peak_v"}), 4),
                     hnum(at(c, {"clipped_time"}), 4), conv ? "converged" : "<strong>not converged</strong>");
  }
  o += "</tbody></table>\n";
  o += fmt::format("<p class=\"muted\">Replay a case alone: <code>sjacert simulate --case K --seed {}</code> (with the "
                   "same configuration).</p>\n",
                   num(at(m, {"seed"})));
  o += figures_html(figures, "monte_carlo");
  return o + "</section>\n";
}

/// The verdict row of a condition, for the sections that repeat it.
const json& verdict_of(const json& cert, const std::string& condition) {
  static const json kNull = nullptr;
  for (const json& v : at(cert, {"summary"}))
    if (text(at(v, {"condition"})) == condition) return v;
  return kNull;
}

std::string verdict_line(const json& cert, const std::string& condition) {
  const json& v = verdict_of(cert, condition);
  if (v.is_null()) return std::string();
  return fmt::format("<p class=\"stage-verdict\" data-condition=\"{}\" data-status=\"{}\">{} <strong>{}</strong>: {} "
                     "<span class=\"muted\">[{}]</span></p>\n",
                     h(condition), h(text(at(v, {"status"}))), badge(text(at(v, {"status"}))),
                     h(pretty(text(at(v, {"title"})))), h(pretty(text(at(v, {"value_text"})))),
                     h(text(at(v, {"guarantee_text"}))));
}

/// A text rendering of the stage (the one its own command prints), folded.
std::string text_block(const std::string& summary, const std::string& body) {
  return "<details class=\"text\"><summary>" + h(summary) + "</summary><pre>" + h(body) + "</pre></details>\n";
}

std::string region_section(const ReviewResult& r, const json& cert, const std::vector<ReviewFigure>& figures) {
  const json& g = at(cert, {"results", "region"});
  std::string o = "<section id=\"region\">\n<h2>8. Attraction region versus k<sub>s</sub></h2>\n";
  if (!present(g) || !r.region) return o + absent_section(g) + "</section>\n";
  const json& plan = at(cert, {"review", "plan", "region"});
  o += verdict_line(cert, "region") + verdict_line(cert, "box_ks");
  o += fmt::format("<p>k<sub>s</sub> = c&middot;k<sub>s0</sub> for {} scale(s) c in [{}, {}] at &theta;&#770;, with "
                   "&beta; = {} ({}); {} basin direction(s), {} uniform box points besides the vertices. {}</p>\n",
                   hnum(at(plan, {"scale_steps"})), hnum(at(plan, {"scale_min"})), hnum(at(plan, {"scale_max"})),
                   vector_html(at(g, {"beta"})), h(text(at(g, {"beta_note"}))), hnum(at(plan, {"directions"})),
                   hnum(at(plan, {"box_samples"})), h(text(at(g, {"message"}))));
  o += "<table class=\"data\"><thead><tr><th>c</th><th>R (46)</th><th>R (W)</th><th>box R (46)</th><th>box R (W)</th>"
       "<th>basin min at &theta;&#770;</th><th>basin min at the box's worst point</th><th>peak |u| [deg]</th></tr>"
       "</thead><tbody>\n";
  auto radius = [](const json& value, const json& status) {
    return value.is_number() ? hnum(value) : "<span class=\"na\">" + h(text(status)) + "</span>";
  };
  for (const json& p : at(g, {"points"})) {
    o += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     hnum(at(p, {"scale"})), radius(at(p, {"certified_radius"}), at(p, {"certified", "paper", "status"})),
                     radius(at(p, {"certified_radius_W"}), at(p, {"certified", "W", "status"})),
                     radius(at(p, {"box", "paper", "radius"}), at(p, {"box", "paper", "status"})),
                     radius(at(p, {"box", "W", "radius"}), at(p, {"box", "W", "status"})),
                     radius(at(p, {"basin_min"}), at(p, {"basin_status"})),
                     radius(at(p, {"basin_worst_min"}), at(p, {"basin_status"})), hnum(at(p, {"peak_u"}), 4));
  }
  o += "</tbody></table>\n<ul class=\"muted\">\n";
  for (const auto& [label, key] : {std::pair{"certified radius", "certified_radius"}, std::pair{"box", "box"},
                                   std::pair{"basin", "basin"}})
    o += fmt::format("<li>{}: {}</li>\n", label, h(text(at(g, {"guarantees", key}))));
  o += "</ul>\n";
  o += figures_html(figures, "region");
  o += text_block(fmt::format("as `{}` prints it", text(at(plan, {"command"}))),
                  region_text(r.configuration.scenario, *r.region));
  return o + "</section>\n";
}

std::string optimization_section(const ReviewResult& r, const json& cert, const std::vector<ReviewFigure>& figures) {
  const json& g = at(cert, {"results", "optimization"});
  std::string o = "<section id=\"optimization\">\n<h2>9. Gain optimization</h2>\n";
  if (!present(g) || !r.optimization) return o + absent_section(g) + "</section>\n";
  const json& plan = at(cert, {"review", "plan", "optimization"});
  o += verdict_line(cert, "optimization");
  if (!r.optimization->certificate_lost.empty()) {
    std::vector<std::string> lost;
    for (CertificateCondition c : r.optimization->certificate_lost) lost.push_back(h(std::string(certificate_condition_label(c))));
    o += fmt::format("<p><span class=\"badge fails\">certificate lost</span> the best gains fail {}, which the start "
                     "gains satisfy: they are not a certified tuning.</p>\n",
                     fmt::join(lost, ", "));
  }
  o += fmt::format("<p>{} <span class=\"muted\">({}: {} of {} evaluations)</span></p>\n", h(text(at(g, {"message"}))),
                   h(text(at(g, {"algorithm"}))), hnum(at(g, {"evaluations"})), hnum(at(plan, {"budget"})));
  o += fmt::format("<p>Generalization: <strong>{}</strong> &mdash; {}</p>\n", h(text(at(g, {"generalization", "verdict"}))),
                   h(text(at(g, {"generalization", "message"}))));
  o += "<table class=\"data\"><thead><tr><th></th><th>start (configured)</th><th>best (optimized)</th></tr></thead>"
       "<tbody>\n";
  auto row = [&](const std::string& name, const std::string& a, const std::string& b) {
    o += "<tr><th>" + name + "</th><td>" + a + "</td><td>" + b + "</td></tr>\n";
  };
  row("k<sub>s</sub>", vector_html(at(g, {"start", "ks"}), 4), vector_html(at(g, {"best", "ks"}), 4));
  row("&beta;", vector_html(at(g, {"start", "beta"}), 4), vector_html(at(g, {"best", "beta"}), 4));
  row("&gamma;", hnum(at(g, {"start", "gamma"}), 4), hnum(at(g, {"best", "gamma"}), 4));
  for (const auto& [set, label] : {std::pair{"training", "training"}, std::pair{"validation", "validation (held out)"}})
    row(fmt::format("{} cost ({} cases, seed {})", label, num(at(g, {set, "cases"})), num(at(g, {set, "seed"}))),
        hnum(at(g, {set, "start", "cost"}), 5), hnum(at(g, {set, "best", "cost"}), 5));
  o += "</tbody></table>\n";
  o += fmt::format("<p class=\"muted\">best gains: {}; costs: sampled (case k of a set draws stream (seed, k)).</p>\n",
                   h(text(at(g, {"best", "guarantee"}))));
  o += figures_html(figures, "optimization");
  o += text_block(fmt::format("as `{}` prints it", text(at(plan, {"command"}))),
                  gain_optimization_text(r.configuration.scenario, *r.optimization));
  return o + "</section>\n";
}

std::string identification_section(const json& cert) {
  const json& r = at(cert, {"results", "identification"});
  std::string o = "<section id=\"identification\">\n<h2>10. SJA parameter identification</h2>\n";
  if (!present(r)) return o + absent_section(r) + "</section>\n";
  return o + "<pre>" + h(r.dump(2)) + "</pre>\n</section>\n";
}

std::string reproduction_section(const json& cert) {
  const json& r = at(cert, {"reproduction"});
  const json& env = at(cert, {"environment"});
  std::string o = "<section id=\"reproduction\">\n<h2>11. Reproduction</h2>\n<table class=\"kv\">\n";
  auto row = [&](const std::string& k, const std::string& v) { o += "<tr><th>" + k + "</th><td>" + v + "</td></tr>\n"; };
  row("command", "<code>" + h(text(at(r, {"command"}))) + "</code>");
  row("check it", "<code>sjacert review --verify certificate.json</code> (recomputes everything from the embedded "
                  "scenario; exit 0 when every number reproduces)");
  row("sjacert", h(text(at(r, {"sjacert_version"}))) + ", commit <code>" + h(text(at(r, {"git_commit"}))) + "</code>");
  std::string seeds;
  for (auto it = at(r, {"seeds"}).begin(); it != at(r, {"seeds"}).end(); ++it)
    seeds += (seeds.empty() ? "" : ", ") + it.key() + " " + num(it.value());
  row("seeds", h(seeds));
  row("scenario SHA-256", "<code>" + h(text(at(r, {"scenario_sha256"}))) + "</code>");
  // The environment: reported, not compared by --verify.
  row("run as", "<code>" + h(text(at(env, {"command_line"}))) + "</code>");
  row("compiler", h(text(at(env, {"compiler"}))));
  row("date (UTC)", h(text(at(env, {"date"}))));
  row("threads, processes", hnum(at(env, {"threads"})) + ", " + hnum(at(env, {"processes"})) +
                                " (no number depends on them)");
  std::string times;
  for (auto it = at(env, {"run_times"}).begin(); it != at(env, {"run_times"}).end(); ++it)
    times += (times.empty() ? "" : ", ") + it.key() + " " + num(it.value(), 3) + " s";
  row("run times", h(times));
  const json& v = at(cert, {"verification"});
  row("what --verify compares", h("bit for bit: " + text(at(v, {"exact"})) + "; within a tolerance: " +
                                  text(at(v, {"tolerance"})) + "; " + text(at(v, {"reported"}))));
  return o + "</table>\n</section>\n";
}

constexpr const char* kCss = R"(
:root { --ok: #1a7f37; --bad: #c62828; --na: #6e7781; --line: #d0d7de; }
* { box-sizing: border-box; }
body { font-family: sans-serif; font-size: 14px; line-height: 1.45; color: #1f2328; margin: 0 auto; max-width: 1180px; padding: 16px 24px 48px; }
h1 { font-size: 24px; margin: 8px 0 4px; }
h2 { font-size: 19px; border-bottom: 2px solid var(--line); padding-bottom: 4px; margin-top: 36px; }
h3 { font-size: 15px; margin: 18px 0 6px; }
h4 { font-size: 13px; margin: 4px 0; }
code { font-family: monospace; font-size: 12px; word-break: break-all; }
.muted { color: var(--na); }
.na { color: var(--na); font-style: italic; }
.banner { background: #fff8c5; border: 1px solid #d4a72c; padding: 6px 10px; margin: 8px 0; font-weight: bold; }
.meta { color: var(--na); margin: 0 0 8px; }
nav { font-size: 13px; margin: 8px 0 0; }
nav a { margin-right: 12px; color: #0969da; text-decoration: none; }
table { border-collapse: collapse; margin: 8px 0; }
th, td { border: 1px solid var(--line); padding: 3px 6px; vertical-align: top; text-align: left; }
thead th { background: #f6f8fa; }
table.verdicts td.value { font-family: monospace; font-size: 12px; }
table.verdicts td.why { font-size: 12px; color: #424a53; max-width: 420px; }
table.verdicts .eq { color: var(--na); font-size: 12px; white-space: nowrap; }
.small { font-size: 11px; }
details summary { cursor: pointer; }
.bottom-line { font-size: 1.15em; padding: .4em .7em; border-left: 6px solid #b00; background: #fbeeee; }
.bottom-line.holds { border-color: #080; background: #eef8ee; }
table.verdicts tr.fails td:first-child { border-left: 4px solid var(--bad); }
table.verdicts tr.holds td:first-child { border-left: 4px solid var(--ok); }
table.verdicts tr.not_covered td:first-child { border-left: 4px solid var(--na); }
.badge { display: inline-block; padding: 1px 8px; border-radius: 10px; color: #fff; font-weight: bold; font-size: 12px; white-space: nowrap; }
.badge.holds { background: var(--ok); }
.badge.fails { background: var(--bad); }
.badge.not_covered { background: var(--na); }
table.matrix td { font-family: monospace; font-size: 12px; text-align: right; border: none; padding: 1px 8px; }
table.matrix { border-left: 2px solid #57606a; border-right: 2px solid #57606a; }
table.params td:nth-child(3) { font-size: 12px; max-width: 520px; }
table.data td { font-family: monospace; font-size: 12px; }
table.data tr.bad td { background: #ffebe9; }
.assumption { color: #9a6700; }
.grid { display: flex; flex-wrap: wrap; gap: 24px; }
.absent { border: 1px dashed var(--na); padding: 8px 12px; color: var(--na); background: #f6f8fa; }
.big { font-size: 16px; }
figure { margin: 16px 0; break-inside: avoid; page-break-inside: avoid; }
figure svg { max-width: 100%; height: auto; display: block; border: 1px solid var(--line); }
figcaption { font-size: 12px; color: var(--na); }
@media print {
  body { max-width: none; padding: 0; font-size: 11px; }
  nav { display: none; }
  h2 { break-after: avoid; page-break-after: avoid; }
  table { break-inside: auto; }
  tr { break-inside: avoid; page-break-inside: avoid; }
  .badge { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
}
)";

}  // namespace

std::string html_escape(const std::string& t) {
  std::string out;
  out.reserve(t.size());
  for (char c : t) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string inline_svg(const std::string& svg, const std::string& prefix, const std::string& label) {
  std::string s = svg;
  // Drop the XML declaration and the DOCTYPE (not allowed inside HTML).
  for (const char* start : {"<?xml", "<!DOCTYPE"}) {
    const auto p = s.find(start);
    if (p == std::string::npos) continue;
    const auto e = s.find('>', p);
    if (e != std::string::npos) s.erase(p, e - p + 1);
  }
  // The root element: its width in points becomes the same number of CSS pixels and its
  // height goes (CSS scales it down to the page, the viewBox keeps the aspect ratio, and every
  // figure keeps one text size); a role and a label come.
  const auto tag = s.find("<svg");
  if (tag != std::string::npos) {
    const auto close = s.find('>', tag);
    std::string head = s.substr(tag, close - tag);
    if (const auto a = head.find("height=\""); a != std::string::npos) {
      const auto q = head.find('"', a + 8);
      if (q != std::string::npos) head.erase(a, q - a + 1);
    }
    if (const auto a = head.find("width=\""); a != std::string::npos) {
      const auto q = head.find('"', a + 7);
      if (q != std::string::npos) {
        std::string value = head.substr(a + 7, q - a - 7);
        if (value.size() > 2 && value.compare(value.size() - 2, 2, "pt") == 0) value.resize(value.size() - 2);
        head.replace(a, q - a + 1, "width=\"" + value + "\"");
      }
    }
    // The namespace declarations are implied for <svg> in HTML (and would be the report's only
    // "http" text): dropped.
    for (const char* attribute : {" xmlns:xlink=\"", " xmlns=\""}) {
      if (const auto a = head.find(attribute); a != std::string::npos) {
        const auto q = head.find('"', a + std::char_traits<char>::length(attribute));
        if (q != std::string::npos) head.erase(a, q - a + 1);
      }
    }
    head.insert(4, " role=\"img\" aria-label=\"" + html_escape(label) + "\"");
    s.replace(tag, close - tag, head);
  }
  // Ids are document-wide in HTML: prefix every id and every reference to one.
  auto prefix_after = [&](const std::string& marker) {
    std::string out;
    std::size_t from = 0;
    for (std::size_t p; (p = s.find(marker, from)) != std::string::npos; from = p + marker.size()) {
      out.append(s, from, p + marker.size() - from);
      out += prefix;
    }
    out.append(s, from, std::string::npos);
    s = std::move(out);
  };
  prefix_after(" id=\"");
  prefix_after("\tid=\"");
  prefix_after("url(#");
  prefix_after("href=\"#");
  const auto first = s.find_first_not_of(" \n\r\t");
  return first == std::string::npos ? s : s.substr(first);
}

std::vector<ReviewFigure> review_figures(const ReviewResult& r) {
  std::vector<ReviewFigure> out;
  const Scenario& s = r.configuration.scenario;
  if (r.envelope)
    for (auto& [name, svg] : envelope_figures(s, *r.envelope)) out.push_back({"figures/" + name, "envelope", std::move(svg)});
  if (r.monte_carlo)
    for (auto& [name, svg] : monte_carlo_figures(s, *r.monte_carlo))
      out.push_back({"figures/" + name, "monte_carlo", std::move(svg)});
  if (r.region)
    for (auto& [name, svg] : region_figures(s, *r.region)) out.push_back({"figures/" + name, "region", std::move(svg)});
  if (r.optimization)
    for (auto& [name, svg] : gain_optimization_figures(s, *r.optimization))
      out.push_back({"figures/optimize_" + name, "optimization", std::move(svg)});
  return out;
}

std::vector<std::pair<std::string, std::string>> review_data(const ReviewResult& r) {
  std::vector<std::pair<std::string, std::string>> out;
  std::string summary = "condition,status,guarantee,value_name,value\n";
  for (const ConditionVerdict& v : r.verdicts)
    summary += fmt::format("{},{},{},{},{}\n", to_string(v.condition), to_string(v.status), to_string(v.guarantee),
                           v.value_name, std::isfinite(v.value) ? fmt::format("{:.17g}", v.value) : std::string());
  out.emplace_back("data/summary.csv", summary);
  if (r.envelope) out.emplace_back("data/envelope.csv", envelope_csv(*r.envelope));
  if (r.design && !r.design->orderings.empty()) {
    std::string csv = "order,p_star,status\n";
    for (const OrderingResult& o : r.design->orderings) {
      std::string order;
      for (int i : o.order) {
        if (!order.empty()) order += ' ';
        order += std::to_string(i);
      }
      csv += fmt::format("{},{:.17g},{}\n", order, o.p_star.p_star, to_string(o.p_star.status));
    }
    out.emplace_back("data/orderings.csv", csv);
  }
  if (r.monte_carlo) {
    out.emplace_back("data/montecarlo_cases.csv", monte_carlo_cases_csv(*r.monte_carlo));
    const std::string bands = monte_carlo_bands_csv(*r.monte_carlo);
    if (!bands.empty()) out.emplace_back("data/montecarlo_bands.csv", bands);
    if (!r.monte_carlo->cases.empty() && r.monte_carlo->cases.front().simulation.series.samples() > 0)
      out.emplace_back("data/case_000.csv", time_series_csv(r.monte_carlo->cases.front().simulation.series));
  }
  if (r.region) out.emplace_back("data/region.csv", region_csv(*r.region));
  if (r.optimization) out.emplace_back("data/optimized_gains.toml", gains_toml(r.configuration.scenario, *r.optimization));
  return out;
}

std::string review_html(const ReviewResult& r, const json& cert, const std::vector<ReviewFigure>& figures) {
  const Scenario& s = r.configuration.scenario;
  const bool quick = r.plan.depth == ReviewDepth::Quick;
  std::string o = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  o += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  o += fmt::format("<title>Design review of {}</title>\n<style>{}</style>\n</head>\n<body>\n", h(s.name), kCss);
  o += fmt::format("<header>\n<h1>Design review of &lsquo;{}&rsquo;</h1>\n", h(s.name));
  o += fmt::format("<p class=\"meta\">{} &middot; sjacert {} (commit {}) &middot; {} &middot; {} review</p>\n",
                   h(s.description), h(text(at(cert, {"reproduction", "sjacert_version"}))),
                   h(text(at(cert, {"reproduction", "git_commit"}))), h(text(at(cert, {"environment", "date"}))),
                   quick ? "quick" : "full");
  if (quick)
    o += fmt::format("<p class=\"banner\" id=\"quick-banner\">Quick review: fewer envelope levels and samples, a "
                     "shorter design search, the configured Monte Carlo cases only, the attraction region at c = 1 alone "
                     "with {} basin direction(s), and a gain optimization of {} evaluations on {} training and {} "
                     "validation cases. Sign off on a full review.</p>\n",
                     r.plan.region.settings.directions, r.plan.optimization.budget,
                     r.plan.optimization.problem.train_cases, r.plan.optimization.problem.validate_cases);
  o += "<nav><a href=\"#summary\">summary</a><a href=\"#scenario\">scenario</a><a href=\"#point\">point</a>"
       "<a href=\"#box\">box</a><a href=\"#envelope\">envelope</a><a href=\"#design\">design</a>"
       "<a href=\"#montecarlo\">Monte Carlo</a><a href=\"#region\">region</a><a href=\"#optimization\">optimization</a>"
       "<a href=\"#identification\">identification</a><a href=\"#reproduction\">reproduction</a></nav>\n</header>\n";
  o += summary_section(cert);
  o += scenario_section(r, cert);
  o += point_section(cert);
  o += box_section(cert);
  o += envelope_section(cert, figures);
  o += design_section(cert);
  o += monte_carlo_section(cert, figures, quick);
  o += region_section(r, cert, figures);
  o += optimization_section(r, cert, figures);
  o += identification_section(cert);
  o += reproduction_section(cert);
  o += "</body>\n</html>\n";
  return o;
}

std::string review_text(const json& cert) {
  const json& counts = at(cert, {"counts"});
  const json& verdict = at(cert, {"verdict"});
  // The bottom line first: the verdict, the binding condition, the changes that would make it hold.
  std::string o = text(at(verdict, {"line"})) + "\n";
  for (const json& c : at(verdict, {"changes"})) o += "  change: " + text(c) + "\n";
  o += fmt::format("Design review of '{}' ({}): {} hold, {} fail, {} not covered ({})\n",
                   text(at(cert, {"scenario", "name"})), text(at(cert, {"review", "depth"})),
                   num(at(counts, {"holds"})), num(at(counts, {"fails"})), num(at(counts, {"not_covered"})),
                   kind_counts(verdict));
  // Columns: status, condition, guarantee, the deciding number (the widest of each column).
  std::size_t title_width = 0, guarantee_width = 0;
  for (const json& v : at(cert, {"summary"})) {
    title_width = std::max(title_width, text(at(v, {"title"})).size());
    guarantee_width = std::max(guarantee_width, text(at(v, {"guarantee"})).size());
  }
  for (const json& v : at(cert, {"summary"})) {
    const std::string status = text(at(v, {"status"}));
    o += fmt::format("  {:<11} {:<{}} {:<{}} {}\n",
                     status == "not_covered" ? "not covered" : status == "fails" ? "FAILS" : "holds",
                     text(at(v, {"title"})), title_width, text(at(v, {"guarantee"})), guarantee_width,
                     text(at(v, {"value_text"})));
  }
  return o;
}

}  // namespace sjacert
