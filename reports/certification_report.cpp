#include "reports/certification_report.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/state_order.hpp"
#include "reports/json_util.hpp"
#include "reports/number_format.hpp"
#include "reports/state_order_report.hpp"

namespace sjacert {

namespace {

constexpr const char* kExact = "exact (algebraic)";

const char* pass_text(bool passed) { return passed ? "PASS" : "FAIL"; }

std::string vector_text(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_number(v(i));
  return s + "]";
}

std::string matrix_text(const std::string& name, const Eigen::MatrixXd& M, const std::string& indent = "  ") {
  std::string s = indent + name + " =\n";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    s += indent + "  ";
    for (Eigen::Index j = 0; j < M.cols(); ++j) s += fmt::format("{:>13}", format_number(M(i, j)));
    s += "\n";
  }
  return s;
}

const char* scaling_status(ScalingStatus s) {
  switch (s) {
    case ScalingStatus::Window: return "window";
    case ScalingStatus::Unbounded: return "unbounded";
    case ScalingStatus::None: return "none";
  }
  return "none";
}

nlohmann::json scaling_json(const ScalingWindow& w) {
  return {{"status", scaling_status(w.status)},
          {"c_lower", number_or_null(w.c_lower)},
          {"c_upper", number_or_null(w.c_upper)},
          {"c_upper_infinite", std::isinf(w.c_upper)},
          {"best_c", number_or_null(w.best_c)},
          {"best_margin", number_or_null(w.best_margin)},
          {"message", w.message},
          {"guarantee",
           "the passing scalings form one interval (the margin is concave in c); its ends are bisected to "
           "the stated relative tolerance and c_lower itself is verified to pass"}};
}

nlohmann::json zeta_json(const CertificationResult& r, const ZetaBound& z) {
  return {{"value", number_or_null(z.value)},
          {"lower_bound", number_or_null(z.lower)},
          {"sampled_max", number_or_null(z.sampled)},
          {"interpolation_bound", number_or_null(z.interpolation)},
          {"attained_at", z.attained_at},
          {"steady_state_amplitude", number_or_null(z.steady_state_amplitude)},
          {"tail_bound", number_or_null(z.tail)},
          {"tail_dominates", z.tail_dominates},
          {"sampling_error_estimate", number_or_null(z.sampling_error_estimate)},
          {"last_refinement_change", number_or_null(z.last_refinement_change)},
          {"per_component", to_json(z.per_component)},
          {"guarantee", zeta_guarantee(r, z)}};
}

}  // namespace

std::vector<std::string> certification_warnings(const Scenario& sc) {
  std::vector<std::string> w = sc.notes;
  if (sc.controller.mu1_sign == Mu1Sign::Paper)
    w.push_back("controller.mu1_sign = \"paper\": the sign printed in (16) pushes e away from zero; the proof "
                "assumes the convergent sign, so no condition below can certify this loop (docs/paper-notes.md §5.1)");
  w.push_back("the certificate is for the unsaturated loop: it holds only while the guard (6) does not clip u_d");
  w.push_back("the certificate rests on Lemma 2 as stated; its appendix proof is complete for T = I only "
              "(docs/paper-notes.md §5.7)");
  return w;
}

std::string_view point_verdict(const CertificationResult& r) {
  if (r.certified()) return "certified";
  const bool only_beta = r.failing.size() == 1 && r.failing[0] == CertificationCondition::Beta;
  return only_beta && !r.beta.refuted ? "undecided" : "not_certified";
}

std::string zeta_guarantee(const CertificationResult& r, const ZetaBound& z) {
  if (!std::isfinite(z.value)) return "not bounded: the reference model is not Hurwitz";
  const std::string tail = fmt::format(
      "for t > {:.4g} s: exact steady-state amplitude {} plus a rigorous Lyapunov bound on the transient",
      r.horizon, format_number(z.steady_state_amplitude));
  if (z.tail_dominates) return "proven upper bound: the tail bound is the max (" + tail + ")";
  return fmt::format(
      "proven upper bound: the sampled max {} on [0, {:.4g}] s (adaptive grid, tolerance {:.0e} relative) plus "
      "the rigorous interpolation bound {} between samples (closed-form bounds of the second derivative); {}",
      format_number(z.sampled), r.horizon, r.chord_tolerance, format_number(z.interpolation), tail);
}

