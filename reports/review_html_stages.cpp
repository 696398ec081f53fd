// The review report's sections on the region, optimization and identification stages and on
// reproduction (reports/review_html_parts.hpp).
#include "reports/review_html_parts.hpp"

#include <fmt/format.h>

#include "reports/certificate.hpp"
#include "reports/falsification_report.hpp"
#include "reports/gain_optimization_report.hpp"
#include "reports/margins_report.hpp"
#include "reports/region_report.hpp"
#include "reports/robustness_report.hpp"

namespace sjacert::review_parts {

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
       "<th>basin min at &theta;&#770;</th><th>basin min at the box's worst point</th><th>basin / R</th>"
       "<th>guard first clips at</th><th>peak |u| [deg]</th></tr></thead><tbody>\n";
  auto radius = [](const json& value, const json& status) {
    return value.is_number() ? hnum(value) : "<span class=\"na\">" + h(text(status)) + "</span>";
  };
  // The conservatism: the simulated basin over the certified radius (W when it certifies, else
  // (46)); ">=" when the basin search reached its limit.
  auto conservatism = [](const json& p) {
    const json& w = at(p, {"conservatism_W"});
    const json& ratio = w.is_number() ? w : at(p, {"conservatism_paper"});
    if (!ratio.is_number()) return std::string("<span class=\"na\">-</span>");
    return (at(p, {"conservatism_lower_bound"}) == true ? std::string("&ge; ") : std::string()) + hnum(ratio, 3);
  };
  auto clip = [](const json& p) {
    const json& c = at(p, {"guard_clip"});
    if (!c.is_object()) return std::string("<span class=\"na\">-</span>");
    if (at(c, {"none_up_to_limit"}) == true) return std::string("none up to the search limit");
    return hnum(at(c, {"min_radius"}), 4);
  };
  for (const json& p : at(g, {"points"})) {
    o += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                     "<td>{}</td><td>{}</td></tr>\n",
                     hnum(at(p, {"scale"})), radius(at(p, {"certified_radius"}), at(p, {"certified", "paper", "status"})),
                     radius(at(p, {"certified_radius_W"}), at(p, {"certified", "W", "status"})),
                     radius(at(p, {"box", "paper", "radius"}), at(p, {"box", "paper", "status"})),
                     radius(at(p, {"box", "W", "radius"}), at(p, {"box", "W", "status"})),
                     radius(at(p, {"basin_min"}), at(p, {"basin_status"})),
                     radius(at(p, {"basin_worst_min"}), at(p, {"basin_status"})), conservatism(p), clip(p),
                     hnum(at(p, {"peak_u"}), 4));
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
    row(fmt::format("{} cost ({} cases, seed {})", label, format_json_value(at(g, {set, "cases"})), format_json_value(at(g, {set, "seed"}))),
        hnum(at(g, {set, "start", "cost"}), 5), hnum(at(g, {set, "best", "cost"}), 5));
  o += "</tbody></table>\n";
  o += fmt::format("<p class=\"muted\">best gains: {}; costs: sampled (case k of a set draws stream (seed, k)).</p>\n",
                   h(text(at(g, {"best", "guarantee"}))));
  o += figures_html(figures, "optimization");
  o += text_block(fmt::format("as `{}` prints it", text(at(plan, {"command"}))),
                  gain_optimization_text(r.configuration.scenario, *r.optimization));
  return o + "</section>\n";
}

