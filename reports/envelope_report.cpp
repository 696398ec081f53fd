#include "reports/envelope_report.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "analysis/certificate/certification.hpp"
#include "reports/json_util.hpp"
#include "reports/number_format.hpp"
#include "reports/simulation_report.hpp"
#include "reports/plot.hpp"
#include "reports/state_order_report.hpp"

namespace sjacert {

namespace {

std::string order_text(const std::vector<int>& order) { return fmt::format("{}", fmt::join(order, ",")); }

const char* verdict(const BoxWorstCase& w) {
  if (w.method == BoxMethod::Verified) return w.holds ? "PROVEN" : w.counterexample ? "REFUTED" : "undecided";
  return w.holds ? "holds at evaluated points" : "fails at a point";
}

std::string p_star_line(const char* name, const PStarResult& p) {
  switch (p.status) {
    case PStarStatus::FailsAtNominal:
      return fmt::format("{}: none (fails at p = 0: {})", name, p.message);
    case PStarStatus::BeyondMaximum:
      return fmt::format("{} >= {:.6f} (proven up to the search limit)", name, p.p_star);
    case PStarStatus::Bracketed:
      return fmt::format("{} = {:.6f}  (proven; {} at p = {:.6f} by {}; bisection tolerance {}; {} rigorous tests){}",
                         name, p.p_star,
                         p.p_fail_refuted ? "refuted" : p.p_fail_budget_exhausted ? "BOX BUDGET RAN OUT" : "undecided",
                         p.p_fail, to_string(p.failing), p.tolerance, p.tests,
                         p.p_fail_budget_exhausted ? "; a lower bound only: a larger box budget may raise it" : "");
  }
  return "";
}

/// The verified entry of a list of worst cases, or null when the verified method was not run.
const BoxWorstCase* verified_entry(const std::vector<BoxWorstCase>& list) {
  for (const BoxWorstCase& w : list)
    if (w.method == BoxMethod::Verified) return &w;
  return nullptr;
}

/// The conditions of Theorem 1 in order, with their verified entries (null: not analysed).
std::vector<std::pair<std::string_view, const BoxWorstCase*>> theorem_conditions(const BoxAnalysis& a) {
  return {{"minors (20)", verified_entry(a.minors)},
          {"dominance (21)", verified_entry(a.epsilon)},
          {"beta (33)", verified_entry(a.beta)},
          {"(46)", verified_entry(a.ks)}};
}

}  // namespace

std::string_view box_verdict(const BoxAnalysis& a) {
  if (a.certified) return "certified";
  if (!a.controller_sign_ok) return "not_certified";
  for (const auto& [name, w] : theorem_conditions(a))
    if (w && !w->holds && w->counterexample) return "not_certified";
  return "undecided";
}

std::string box_verdict_line(const BoxAnalysis& a) {
  std::vector<std::string> proven, refuted, open;
  for (const auto& [name, w] : theorem_conditions(a)) {
    if (!w) open.push_back(std::string(name) + " not analysed");
    else if (w->holds) proven.push_back(std::string(name));
    else if (w->counterexample) refuted.push_back(std::string(name));
    else open.push_back(std::string(name) + " undecided");
  }
  const std::string_view v = box_verdict(a);
  std::string line = v == "certified" ? "CERTIFIED over the whole box" : v == "not_certified" ? "NOT CERTIFIED over the box"
                                                                                           : "UNDECIDED over the box";
  std::vector<std::string> parts;
  if (!proven.empty()) parts.push_back(fmt::format("proven: {}", fmt::join(proven, ", ")));
  if (!refuted.empty()) parts.push_back(fmt::format("refuted: {}", fmt::join(refuted, ", ")));
  if (!open.empty()) parts.push_back(fmt::format("{}", fmt::join(open, ", ")));
  line += " (" + fmt::format("{}", fmt::join(parts, "; ")) + ")";
  if (!a.certified && a.certified_with_W) line += "; every condition holds with W > 0 in place of (46)";
  if (!a.controller_sign_ok) line += std::string("; ") + std::string(kPaperSignMessage);
  return line;
}

nlohmann::json p_star_json(const PStarResult& p) {
  nlohmann::json j;
  j["condition"] = to_string(p.condition);
  j["status"] = to_string(p.status);
  j["p_star"] = p.status == PStarStatus::FailsAtNominal ? nlohmann::json(nullptr) : nlohmann::json(p.p_star);
  j["p_fail"] = p.status == PStarStatus::BeyondMaximum ? nlohmann::json(nullptr) : nlohmann::json(p.p_fail);
  j["p_fail_refuted"] = p.p_fail_refuted;
  j["p_fail_budget_exhausted"] = p.p_fail_budget_exhausted;
  j["failing"] = p.failing;
  j["counterexample_lambda"] = p.counterexample.size() ? to_json(p.counterexample) : nlohmann::json(nullptr);
  j["tolerance"] = p.tolerance;
  j["tests"] = p.tests;
  j["boxes"] = p.boxes;
  j["guarantee"] = "verified (interval branch and bound at every bisection step)";
  j["message"] = p.message;
  return j;
}

nlohmann::json worst_case_json(const Scenario& s, const BoxWorstCase& w) {
  nlohmann::json j;
  j["name"] = condition_name(w.quantity);
  j["quantity"] = to_string(w.quantity);
  j["method"] = to_string(w.method);
  j["guarantee"] = w.guarantee;
  j["worst"] = number_or_null(w.worst);
  j["worst_text"] = format_number(w.worst);
  j["attained"] = number_or_null(w.attained);
  nlohmann::json at;
  if (w.at.size() == s.m()) {
    at["lambda"] = to_json(w.at);
    at["theta1"] = to_json(Eigen::VectorXd(w.at.cwiseProduct(s.theta_hat.theta1)));
  }
  j["at"] = at;
  // "verified" means proven over the whole box; corners and optimized prove nothing.
  j["verified"] = w.method == BoxMethod::Verified && w.holds;
  j["holds"] = w.holds;
  j["counterexample"] = w.counterexample;
  j["undecided"] = w.undecided;
  j["evaluations"] = w.evaluations;
  j["message"] = w.message;
  return j;
}

nlohmann::json certify_json(const Scenario& s, const CertifyReport& r) {
  nlohmann::json j;
  j["scenario"] = s.name;
  j["deviation"] = r.analysis.box.p;
  j["box"] = {{"lambda_lo", to_json(r.analysis.box.lambda_lo)}, {"lambda_hi", to_json(r.analysis.box.lambda_hi)},
              {"source", r.box_source}};
  nlohmann::json conds = nlohmann::json::array();
  for (const auto* list : {&r.analysis.minors, &r.analysis.epsilon, &r.analysis.beta, &r.analysis.ks, &r.analysis.W})
    for (const BoxWorstCase& w : *list) conds.push_back(worst_case_json(s, w));
  j["conditions"] = conds;
  j["beta_given"] = r.analysis.beta_given;
  j["beta_given_meaning"] = "min_i beta_ii: (33) must hold for every diagonal entry";
  j["p_star"] = r.p_star.status == PStarStatus::FailsAtNominal ? nlohmann::json(nullptr) : nlohmann::json(r.p_star.p_star);
  j["p_star_beta"] =
      r.p_star_beta.status == PStarStatus::FailsAtNominal ? nlohmann::json(nullptr) : nlohmann::json(r.p_star_beta.p_star);
  j["p_star_certificate"] = r.p_star_certificate.status == PStarStatus::FailsAtNominal
                              ? nlohmann::json(nullptr)
                              : nlohmann::json(r.p_star_certificate.p_star);
  j["p_star_detail"] = p_star_json(r.p_star);
  j["p_star_beta_detail"] = p_star_json(r.p_star_beta);
  j["p_star_certificate_detail"] = p_star_json(r.p_star_certificate);
  j["verdict"] = box_verdict(r.analysis);
  j["verdict_line"] = box_verdict_line(r.analysis);
  j["certified"] = r.analysis.certified;
  j["certified_with_W"] = r.analysis.certified_with_W;
  j["controller_sign_ok"] = r.analysis.controller_sign_ok;
  j["verified"] = {{"minors", r.analysis.verified_minors}, {"dominance", r.analysis.verified_dominance},
                   {"beta", r.analysis.verified_beta},     {"ks", r.analysis.verified_ks},
                   {"W", r.analysis.verified_W}};
  j["disturbance_time_samples"] = r.disturbance_samples;
  j["message"] = r.analysis.message;
  add_state_order(j, s);
  return j;
}

std::string certify_text(const Scenario& s, const CertifyReport& r) {
  std::string out;
  const ParameterBox& b = r.analysis.box;
  const bool symmetric = ((1.0 - b.lambda_lo.array()) - (b.lambda_hi.array() - 1.0)).abs().maxCoeff() < 1e-12 &&
                         (b.lambda_hi.array() == b.lambda_hi(0)).all();
  if (symmetric)
    out += fmt::format("Box certification of '{}' at deviation p = {:.4g} (theta1*/theta1_hat in [1-p, 1+p] per array)\n",
                       s.name, b.p);
  else
    out += fmt::format("Box certification of '{}' over theta1*/theta1_hat in [{}] .. [{}] per array (largest deviation {:.4g})\n",
                       s.name, fmt::join(std::vector<double>(b.lambda_lo.data(), b.lambda_lo.data() + b.lambda_lo.size()), ", "),
                       fmt::join(std::vector<double>(b.lambda_hi.data(), b.lambda_hi.data() + b.lambda_hi.size()), ", "), b.p);
  out += fmt::format("box from: {}\n", r.box_source);
  out += state_order_line(s) + "\n";
  out += fmt::format("{:<18} {:<10} {:>14} {:>14}  {:<26} {}\n", "quantity", "method", "worst", "attained", "verdict",
                     "guarantee");
  for (const auto* list : {&r.analysis.minors, &r.analysis.epsilon, &r.analysis.beta, &r.analysis.ks, &r.analysis.W})
    for (const BoxWorstCase& w : *list)
      out += fmt::format("{:<18} {:<10} {:>14} {:>14}  {:<26} {}\n", to_string(w.quantity), to_string(w.method),
                         format_number(w.worst), format_number(w.attained), verdict(w), w.guarantee);
  if (!r.analysis.corners_skipped.empty()) out += "(" + r.analysis.corners_skipped + ")\n";
  out += "\nworst = proven bound for 'verified' (lower for minors, epsilon and the k_s margins, upper for "
         "beta_required), the worst value found otherwise; ks_margin = lambda0 - rho2^2/(4 lambda_min(k_s)) of "
         "(46), w_min_eig = lambda_min(W), both at the configured k_s.\n";
  out += fmt::format("beta condition: beta_min = min_i beta_ii = {} must exceed beta_required (33); zeta from {} "
                     "time samples of N_d with a proven interpolation bound and tail.\n",
                     format_number(r.analysis.beta_given), r.disturbance_samples);
  for (const auto* list : {&r.analysis.minors, &r.analysis.epsilon, &r.analysis.beta, &r.analysis.ks, &r.analysis.W})
    for (const BoxWorstCase& w : *list)
      if (w.method == BoxMethod::Verified && w.counterexample && w.at.size())
        out += fmt::format("counterexample ({}): lambda = [{}]\n", condition_name(w.quantity),
                           fmt::join(std::vector<double>(w.at.data(), w.at.data() + w.at.size()), ", "));
  out += "\n" + p_star_line("p*   (minors and epsilon > 0)", r.p_star) + "\n";
  out += p_star_line("p*_beta (beta bound (33))", r.p_star_beta) + "\n";
  out += p_star_line("p*_cert (every condition, (46) at the configured k_s)", r.p_star_certificate) + "\n";
  out += fmt::format("\nverdict: {}\n", box_verdict_line(r.analysis));
  out += "  note: the certificate rests on Lemma 2 as stated; its appendix proof is complete for T = I only "
         "(docs/paper-notes.md §5.7)\n";
  return out;
}

nlohmann::json envelope_json(const Scenario& s, const EnvelopeResult& r) {
  nlohmann::json j;
  j["scenario"] = s.name;
  j["seed"] = r.seed;
  j["threads"] = r.threads_used;
  j["preset_deviation"] = r.preset_deviation;
  j["beta_given"] = r.beta_given;
  j["disturbance_time_samples"] = r.disturbance_samples;
  add_state_order(j, s);
  nlohmann::json levels = nlohmann::json::array();
  for (const EnvelopeLevel& l : r.levels) {
    nlohmann::json v;
    v["p"] = l.p;
    auto wc = [&](const std::optional<BoxWorstCase>& w) { return w ? worst_case_json(s, *w) : nlohmann::json(nullptr); };
    v["minors_corners"] = wc(l.minors_corners);
    v["minors_verified"] = l.minors_verified;
    v["minors_verified_bound"] = number_or_null(l.minors_verified_bound);
    v["epsilon_corners"] = wc(l.epsilon_corners);
    v["epsilon_verified"] = wc(l.epsilon_verified);
    v["beta_corners"] = wc(l.beta_corners);
    v["beta_verified"] = wc(l.beta_verified);
    auto fraction = [&](double f) { return l.samples > 0 ? nlohmann::json(f) : nlohmann::json(nullptr); };
    v["sampled"] = {{"samples", l.samples},
                    {"seed", r.seed},
                    {"fraction_minors", fraction(l.fraction_minors)},
                    {"fraction_dominance", fraction(l.fraction_dominance)},
                    {"fraction_beta", fraction(l.fraction_beta)},
                    {"min_epsilon", number_or_null(l.sampled_min_epsilon)},
                    {"max_beta_required", number_or_null(l.sampled_max_beta)},
                    {"guarantee", fmt::format("sampled ({} uniform samples, seed {})", l.samples, r.seed)}};
    if (l.simulated > 0)
      v["simulation"] = {{"cases", l.simulated},
                         {"converged", l.simulated_converged},
                         {"fraction_converged", l.fraction_converged},
                         {"limits", limits_json(l.limits)},
                         {"guarantee", fmt::format("sampled ({} Monte Carlo simulations, seed {})", l.simulated, r.seed)}};
    levels.push_back(v);
  }
  j["levels"] = levels;
  j["p_star"] = r.p_star ? p_star_json(*r.p_star) : nlohmann::json(nullptr);
  j["p_star_beta"] = r.p_star_beta ? p_star_json(*r.p_star_beta) : nlohmann::json(nullptr);
  j["message"] = r.message;
  return j;
}

std::string envelope_text(const Scenario& s, const EnvelopeResult& r) {
  std::string out = fmt::format("Uncertainty envelope of '{}' ({}, {} threads).\n", s.name, r.message, r.threads_used);
  out += state_order_line(s);
  out += "columns: eps C = worst epsilon at the corners (estimate), eps V = proven lower bound (verified), "
         "beta V = proven upper bound of beta_required (verified over the box and in time), "
         "f_* = sampled fractions";
  const bool sim = !r.levels.empty() && r.levels.front().simulated > 0;
  out += sim ? ", f_sim = converged simulations.\n\n" : ".\n\n";
  out += fmt::format("{:>6} {:>11} {:>11} {:>11} {:>12} {:>12} {:>8} {:>8} {:>8}{}\n", "p", "minor V", "eps C", "eps V",
                     "beta C", "beta V", "f_minor", "f_eps", "f_beta", sim ? "    f_sim" : "");
  for (const EnvelopeLevel& l : r.levels) {
    // A fraction of zero samples is not a number.
    auto fraction = [&](double f) { return l.samples > 0 ? fmt::format("{:.4f}", f) : std::string("n/a"); };
    out += fmt::format("{:>6.3f} {:>11} {:>11} {:>11} {:>12} {:>12} {:>8} {:>8} {:>8}", l.p,
                       format_number(l.minors_verified_bound), l.epsilon_corners ? format_number(l.epsilon_corners->worst) : "-",
                       l.epsilon_verified ? format_number(l.epsilon_verified->worst) : "-",
                       l.beta_corners ? format_number(l.beta_corners->worst) : "-",
                       l.beta_verified ? format_number(l.beta_verified->worst) : "-", fraction(l.fraction_minors),
                       fraction(l.fraction_dominance), fraction(l.fraction_beta));
    if (sim) out += fmt::format(" {:>8.3f}", l.fraction_converged);
    out += "\n";
  }
  for (const EnvelopeLevel& l : r.levels)
    if (l.simulated > 0 && l.limits.status != LimitsStatus::NotSet)
      out += fmt::format("physical limits at p = {:.3f}: {}\n", l.p, l.limits.message);
  out += fmt::format("\nsampled: {} uniform samples per level, seed {}; beta_min = {}; preset box p = {}\n",
                     r.levels.empty() ? 0 : r.levels.front().samples, r.seed, format_number(r.beta_given), format_number(r.preset_deviation));
  if (r.p_star) out += p_star_line("p*", *r.p_star) + "\n";
  if (r.p_star_beta) out += p_star_line("p*_beta", *r.p_star_beta) + "\n";
  return out;
}

std::string envelope_csv(const EnvelopeResult& r) {
  std::string out =
      "p,minors_verified_bound,epsilon_corners,epsilon_verified,beta_corners,beta_verified,fraction_minors,"
      "fraction_dominance,fraction_beta,sampled_min_epsilon,sampled_max_beta,samples,simulated,fraction_converged\n";
  auto opt = [](const std::optional<BoxWorstCase>& w) { return w ? format_number(w->worst) : std::string(); };
  for (const EnvelopeLevel& l : r.levels)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", l.p, format_number(l.minors_verified_bound),
                       opt(l.epsilon_corners), opt(l.epsilon_verified), opt(l.beta_corners), opt(l.beta_verified),
                       l.fraction_minors, l.fraction_dominance, l.fraction_beta, format_number(l.sampled_min_epsilon),
                       format_number(l.sampled_max_beta), l.samples, l.simulated, l.fraction_converged);
  return out;
}