nlohmann::json certification_json(const Scenario& sc, const CertificationResult& r) {
  using nlohmann::json;
  const StDecomposition& d = r.decomposition;
  json decomposition = {{"exists", d.exists()},
                        {"minors", to_json(d.minors)},
                        {"pivots", to_json(d.D)},
                        {"pivot_threshold", d.pivot_threshold},
                        {"failed_minor", d.failed_minor >= 0 ? json(d.failed_minor + 1) : json(nullptr)},
                        {"S", d.exists() ? to_json(d.S) : json(nullptr)},
                        {"T", d.exists() ? to_json(d.T) : json(nullptr)},
                        {"S_eigenvalues", d.exists() ? to_json(d.S_eigenvalues) : json(nullptr)},
                        {"residual", d.exists() ? json(d.residual) : json(nullptr)},
                        {"relative_residual", d.exists() ? json(d.relative_residual) : json(nullptr)},
                        {"message", d.message},
                        {"guarantee", kExact}};
  const Assumption3Result& a3 = r.assumption3;
  json assumption3 = {{"minors_positive", a3.minors_positive},
                      {"symmetric_part_min_eig", a3.symmetric_part_min_eig},
                      {"symmetric_part_positive_definite", a3.symmetric_part_positive_definite},
                      {"used", a3.used},
                      {"message", a3.message}};
  json dominance, beta, ks;
  if (r.conditions_evaluated) {
    dominance = {{"margins", to_json(r.dominance.margins)},
                 {"epsilon", r.dominance.epsilon},
                 {"Q", r.dominance.Q},
                 {"passed", r.dominance.passed()},
                 {"message", r.dominance.message},
                 {"guarantee", kExact}};
    const BetaConditionResult& b = r.beta;
    beta = {{"zeta_Nd1", number_or_null(b.zeta.Nd1.value)},
            {"zeta_dNd1", number_or_null(b.zeta.Nd1_dot.value)},
            {"required", number_or_null(b.required)},
            {"required_sampled", number_or_null(b.required_sampled)},
            {"required_lower", number_or_null(b.required_lower)},
            {"zeta_Nd1_sampled", number_or_null(b.zeta.Nd1.sampled)},
            {"zeta_dNd1_sampled", number_or_null(b.zeta.Nd1_dot.sampled)},
            {"refuted", b.refuted},
            {"given", to_json(b.given)},
            {"margins", to_json(b.margins)},
            {"passed", b.passed},
            {"comparison", "the scalar bound (33) against every diagonal entry of beta"},
            {"zeta_Nd1_no_gust", number_or_null(b.zeta_no_gust.Nd1.value)},
            {"zeta_dNd1_no_gust", number_or_null(b.zeta_no_gust.Nd1_dot.value)},
            {"required_no_gust", number_or_null(b.required_no_gust)},
            {"details", {{"zeta_Nd1", zeta_json(r, b.zeta.Nd1)},
                         {"zeta_dNd1", zeta_json(r, b.zeta.Nd1_dot)},
                         {"zeta_Nd1_no_gust", zeta_json(r, b.zeta_no_gust.Nd1)},
                         {"zeta_dNd1_no_gust", zeta_json(r, b.zeta_no_gust.Nd1_dot)}}},
            {"horizon", r.horizon},
            {"samples", r.samples},
            {"sampling", r.sampling_message},
            {"sampling_no_gust", r.sampling_message_no_gust},
            {"message", b.message},
            {"guarantee", zeta_guarantee(r, b.zeta.Nd1)}};
    const KsConditionResult& k = r.ks;
    ks = {{"rho2", k.rho2},
          {"lambda0", k.lambda0},
          {"lambda_min_ks", k.lambda_min_ks},
          {"required", number_or_null(k.required)},
          {"margin", number_or_null(k.margin)},
          {"passed", k.passed},
          {"W_min_eig", k.W_min_eig},
          {"W_passed", k.W_passed},
          {"M", to_json(k.M)},
          {"W", to_json(k.W)},
          {"scaling", scaling_json(k.scaling)},
          {"W_scaling", scaling_json(k.W_scaling)},
          {"guarantee", kExact}};
  } else {
    const json na = nullptr;
    dominance = {{"margins", na}, {"epsilon", na}, {"Q", na}, {"passed", false},
                 {"message", "not evaluated: no S*T factorization"}};
    beta = {{"zeta_Nd1", na}, {"zeta_dNd1", na}, {"required", na},
            {"given", to_json(r.state_order.size() == static_cast<std::size_t>(sc.gains.beta.size())
                                  ? permute_vector(sc.gains.beta, r.state_order)
                                  : sc.gains.beta)},
            {"passed", false}, {"message", "not evaluated: no S*T factorization"}};
    ks = {{"rho2", na}, {"lambda0", std::min(sc.gains.gamma, 1.0)}, {"passed", false}, {"W_min_eig", na},
          {"W_passed", false}, {"message", "not evaluated: no S*T factorization"}};
  }
  json warnings = json::array();
  for (const std::string& w : certification_warnings(sc)) warnings.push_back(w);
  json failing = json::array();
  for (const CertificationCondition f : r.failing) failing.push_back(f);
  json j = {{"scenario", sc.name},
          {"source", sc.source},
          {"theta_star", {{"theta1", to_json(r.theta.theta1)},
                          {"theta2", to_json(r.theta.theta2)},
                          {"lambda", to_json(r.lambda)}}},
          {"Omega", to_json(r.Omega)},
          {"K", to_json(r.K)},
          {"X", to_json(r.X)},
          {"decomposition", decomposition},
          {"assumption3", assumption3},
          {"dominance", dominance},
          {"beta", beta},
          {"ks", ks},
          {"verdict", point_verdict(r)},
          {"certified", r.certified()},
          {"certified_with_W", r.certified_with_W},
          {"failing", failing},
          {"message", r.message},
          {"warnings", warnings}};
  add_state_order(j, sc);
  return j;
}

