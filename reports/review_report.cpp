#include "reports/review_report.hpp"

#include <cmath>
#include <optional>
#include <span>

#include <fmt/format.h>

#include "reports/certificate.hpp"
#include "reports/envelope_report.hpp"
#include "reports/falsification_report.hpp"
#include "reports/gain_optimization_report.hpp"
#include "reports/region_report.hpp"
#include "reports/review_html_parts.hpp"
#include "reports/simulation_figures.hpp"
#include "reports/simulation_report.hpp"

namespace sjacert {

namespace {

using nlohmann::json;
using namespace review_parts;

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

namespace {

std::vector<ReviewFigure> review_figures(const ReviewResult& r, const MonteCarloFigureStream* mc) {
  std::vector<ReviewFigure> out;
  const Scenario& s = r.configuration.scenario;
  if (r.envelope)
    for (auto& [name, svg] : envelope_figures(s, *r.envelope)) out.push_back({"figures/" + name, "envelope", std::move(svg)});
  if (mc)
    for (auto& [name, svg] : mc->figures(r.monte_carlo->simulation.horizon))
      out.push_back({"figures/" + name, "monte_carlo", std::move(svg)});
  if (r.region)
    for (auto& [name, svg] : region_figures(s, *r.region)) out.push_back({"figures/" + name, "region", std::move(svg)});
  if (r.optimization)
    for (auto& [name, svg] : gain_optimization_figures(s, *r.optimization))
      out.push_back({"figures/optimize_" + name, "optimization", std::move(svg)});
  // The worst case found by search: its error norm over time (the figure of `sjacert falsify --out`).
  if (r.robustness)
    for (auto& [name, svg] : simulation_figures(r.robustness->falsification.worst, r.robustness->falsification.worst_run))
      if (name == "fig4_error_norm.svg")
        out.push_back({"figures/falsify_worst_error_norm.svg", "robustness", std::move(svg)});
  return out;
}

std::vector<std::pair<std::string, std::string>> review_data(const ReviewResult& r, const MonteCarloFigureStream* mc,
                                                             const TimeSeries* first_case) {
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
      if (o.proven) csv += fmt::format("{},{:.17g},{}\n", order, o.p_star.p_star, to_string(o.p_star.status));
      else csv += fmt::format("{},,not_proven (p* < {:.17g})\n", order, o.p_star_bound);
    }
    out.emplace_back("data/orderings.csv", csv);
  }
  if (r.monte_carlo) {
    out.emplace_back("data/montecarlo_cases.csv", monte_carlo_cases_csv(*r.monte_carlo));
    const std::string bands = mc->bands_csv();
    if (!bands.empty()) out.emplace_back("data/montecarlo_bands.csv", bands);
    if (first_case && first_case->samples() > 0) out.emplace_back("data/case_000.csv", time_series_csv(*first_case));
  }
  if (r.region) out.emplace_back("data/region.csv", region_csv(*r.region));
  if (r.optimization) out.emplace_back("data/optimized_gains.toml", gains_toml(r.configuration.scenario, *r.optimization));
  if (r.robustness)
    out.emplace_back(kReviewFalsifyLayer, falsify_worst_layer(r.configuration.scenario, r.robustness->falsification));
  return out;
}

}  // namespace

ReviewMonteCarloStream::ReviewMonteCarloStream(const Scenario& scenario, int threads)
    : figures_(std::make_unique<MonteCarloFigureStream>(scenario)), threads_(threads) {}

ReviewMonteCarloStream::~ReviewMonteCarloStream() = default;

std::function<void(std::span<const MonteCarloCase>)> ReviewMonteCarloStream::sink() {
  return [this](std::span<const MonteCarloCase> slice) {
    figures_->add(slice, threads_);
    for (const MonteCarloCase& c : slice)
      if (c.index == 0) first_case_ = c.simulation.series;
  };
}

ReviewOutputs review_outputs(const ReviewResult& r, const ReviewMonteCarloStream* streamed) {
  // The Monte Carlo figures and their band table from one pass over the cases: the pass made
  // during the run, or one over the series the result holds.
  std::optional<MonteCarloFigureStream> own;
  const MonteCarloFigureStream* mc = nullptr;
  const TimeSeries* first_case = nullptr;
  if (r.monte_carlo && streamed) {
    mc = &streamed->figures();
    first_case = streamed->first_case();
  } else if (r.monte_carlo) {
    own.emplace(r.configuration.scenario);
    own->add(std::span(r.monte_carlo->cases), 0);
    mc = &*own;
    for (const MonteCarloCase& c : r.monte_carlo->cases)
      if (c.index == 0) first_case = &c.simulation.series;
  }
  ReviewOutputs o;
  o.figures = review_figures(r, mc);
  o.data = review_data(r, mc, first_case);
  return o;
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
                     "with {} basin direction(s), a gain optimization of {} evaluations on {} training and {} "
                     "validation cases, and a search for the worst case of {} simulations. Sign off on a full "
                     "review.</p>\n",
                     r.plan.region.settings.directions, r.plan.optimization.budget,
                     r.plan.optimization.problem.train_cases, r.plan.optimization.problem.validate_cases,
                     r.plan.falsification.budget);
  o += "<nav><a href=\"#summary\">summary</a><a href=\"#scenario\">scenario</a><a href=\"#point\">point</a>"
       "<a href=\"#box\">box</a><a href=\"#envelope\">envelope</a><a href=\"#design\">design</a>"
       "<a href=\"#montecarlo\">Monte Carlo</a><a href=\"#region\">region</a><a href=\"#optimization\">optimization</a>"
       "<a href=\"#robustness\">robustness</a><a href=\"#identification\">identification</a><a href=\"#reproduction\">reproduction</a></nav>\n</header>\n";
  o += summary_section(cert);
  o += scenario_section(r, cert);
  o += point_section(cert);
  o += box_section(cert);
  o += envelope_section(cert, figures);
  o += design_section(cert);
  o += monte_carlo_section(cert, figures, quick);
  o += region_section(r, cert, figures);
  o += optimization_section(r, cert, figures);
  o += robustness_section(r, cert, figures);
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
                   format_json_value(at(counts, {"holds"})), format_json_value(at(counts, {"fails"})),
                   format_json_value(at(counts, {"not_covered"})), kind_counts(verdict));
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