std::vector<std::pair<std::string, std::string>> envelope_figures(const Scenario& s, const EnvelopeResult& r) {
  std::vector<PlotMarker> markers;
  if (r.p_star && r.p_star->status != PStarStatus::FailsAtNominal)
    markers.push_back({r.p_star->p_star, fmt::format("p* = {:.4f} (verified)", r.p_star->p_star)});
  if (r.p_star_beta && r.p_star_beta->status != PStarStatus::FailsAtNominal)
    markers.push_back({r.p_star_beta->p_star, fmt::format("p*_β = {:.4f} (verified)", r.p_star_beta->p_star)});
  markers.push_back({r.preset_deviation, fmt::format("box of '{}': p = {:.3f}", s.name, r.preset_deviation)});
  std::vector<std::string> marker_notes;
  if (r.p_star && r.p_star->status == PStarStatus::FailsAtNominal)
    marker_notes.push_back("p* (minors and ε > 0): none, the condition fails already at p = 0");
  if (r.p_star_beta && r.p_star_beta->status == PStarStatus::FailsAtNominal)
    marker_notes.push_back("p*_β (β bound (33)): none, the bound fails already at p = 0");
  auto series = [&](const char* label, auto get, LineStyle style, int color) {
    PlotSeries ps;
    ps.label = label;
    ps.style = style;
    ps.color = color;
    for (const EnvelopeLevel& l : r.levels) {
      const double v = get(l);
      if (std::isfinite(v)) {
        ps.x.push_back(l.p);
        ps.y.push_back(v);
      }
    }
    return ps;
  };
  /// Where a curve stops because its quantity is no longer finite, say so beside its end.
  auto explain_end = [&](PlotSeries& ps, auto get, const char* why) {
    for (std::size_t k = 1; k < r.levels.size(); ++k)
      if (std::isfinite(get(r.levels[k - 1])) && !std::isfinite(get(r.levels[k]))) {
        ps.end_note = fmt::format("{} from p = {:.3g} on", why, r.levels[k].p);
        return;
      }
  };
  std::vector<std::pair<std::string, std::string>> figs;
  {
    PlotSpec p;
    p.title = fmt::format("Worst dominance margin ε (21) over the box Θ(p) ('{}')", s.name);
    p.x_label = "deviation p";
    p.y_label = "ε = min_i m_i";
    auto verified = [](const EnvelopeLevel& l) { return l.epsilon_verified ? l.epsilon_verified->worst : NAN; };
    auto corners = [](const EnvelopeLevel& l) { return l.epsilon_corners ? l.epsilon_corners->worst : NAN; };
    p.series.push_back(series("verified lower bound (interval B&B)", verified, LineStyle::Solid, 2));
    p.series.push_back(series("corners (2^m vertices; estimate)", corners, LineStyle::Dashed, 3));
    p.series.push_back(series("sampled minimum", [](const EnvelopeLevel& l) { return l.sampled_min_epsilon; },
                              LineStyle::Dotted, 4));
    p.levels.push_back({0.0, "ε = 0: (21) fails below", 5});
    p.markers = markers;
    p.notes = marker_notes;
    figs.emplace_back("envelope_epsilon.svg", render_svg(p));
  }
  {
    PlotSpec p;
    p.title = fmt::format("Worst β_required (33) over the box ('{}'; ζ proven in time)", s.name);
    p.x_label = "deviation p";
    p.y_label = "β_required";
    p.log_y = true;
    auto verified = [](const EnvelopeLevel& l) { return l.beta_verified ? l.beta_verified->worst : NAN; };
    auto corners = [](const EnvelopeLevel& l) { return l.beta_corners ? l.beta_corners->worst : NAN; };
    p.series.push_back(series("verified upper bound (interval B&B)", verified, LineStyle::Solid, 2));
    explain_end(p.series.back(), verified, "ε <= 0, β_required infinite");
    p.series.push_back(series("corners (estimate)", corners, LineStyle::Dashed, 3));
    p.series.push_back(series("sampled maximum", [](const EnvelopeLevel& l) { return l.sampled_max_beta; },
                              LineStyle::Dotted, 4));
    if (r.beta_given > 0) p.levels.push_back({r.beta_given, fmt::format("β_min = min_i β_ii = {:g} (given)", r.beta_given), 5});
    else p.notes.push_back("β_min = 0: (33) cannot hold at any p");
    p.markers = markers;
    for (const std::string& n : marker_notes) p.notes.push_back(n);
    p.notes.push_back("a curve ends where ε <= 0 at some point of the box: (33) divides by ε, so β_required is infinite there");
    // A log axis needs at least one positive finite value in some series.
    bool any = false;
    for (const PlotSeries& ps : p.series) any = any || !ps.x.empty();
    if (any) figs.emplace_back("envelope_beta.svg", render_svg(p));
  }
  {
    PlotSpec p;
    p.title = fmt::format("Fractions of sampled parameter points satisfying each condition ('{}')", s.name);
    p.x_label = "deviation p";
    p.y_label = "fraction";
    p.y_range = std::pair{-0.02, 1.05};
    p.series.push_back(series("minors > 0", [](const EnvelopeLevel& l) { return l.fraction_minors; }, LineStyle::Solid, 2));
    p.series.push_back(series("minors and ε > 0", [](const EnvelopeLevel& l) { return l.fraction_dominance; },
                              LineStyle::Solid, 3));
    p.series.push_back(series("β bound (33)", [](const EnvelopeLevel& l) { return l.fraction_beta; }, LineStyle::Solid, 4));
    if (!r.levels.empty() && r.levels.front().simulated > 0)
      p.series.push_back(series("simulations converged", [](const EnvelopeLevel& l) { return l.fraction_converged; },
                                LineStyle::Dashed, 5));
    const long samples = r.levels.empty() ? 0 : r.levels.front().samples;
    p.notes.push_back(fmt::format("sampled: {} uniform points per level, seed {}{}", samples, r.seed,
                                  !r.levels.empty() && r.levels.front().simulated > 0
                                      ? fmt::format("; {} simulations per level", r.levels.front().simulated)
                                      : std::string()));
    p.markers = markers;
    for (const std::string& n : marker_notes) p.notes.push_back(n);
    figs.emplace_back("envelope_fractions.svg", render_svg(p));
  }
  return figs;
}