namespace {

/// The worst case found by search (`sjacert falsify`): what was searched, the worst case, its
/// replay and trajectory.
std::string falsification_part(const ReviewResult& r, const json& cert, const std::vector<ReviewFigure>& figures) {
  const json& f = at(cert, {"results", "robustness", "falsification"});
  const json& plan = at(cert, {"review", "plan", "robustness", "falsification"});
  std::string o = "<div class=\"robustness-part\" id=\"robustness-falsification\">\n<h3>The worst case found by "
                  "search</h3>\n";
  o += verdict_line(cert, "falsification");
  o += fmt::format("<p>{} <span class=\"muted\">({}; {} of {} simulations, seed {})</span></p>\n",
                   h(text(at(f, {"message"}))), h(text(at(f, {"search_status"}))), hnum(at(f, {"simulations"})),
                   hnum(at(plan, {"budget"})), hnum(at(f, {"seed"})));
  o += "<table class=\"kv\">\n";
  auto row = [&](const std::string& k, const std::string& v) { o += "<tr><th>" + k + "</th><td>" + v + "</td></tr>\n"; };
  row(h("worst " + text(at(f, {"measure"}))), hnum(at(f, {"worst", "value"})));
  row("configured scenario", hnum(at(f, {"nominal_value"})));
  row("worst case", h(text(at(f, {"worst", "status"}))) + (at(f, {"worst", "converged"}) == true ? ", converges"
                                                                                                : ", does not converge"));
  row("&theta;<sub>1</sub> of the worst case", vector_html(at(f, {"worst", "theta1"}), 5));
  row("&theta;<sub>2</sub> of the worst case", vector_html(at(f, {"worst", "theta2"}), 5));
  row("replay", "<code>" + h(text(at(f, {"worst", "replay"}))) + "</code>");
  row("guarantee", h(text(at(f, {"guarantee"}))));
  o += "</table>\n";
  o += "<table class=\"data\"><thead><tr><th>searched</th><th>lower</th><th>upper</th><th>worst case</th></tr></thead>"
       "<tbody>\n";
  for (const json& v : at(f, {"searched", "parameters"}))
    o += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", h(text(at(v, {"name"}))),
                     hnum(at(v, {"lower"}), 5), hnum(at(v, {"upper"}), 5), hnum(at(v, {"value"}), 6));
  o += "</tbody></table>\n";
  o += figures_html(figures, "robustness");
  o += text_block(fmt::format("as `{}` prints it", text(at(plan, {"command"}))),
                  falsify_text(r.configuration.scenario, r.plan.falsification, r.robustness->falsification,
                               text(at(f, {"worst", "replay"}))));
  return o + "</div>\n";
}

/// The classical margins of the linear part (`sjacert margins`): the worst over the points, then
/// θ̂ and every unstable point; the full table as the command prints it.
std::string margins_part(const ReviewResult& r, const json& cert) {
  const json& g = at(cert, {"results", "robustness", "margins"});
  const json& plan = at(cert, {"review", "plan", "robustness", "margins"});
  std::string o = "<div class=\"robustness-part\" id=\"robustness-margins\">\n<h3>Classical margins of the linear "
                  "part</h3>\n";
  o += verdict_line(cert, "loop_margins");
  o += "<p>" + h(text(at(g, {"message"}))) + "</p>\n";
  o += "<table class=\"data\"><thead><tr><th>point</th><th>stable</th><th>max Re &lambda;</th><th>gain margins (below / above 1)</th>"
       "<th>phase margin [deg]</th><th>delay margin [s]</th><th>disk margin</th></tr></thead><tbody>\n";
  // null: no crossing, "none" as `sjacert margins` prints it (an unbounded margin, or no lower gain margin).
  auto margin = [](const json& v) { return v.is_null() ? std::string("none") : hnum(v, 4); };
  auto margins_row = [&](const std::string& name, const json& stable, const json& abscissa, const json& worst) {
    o += fmt::format("<tr{}><td>{}</td><td>{}</td><td>{}</td><td>{} / {}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     stable == false ? " class=\"bad\"" : "", name, stable.is_boolean() ? (stable == true ? "yes" : "no") : "",
                     abscissa.is_number() ? hnum(abscissa, 4) : "", margin(at(worst, {"gain_margin_lower"})),
                     margin(at(worst, {"gain_margin_upper"})), margin(at(worst, {"phase_margin_deg"})),
                     margin(at(worst, {"delay_margin"})), margin(at(worst, {"disk_margin"})));
  };
  margins_row(fmt::format("worst of {} points", at(g, {"points"}).size()), json(), json(), at(g, {"worst"}));
  for (const json& p : at(g, {"points"})) {
    if (text(at(p, {"name"})) != "theta_hat" && at(p, {"stable"}) != false) continue;
    // The point's worst channel: the smallest margins of its channels (the disk margin is the
    // multivariable one of the point).
    json worst = {{"disk_margin", at(p, {"disk_margin"})}};
    for (const char* key : {"gain_margin_lower", "gain_margin_upper", "phase_margin_deg", "delay_margin"}) {
      json best;
      for (const json& c : at(p, {"channels"})) {
        const json& v = at(c, {key});
        if (!v.is_number()) continue;
        const bool lower = std::string(key) == "gain_margin_lower";
        if (best.is_null() || (lower ? v.get<double>() > best.get<double>() : v.get<double>() < best.get<double>())) best = v;
      }
      worst[key] = best;
    }
    margins_row(h(pretty(text(at(p, {"name"})))), at(p, {"stable"}), at(p, {"spectral_abscissa"}), worst);
  }
  o += "</tbody></table>\n";
  o += "<p class=\"muted\">" + h(text(at(g, {"guarantee"}))) + "</p>\n";
  o += text_block(fmt::format("as `{}` prints it", text(at(plan, {"command"}))),
                  margins_text(r.configuration.scenario, r.robustness->margins));
  return o + "</div>\n";
}

