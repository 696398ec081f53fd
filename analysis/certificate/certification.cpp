#include "analysis/certificate/certification.hpp"

#include <stdexcept>

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "analysis/certificate/parameter_point.hpp"
#include "model/allocation.hpp"
#include "model/enum_names.hpp"
#include "model/state_order.hpp"

namespace sjacert {

DisturbanceSamplingOptions certifier_sampling(const CertificationOptions& options) { return with_gust(options.sampling, true); }

void CertificationOptions::validate() const {
  decomposition.validate();
  sampling.validate();
  ks.validate();
}

namespace {
/// The prepared scenario, checked to be one a Certifier with `options` can view.
std::shared_ptr<const PreparedScenario> checked(std::shared_ptr<const PreparedScenario> p,
                                                const CertificationOptions& options) {
  options.validate();
  if (!p || !p->samples_no_gust || !(p->sampling == certifier_sampling(options)))
    throw std::invalid_argument("Certifier: the prepared scenario was not prepared for these options "
                                "(certifier_sampling(options), without_gust)");
  return p;
}
}  // namespace

Certifier::Certifier(const Scenario& scenario, const CertificationOptions& options)
    : Certifier(prepare_scenario(scenario, certifier_sampling(options), true), options) {}

Certifier::Certifier(std::shared_ptr<const PreparedScenario> prepared, const CertificationOptions& options)
    : prepared_(checked(std::move(prepared), options)),
      order_(prepared_->order),
      scenario_(prepared_->ordered),
      options_(options),
      K_(prepared_->K),
      samples_(prepared_->samples),
      samples_no_gust_(*prepared_->samples_no_gust),
      zeta_blocks_(prepared_->blocks),
      zeta_blocks_no_gust_(*prepared_->blocks_no_gust) {}

CertificationResult Certifier::analyze(const SjaParameters& theta_star) const {
  const Scenario& sc = scenario_;
  validate_point(sc, theta_star, "theta1*", "theta2*");
  CertificationResult r;
  r.theta = theta_star;
  r.lambda = parameter_ratios(sc, theta_star);
  r.state_order = order_;
  r.Omega = omega_matrix(sc, theta_star);
  r.K = K_;
  r.X = r.Omega * r.K;
  r.horizon = samples_.horizon;
  r.samples = samples_.samples();
  r.sampling_message = samples_.message;
  r.sampling_message_no_gust = samples_no_gust_.message;
  r.chord_tolerance = options_.sampling.relative_tolerance;
  r.tail_tolerance = options_.sampling.tail_tolerance;

  // Lemma 1 / (20).
  r.decomposition = st_decompose(r.X, options_.decomposition);

  // Assumption 3, both readings.
  Assumption3Result& a3 = r.assumption3;
  a3.minors_positive = r.decomposition.exists();
  const Eigen::MatrixXd sym = 0.5 * (r.X + r.X.transpose());
  a3.symmetric_part_min_eig =
      sym.size() ? Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym, Eigen::EigenvaluesOnly).eigenvalues()(0) : 0.0;
  a3.symmetric_part_positive_definite = a3.symmetric_part_min_eig > 0.0;
  a3.message = fmt::format(
      "leading minors {}; symmetric part {} (lambda_min = {:.6g}); the certificate uses the minors test, the "
      "exact condition for the S*T factorization (symmetric-part PD implies it, not conversely)",
      a3.minors_positive ? "all positive" : "NOT all positive",
      a3.symmetric_part_positive_definite ? "positive definite" : "NOT positive definite", a3.symmetric_part_min_eig);

  // The proof's premise: with the sign printed in (16) the conditions below certify nothing.
  const bool convergent_sign = sc.controller.mu1_sign == Mu1Sign::Convergent;
  if (!convergent_sign) r.failing.push_back(CertificationCondition::ControllerSign);
  if (!r.decomposition.exists()) {
    r.failing.push_back(CertificationCondition::Decomposition);
    r.status = CertificationStatus::NotCertified;
    r.message = "not certified: " + r.decomposition.message;
    if (!convergent_sign) r.message += "; " + std::string(kPaperSignMessage);
    return r;
  }
  r.conditions_evaluated = true;
  const Eigen::MatrixXd& S_inv = r.decomposition.S_inv;