nlohmann::json design_json(const Scenario& s, const DesignResult& r) {
  nlohmann::json j;
  j["scenario"] = s.name;
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["nominal_p_star"] = r.nominal_p_star;
  add_state_order(j, s);
  nlohmann::json ords = nlohmann::json::array();
  for (const OrderingResult& o : r.orderings)
    ords.push_back({{"order", o.order},
                    {"proven", o.proven},
                    {"p_star", !o.proven || o.p_star.status == PStarStatus::FailsAtNominal
                                   ? nlohmann::json(nullptr)
                                   : nlohmann::json(o.p_star.p_star)},
                    {"p_star_bound", std::isfinite(o.p_star_bound) ? nlohmann::json(o.p_star_bound) : nlohmann::json(nullptr)},
                    {"p_star_bound_guarantee", "verified (p* < bound: a vertex where a minor or epsilon <= 0 in interval "
                                               "arithmetic)"},
                    {"detail", o.proven ? p_star_json(o.p_star) : nlohmann::json(nullptr)}});
  j["orderings"] = ords;
  j["orderings_search"] = {{"proven", r.orderings_proven},
                           {"budget", r.orderings_budget},
                           {"budget_exhausted", r.orderings_budget_exhausted},
                           {"message", r.orderings_message}};
  if (r.allocation) {
    const AllocationResult& a = *r.allocation;
    j["allocation"] = {{"K", to_json(a.K)},
                       {"Z", to_json(a.Z)},
                       {"order", a.order},
                       {"p_star", a.p_star.status == PStarStatus::FailsAtNominal ? nlohmann::json(nullptr)
                                                                                 : nlohmann::json(a.p_star.p_star)},
                       {"p_star_estimate", a.p_star_estimate},
                       {"p_star_estimate_guarantee", "optimized (vertex test inside NLopt; not a proof)"},
                       {"p_star_detail", p_star_json(a.p_star)},
                       {"p_star_pseudoinverse_same_order", a.nominal_p_star},
                       {"null_space_dimension", a.Z.rows()},
                       {"search", a.Z.rows() == 0
                                      ? nlohmann::json{{"status", "not_run"},
                                                       {"evaluations", 0},
                                                       {"message", "B_hat is square: K = B_hat^-1 is the only right "
                                                                   "inverse, there is no null-space freedom to search"}}
                                      : nlohmann::json{{"status", to_string(a.search.status)},
                                                       {"evaluations", a.search.evaluations},
                                                       {"message", a.search.message}}}};
  } else {
    j["allocation"] = nullptr;
  }
  j["best_p_star"] = r.best_p_star;
  j["best"] = {{"kind", r.best_kind}, {"order", r.best_order}, {"K", to_json(r.best_K)}, {"p_star", r.best_p_star},
               {"guarantee", "verified (interval branch and bound)"}};
  if (r.validation)
    j["validation"] = {{"deviation", r.validation->deviation},
                       {"cases", r.validation->cases},
                       {"converged", r.validation->converged},
                       {"diverged", r.validation->diverged},
                       {"seed", r.validation->seed},
                       {"worst_tail_error", r.validation->worst_tail_error},
                       {"guarantee", fmt::format("sampled ({} Monte Carlo simulations, seed {})", r.validation->cases,
                                                 r.validation->seed)},
                       {"message", r.validation->message}};
  else
    j["validation"] = nullptr;
  return j;
}