std::string certification_text(const Scenario& sc, const CertificationResult& r) {
  std::string o = fmt::format("Certification of '{}' at theta* (Lemma 1, Assumption 3, (21), (33), (46))\n", sc.name);
  o += fmt::format("  theta1*            {}\n  theta2*            {} (does not enter Omega)\n",
                   vector_text(r.theta.theta1), vector_text(r.theta.theta2));
  o += fmt::format("  lambda = th1*/th1^ {}\n", vector_text(r.lambda));
  o += state_order_line(sc, "  ");
  o += matrix_text("X = Omega K", r.X);

  const StDecomposition& d = r.decomposition;
  o += fmt::format("\nS*T decomposition (20)        {}   [{}]\n", d.exists() ? "EXISTS" : "DOES NOT EXIST", kExact);
  o += fmt::format("  leading minors     {}\n  pivot threshold    {}\n  {}\n", vector_text(d.minors),
                   format_number(d.pivot_threshold), d.message);
  if (d.exists()) {
    o += matrix_text("S", d.S) + matrix_text("T", d.T);
    o += fmt::format("  eig(S)             {}\n  ||X - S T||_F      {} (relative {})\n", vector_text(d.S_eigenvalues),
                     format_number(d.residual), format_number(d.relative_residual));
  }
  o += fmt::format("\nAssumption 3                  minors {}, symmetric part {}   [{}]\n  {}\n",
                   pass_text(r.assumption3.minors_positive), pass_text(r.assumption3.symmetric_part_positive_definite),
                   kExact, r.assumption3.message);

  if (r.conditions_evaluated) {
    const DominanceResult& dm = r.dominance;
    o += fmt::format("\nDiagonal dominance (21)       {}   [{}]\n  margins            {}\n  epsilon = {}, Q = {}\n",
                     pass_text(dm.passed()), kExact, vector_text(dm.margins), format_number(dm.epsilon), format_number(dm.Q));

    const BetaConditionResult& b = r.beta;
    o += fmt::format("\nbeta bound (33)               {}\n", pass_text(b.passed));
    o += fmt::format("  zeta_Nd1  <= {:<12}  (sampled max {}; gust off: <= {})\n", format_number(b.zeta.Nd1.value),
                     format_number(b.zeta.Nd1.sampled), format_number(b.zeta_no_gust.Nd1.value));
    o += fmt::format("  zeta_dNd1 <= {:<12}  (sampled max {}; gust off: <= {})\n", format_number(b.zeta.Nd1_dot.value),
                     format_number(b.zeta.Nd1_dot.sampled), format_number(b.zeta_no_gust.Nd1_dot.value));
    o += fmt::format("  per component: |S^-1 N_d|_i <= {}, |S^-1 dN_d|_i <= {}\n",
                     vector_text(b.zeta.Nd1.per_component), vector_text(b.zeta.Nd1_dot.per_component));
    o += fmt::format("  sup attained at t = {:.4g} s (N_d), {:.4g} s (dN_d); steady-state amplitudes {}, {}\n",
                     b.zeta.Nd1.attained_at, b.zeta.Nd1_dot.attained_at, format_number(b.zeta.Nd1.steady_state_amplitude),
                     format_number(b.zeta.Nd1_dot.steady_state_amplitude));
    o += fmt::format("  required beta > (zeta_Nd1 + zeta_dNd1/gamma)/epsilon = {}   (from the sampled maxima {}; gust off: {})\n",
                     format_number(b.required), format_number(b.required_sampled), format_number(b.required_no_gust));
    o += fmt::format("  given diag(beta)   {}\n  margins beta_ii/required {}\n", vector_text(b.given),
                     vector_text(b.margins));
    o += fmt::format("  [{}]\n  [grid: {}]\n", zeta_guarantee(r, b.zeta.Nd1), r.sampling_message);

    const KsConditionResult& k = r.ks;
    o += fmt::format("\nk_s condition (46)            {}   [{}]\n", pass_text(k.passed), kExact);
    o += fmt::format("  rho2 = ||M||_2 = {}, lambda0 = {}, lambda_min(k_s) = {}\n", format_number(k.rho2), format_number(k.lambda0),
                     format_number(k.lambda_min_ks));
    o += fmt::format("  need lambda0 > rho2^2/(4 lambda_min(k_s)) = {}   (margin {})\n", format_number(k.required), format_number(k.margin));
    o += fmt::format("  scaling: {}\n", k.scaling.message);
    o += fmt::format("W > 0 (quadratic-form test)   {}   [{}]\n  lambda_min(W) = {}\n  scaling: {}\n",
                     pass_text(k.W_passed), kExact, format_number(k.W_min_eig), k.W_scaling.message);
  } else {
    o += "\nDominance, beta and k_s conditions: not evaluated (no S*T factorization).\n";
  }
  const std::string_view v = point_verdict(r);
  o += fmt::format("\nverdict: {} at this point\n", v == "certified"       ? "CERTIFIED"
                                                     : v == "undecided"     ? "UNDECIDED"
                                                                            : "NOT CERTIFIED");
  o += "  " + r.message + "\n";
  if (!r.certified()) o += fmt::format("  with W > 0 in place of (46): {}\n", r.certified_with_W ? "certified" : "not certified");
  for (const std::string& w : certification_warnings(sc)) o += "  warning: " + w + "\n";
  return o;
}

SampledFields certification_sampled_fields() { return {false, {"beta"}, {}}; }

}  // namespace sjacert