  // (21).
  r.dominance = diagonal_dominance(r.decomposition.T);

  // (24), (33).
  BetaConditionResult& b = r.beta;
  b.zeta = zeta_bounds(zeta_blocks_, S_inv);
  b.zeta_no_gust = zeta_bounds(zeta_blocks_no_gust_, S_inv);
  const double gamma = sc.gains.gamma;
  b.required = beta_required(b.zeta.Nd1.value, b.zeta.Nd1_dot.value, gamma, r.dominance.epsilon);
  b.required_no_gust =
      beta_required(b.zeta_no_gust.Nd1.value, b.zeta_no_gust.Nd1_dot.value, gamma, r.dominance.epsilon);
  b.required_sampled = beta_required(b.zeta.Nd1.sampled, b.zeta.Nd1_dot.sampled, gamma, r.dominance.epsilon);
  b.required_lower = beta_required(b.zeta.Nd1.lower, b.zeta.Nd1_dot.lower, gamma, r.dominance.epsilon);
  b.given = sc.gains.beta;
  b.margins = b.given / b.required;
  b.passed = std::isfinite(b.required) && b.given.size() > 0 && (b.given.array() > b.required).all();
  b.refuted = !r.dominance.passed() || (b.given.size() > 0 && b.given.minCoeff() <= b.required_lower);
  if (!std::isfinite(b.required))
    b.message = r.dominance.passed() ? "beta bound infinite: " + samples_.message
                                   : "beta bound undefined: the dominance margin epsilon is not positive";
  else {
    Eigen::Index worst = 0;
    b.margins.minCoeff(&worst);
    b.message = fmt::format("beta_ii > {:.6g} needed (zeta_Nd1 <= {:.6g}, zeta_dNd1 <= {:.6g}, proven bounds; gamma = {:g}, "
                            "epsilon = {:.6g}); smallest margin beta_{}{} / required = {:.4g}{}",
                            b.required, b.zeta.Nd1.value, b.zeta.Nd1_dot.value, gamma, r.dominance.epsilon,
                            worst + 1, worst + 1, b.margins(worst),
                            b.passed    ? ""
                            : b.refuted ? " (the failure is proven: beta_min <= the lower bound " +
                                              fmt::format("{:.6g})", b.required_lower)
                                        : fmt::format(" (undecided between the lower bound {:.6g} and the upper bound)",
                                                      b.required_lower));
  }

  // (46) and W.
  r.ks = ks_condition(sc.A, gamma, sc.gains.k_s, S_inv, r.decomposition.T, options_.ks);

  if (!r.dominance.passed()) r.failing.push_back(CertificationCondition::Dominance);
  if (!b.passed) r.failing.push_back(CertificationCondition::Beta);
  if (!r.ks.passed) r.failing.push_back(CertificationCondition::Ks);
  r.certified_with_W = convergent_sign && r.dominance.passed() && b.passed && r.ks.W_passed;
  r.status = r.failing.empty() ? CertificationStatus::Certified : CertificationStatus::NotCertified;
  if (r.certified())
    r.message = "certified: every sufficient condition of the paper holds at this parameter point";
  else {
    std::string list;
    for (const CertificationCondition f : r.failing) list += (list.empty() ? "" : ", ") + std::string(to_string(f));
    r.message = "not certified: failing conditions: " + list;
    if (!convergent_sign) r.message += " (" + std::string(kPaperSignMessage) + ")";
    if (!r.ks.passed && r.ks.W_passed && r.certified_with_W)
      r.message += " (W > 0 holds: certified by the less conservative quadratic-form test)";
  }
  return r;
}

CertificationResult analyze(const Scenario& scenario, const SjaParameters& theta_star,
                            const CertificationOptions& options) {
  return Certifier(scenario, options).analyze(theta_star);
}

}  // namespace sjacert