std::string design_text(const Scenario& s, const DesignResult& r) {
  std::string out = fmt::format("Designs for '{}': {}\n\n", s.name, r.message);
  out += state_order_line(s);
  out += fmt::format("as given: p* = {:.6f} (verified)\n", r.nominal_p_star);
  if (!r.orderings.empty()) {
    out += "\nstate orderings (the same controller analysed in another coordinate order; verified p*):\n";
    out += fmt::format("  {}{}\n", r.orderings_message, r.orderings_budget_exhausted ? " (BUDGET RAN OUT)" : "");
    for (std::size_t k = 0; k < r.orderings.size(); ++k) {
      const OrderingResult& o = r.orderings[k];
      const PStarResult& p = o.p_star;
      const std::string value = !o.proven ? fmt::format("< {:.6f} (not proven: vertex bound)", o.p_star_bound)
                                : p.status == PStarStatus::FailsAtNominal ? std::string("none")
                                                                          : fmt::format("{:.6f}", p.p_star);
      out += fmt::format("  order {:<10} p* = {}{}\n", order_text(o.order), value,
                         static_cast<int>(k) == r.best_ordering ? "   <- best" : "");
    }
  }
  if (r.allocation) {
    const AllocationResult& a = *r.allocation;
    if (a.Z.rows() == 0)
      out += fmt::format("\nallocation: B_hat is square ({0} x {0}), so K = B_hat^-1 is the only right inverse: there is "
                         "no null-space freedom to search (order {1}):\n",
                         a.K.rows(), order_text(a.order));
    else
      out += fmt::format("\nallocation K = pinv(B_hat) + N Z in order {} (NLopt, {} evaluations, {}):\n",
                         order_text(a.order), a.search.evaluations, to_string(a.search.status));
    out += fmt::format("  p* estimate (vertex test, optimized) = {:.6f}; verified p* = {:.6f} (pseudoinverse in the same "
                       "order: {:.6f})\n",
                       a.p_star_estimate, a.p_star.p_star, a.nominal_p_star);
    std::stringstream K;
    K << a.K.format(Eigen::IOFormat(6, 0, ", ", "\n", "    [", "]"));
    out += "  K (in the original state order, 6 digits; design --out DIR writes it at full precision with its state "
           "order to DIR/scenario.toml) =\n" +
           K.str() + "\n";
  }
  out += fmt::format("\nbest: {} with p* = {:.6f} (verified), order {}\n", describe(r.best_kind), r.best_p_star,
                     order_text(r.best_order));
  if (r.validation) out += fmt::format("validation (sampled): {}\n", r.validation->message);
  return out;
}

SampledFields certify_sampled_fields() {
  return {false, {"beta", "p_star_beta", "p_star_beta_detail", "p_star_certificate", "p_star_certificate_detail"},
          {"beta_required", "beta"}};
}

SampledFields envelope_sampled_fields() {
  return {false, {"sampled", "simulation", "beta_corners", "beta_verified", "p_star_beta", "p_star_beta_detail"},
          {"beta_required", "beta"}};
}

SampledFields design_sampled_fields() { return {false, {"validation", "monte_carlo"}, {}}; }

}  // namespace sjacert