/// The flight computer (`sjacert robustness`): the largest sample period and delay at which
/// every case of a small Monte Carlo set converges, and the probes that found them.
std::string sampled_data_part(const ReviewResult& r, const json& cert) {
  const json& d = at(cert, {"results", "robustness", "sampled_data"});
  const json& plan = at(cert, {"review", "plan", "robustness", "sampled_data"});
  std::string o = "<div class=\"robustness-part\" id=\"robustness-sampled-data\">\n<h3>The flight computer: sample "
                  "period and delay</h3>\n";
  o += verdict_line(cert, "sampled_data");
  o += "<table class=\"kv\">\n";
  auto row = [&](const std::string& k, const std::string& v) { o += "<tr><th>" + k + "</th><td>" + v + "</td></tr>\n"; };
  auto search = [&](const json& s) {
    if (at(s, {"largest_passing"}).is_null()) return std::string("none: some case fails even at 0");
    if (at(s, {"smallest_failing"}).is_null())
      return "at least " + hnum(at(s, {"largest_passing"}), 4) + " s (the search limit)";
    return hnum(at(s, {"largest_passing"}), 4) + " s (a case fails at " + hnum(at(s, {"smallest_failing"}), 4) + " s)";
  };
  row("configured", fmt::format("sample period {} s, delay {} s: {} of {} cases converge",
                                hnum(at(d, {"configured", "sample_period"})), hnum(at(d, {"configured", "delay"})),
                                hnum(at(d, {"configured", "converged"})), hnum(at(d, {"configured", "cases"}))));
  row("largest sample period", search(at(d, {"sample_period"})));
  row("largest delay", search(at(d, {"delay"})));
  row("guarantee", h(text(at(d, {"guarantee"}))));
  o += "</table>\n";
  o += text_block(fmt::format("as `{}` prints it", text(at(plan, {"command"}))),
                  robustness_text(r.configuration.scenario, r.robustness->sampled_data));
  return o + "</div>\n";
}

}  // namespace

std::string robustness_section(const ReviewResult& r, const json& cert, const std::vector<ReviewFigure>& figures) {
  const json& g = at(cert, {"results", "robustness"});
  std::string o = "<section id=\"robustness\">\n<h2>10. Robustness</h2>\n";
  if (!present(g) || !r.robustness) return o + absent_section(g) + "</section>\n";
  o += "<p>What a flight computer's implementer asks beyond the proof, each part with its own guarantee: the worst "
       "case a search finds (it finds cases and proves nothing), the classical margins of the loop's linear "
       "part, and the largest sample period and delay of a flight computer running the controller.</p>\n";
  // One sub-block per part of the stage, in order.
  o += falsification_part(r, cert, figures);
  o += margins_part(r, cert);
  o += sampled_data_part(r, cert);
  return o + "</section>\n";
}

std::string identification_section(const json& cert) {
  const json& r = at(cert, {"results", "identification"});
  std::string o = "<section id=\"identification\">\n<h2>11. SJA parameter identification</h2>\n";
  if (!present(r)) return o + absent_section(r) + "</section>\n";
  return o + "<pre>" + h(r.dump(2)) + "</pre>\n</section>\n";
}

std::string reproduction_section(const json& cert) {
  const json& r = at(cert, {"reproduction"});
  const json& env = at(cert, {"environment"});
  std::string o = "<section id=\"reproduction\">\n<h2>12. Reproduction</h2>\n<table class=\"kv\">\n";
  auto row = [&](const std::string& k, const std::string& v) { o += "<tr><th>" + k + "</th><td>" + v + "</td></tr>\n"; };
  row("command", "<code>" + h(text(at(r, {"command"}))) + "</code>");
  row("check it", "<code>sjacert review --verify certificate.json</code> (recomputes everything from the embedded "
                  "scenario; exit 0 when every number reproduces)");
  row("sjacert", h(text(at(r, {"sjacert_version"}))) + ", commit <code>" + h(text(at(r, {"git_commit"}))) + "</code>");
  std::string seeds;
  for (auto it = at(r, {"seeds"}).begin(); it != at(r, {"seeds"}).end(); ++it)
    seeds += (seeds.empty() ? "" : ", ") + it.key() + " " + format_json_value(it.value());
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
    times += (times.empty() ? "" : ", ") + it.key() + " " + format_json_value(it.value(), 3) + " s";
  row("run times", h(times));
  const json& v = at(cert, {"verification"});
  row("what --verify compares", h("bit for bit: " + text(at(v, {"exact"})) + "; within a tolerance: " +
                                  text(at(v, {"tolerance"})) + "; " + text(at(v, {"reported"}))));
  return o + "</table>\n</section>\n";
}
}  // namespace sjacert::review_parts
