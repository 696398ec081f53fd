// The certificate conditions of the gain search (analysis/optimization/gain_point_certificate.hpp).
#include "analysis/optimization/gain_point_certificate.hpp"

#include <algorithm>
#include <tuple>

#include <fmt/format.h>

#include "analysis/box/design.hpp"
#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/gain_conditions.hpp"
#include "model/allocation.hpp"
#include "model/state_order.hpp"

namespace sjacert::gain_search {

namespace {

/// Bisection tolerance (absolute in p) of the cheap vertex p* inside the search, as in design.
constexpr double kVertexPStarTolerance = 1e-3;

}  // namespace

std::vector<PointData> point_data(const Scenario& tuned, const std::vector<SjaParameters>& points) {
  CertificationOptions co;
  co.ks.compute_scalings = false;  // only the tests at k_s itself
  const Certifier certifier(tuned, co);
  std::vector<PointData> out;
  out.reserve(points.size());
  for (const SjaParameters& theta : points) {
    const CertificationResult r = certifier.analyze(theta);
    PointData d;
    d.exists = r.conditions_evaluated;
    if (d.exists) {
      d.S_inv = r.decomposition.S_inv;
      d.T = r.decomposition.T;
      d.epsilon = r.dominance.epsilon;
      d.zeta_Nd1[0] = r.beta.zeta.Nd1.value;
      d.zeta_Nd1_dot[0] = r.beta.zeta.Nd1_dot.value;
      d.zeta_Nd1[1] = r.beta.zeta_no_gust.Nd1.value;
      d.zeta_Nd1_dot[1] = r.beta.zeta_no_gust.Nd1_dot.value;
    }
    out.push_back(std::move(d));
  }
  return out;
}

PointCheck check_point(const PointData& d, const Scenario& tuned) {
  PointCheck c;
  c.lambda0 = std::min(tuned.gains.gamma, 1.0);
  if (!d.exists) return c;
  c.defined = true;
  c.dominance = d.epsilon > 0.0;
  KsConditionOptions ko;
  ko.compute_scalings = false;
  // S⁻¹ and T are in the certificate's state order (Certifier): A and k_s are taken to it.
  const std::vector<int> order = analysis_order(tuned);
  const KsConditionResult ks = ks_condition(permute_symmetric(tuned.A, order), tuned.gains.gamma,
                                            permute_vector(tuned.gains.k_s, order), d.S_inv, d.T, ko);
  c.ks_required = ks.required;
  c.W_min_eig = ks.W_min_eig;
  for (int g = 0; g < 2; ++g)
    c.beta_required[g] = c.dominance ? beta_required(d.zeta_Nd1[g], d.zeta_Nd1_dot[g], tuned.gains.gamma, d.epsilon)
                                     : kInf;
  return c;
}

/// The rigorous p* of minors and dominance for (B, K) (K in the configured order), in the
/// scenario's state order; 0 when it fails at the nominal point.
double verified_p_star(const Scenario& s, const Eigen::MatrixXd& K) {
  const PStarResult r = p_star_dominance(ordered_B(s), permute_columns(K, analysis_order(s)));
  return r.status == PStarStatus::FailsAtNominal ? 0.0 : r.p_star;
}

double estimated_p_star(const Scenario& s, const Eigen::MatrixXd& K) {
  return vertex_p_star(ordered_B(s), permute_columns(K, analysis_order(s)), PStarOptions{}.max_deviation,
                       kVertexPStarTolerance);
}

/// The certificate points: θ̂, or the 2^m corners of the θ1 box (θ2 = θ̂2: it does not enter Ω).
std::vector<SjaParameters> certificate_points(const Scenario& s, CertificatePoints which, const DeviationBox& box) {
  if (which == CertificatePoints::Nominal) return {s.theta_hat};
  const int m = s.m();
  std::vector<SjaParameters> out;
  for (std::uint64_t v = 0; v < (1ull << m); ++v) {
    SjaParameters p = s.theta_hat;
    for (int j = 0; j < m; ++j)
      p.theta1(j) *= (v >> j) & 1u ? 1.0 + box.theta1.plus(j) : 1.0 - box.theta1.minus(j);
    out.push_back(std::move(p));
  }
  return out;
}

/// Which conditions hold for one tuning at the points of `data` (certificate_points order).
CertificateSummary summarize_certificate(const Scenario& tuned, const std::vector<PointData>& data,
                                         CertificatePoints which, std::optional<double> p_star) {
  CertificateSummary c;
  c.points = static_cast<int>(data.size());
  c.beta_required_with_gust = c.beta_required_without_gust = 0.0;
  c.ks_margin = kInf;
  c.W_min_eig = kInf;
  const double beta_min = tuned.gains.beta.size() ? tuned.gains.beta.minCoeff() : 0.0;
  for (const PointData& d : data) {
    const PointCheck p = check_point(d, tuned);
    if (!p.defined) {
      c.beta_required_with_gust = c.beta_required_without_gust = kInf;
      c.ks_margin = c.W_min_eig = -kInf;
      continue;
    }
    ++c.decomposition;
    if (p.dominance) ++c.dominance;
    if (p.dominance && beta_min > p.beta_required[0]) ++c.beta_with_gust;
    if (p.dominance && beta_min > p.beta_required[1]) ++c.beta_without_gust;
    if (p.lambda0 > p.ks_required) ++c.ks_paper;
    if (p.W_min_eig > 0.0) ++c.ks_W;
    c.beta_required_with_gust = std::max(c.beta_required_with_gust, p.beta_required[0]);
    c.beta_required_without_gust = std::max(c.beta_required_without_gust, p.beta_required[1]);
    c.ks_margin = std::min(c.ks_margin, p.lambda0 - p.ks_required);
    c.W_min_eig = std::min(c.W_min_eig, p.W_min_eig);
  }
  c.guarantee = which == CertificatePoints::Nominal
                    ? "exact (algebraic) at the nominal point; the beta bound samples N_d in time"
                    : fmt::format("sampled ({} corners of the training box of theta1, not a proof over the box); "
                                  "exact at each corner, the beta bound samples N_d in time",
                                  data.size());
  if (p_star) {
    c.p_star = p_star;
    c.p_star_guarantee = "verified (interval branch and bound, minors and dominance over the box)";
  }
  return c;
}

/// The conditions `start` satisfies at every point and `best` does not (p*: at least
/// min_p_star, when set), in CertificateCondition order.
std::vector<CertificateCondition> lost_conditions(const CertificateSummary& start, const CertificateSummary& best,
                                                  const std::optional<double>& min_p_star) {
  std::vector<CertificateCondition> out;
  const int n = start.points;
  for (const auto& [condition, a, b] :
       {std::tuple{CertificateCondition::Decomposition, start.decomposition, best.decomposition},
        std::tuple{CertificateCondition::Dominance, start.dominance, best.dominance},
        std::tuple{CertificateCondition::BetaWithGust, start.beta_with_gust, best.beta_with_gust},
        std::tuple{CertificateCondition::BetaWithoutGust, start.beta_without_gust, best.beta_without_gust},
        std::tuple{CertificateCondition::KsPaper, start.ks_paper, best.ks_paper},
        std::tuple{CertificateCondition::KsW, start.ks_W, best.ks_W}})
    if (n > 0 && a == n && b < n) out.push_back(condition);
  if (min_p_star && start.p_star && best.p_star && *start.p_star >= *min_p_star && *best.p_star < *min_p_star)
    out.push_back(CertificateCondition::PStar);
  return out;
}

}  // namespace sjacert::gain_search
