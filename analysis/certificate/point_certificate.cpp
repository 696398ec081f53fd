#include "analysis/certificate/point_certificate.hpp"

#include <limits>
#include <stdexcept>

#include "analysis/certificate/gain_conditions.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "model/allocation.hpp"
#include "model/state_order.hpp"

namespace sjacert {

PointCertifier::PointCertifier(const Scenario& scenario) : PointCertifier(prepare_scenario(scenario)) {}

namespace {
std::shared_ptr<const PreparedScenario> checked(std::shared_ptr<const PreparedScenario> p) {
  if (!p || !(p->sampling == DisturbanceSamplingOptions{}))
    throw std::invalid_argument("PointCertifier: the prepared scenario was not prepared with the default sampling");
  return p;
}
}  // namespace

PointCertifier::PointCertifier(std::shared_ptr<const PreparedScenario> prepared)
    : prepared_(checked(std::move(prepared))),
      order_(prepared_->order),
      scenario_(prepared_->ordered),
      K_(prepared_->K),
      samples_(prepared_->samples),
      blocks_(prepared_->blocks) {}

PointCertificate PointCertifier::evaluate(const SjaParameters& theta_star) const {
  validate_point(scenario_, theta_star, "theta1*", "theta2*");
  // One evaluator per call: it is a per-thread workspace, and its construction (K, buffers) is
  // cheap beside the ζ evaluation; this keeps evaluate() const and thread-safe.
  PointEvaluator ev(scenario_);
  PointCertificate p;
  p.theta = theta_star;
  p.lambda = parameter_ratios(scenario_, theta_star);
  const PointAnalysis& a = ev.evaluate(p.lambda);
  p.X = ev.X();
  if (a.status != StStatus::Exists) {
    const int k = a.failed_minor;
    p.status = PointCertificateStatus::NoDecomposition;
    p.message = st_failure_message(k, ev.st().D()(k), ev.st().minors()(k), ev.st().pivot_threshold());
    p.epsilon = -std::numeric_limits<double>::infinity();
    p.beta_required = std::numeric_limits<double>::infinity();
    return p;
  }
  p.status = PointCertificateStatus::Decomposed;
  p.message = "all leading principal minors of X positive: X = S*T exists";
  p.S = ev.st().S();
  p.S_inv = ev.st().S_inv();
  p.T = ev.st().T();
  p.epsilon = a.epsilon;
  p.Q = a.Q;
  const ZetaEvaluator::Values z = ev.zeta(blocks_);
  p.zeta_Nd1 = z.zeta_Nd1;
  p.zeta_Nd1_dot = z.zeta_Nd1_dot;
  p.beta_required = beta_required(z.zeta_Nd1, z.zeta_Nd1_dot, scenario_.gains.gamma, a.epsilon);  // (33)
  return p;
}

LyapunovTests PointCertifier::lyapunov_tests(const PointCertificate& p, const Eigen::VectorXd& k_s) const {
  KsConditionOptions o;
  o.compute_scalings = false;
  const KsConditionResult r =
      ks_condition(scenario_.A, scenario_.gains.gamma, permute_vector(k_s, order_), p.S_inv, p.T, o);
  LyapunovTests t;
  t.rho2 = r.rho2;
  t.lambda0 = r.lambda0;
  t.lambda_min_ks = r.lambda_min_ks;
  t.paper_margin = r.margin;
  t.W_min_eig = r.W_min_eig;
  return t;
}

TestWindows PointCertifier::scaling_windows(const PointCertificate& p, const Eigen::VectorXd& k_s0) const {
  const KsConditionResult r = ks_condition(scenario_.A, scenario_.gains.gamma, permute_vector(k_s0, order_), p.S_inv,
                                           p.T, KsConditionOptions{});
  auto convert = [](const ScalingWindow& w) {
    TestWindow t;
    t.none = w.status == ScalingStatus::None;
    t.lower = w.c_lower;
    t.upper = w.c_upper;
    t.message = w.message;
    return t;
  };
  return {convert(r.scaling), convert(r.W_scaling)};
}

const std::string& PointCertifier::sampling_message() const { return samples_.message; }
Eigen::Index PointCertifier::time_samples() const { return samples_.samples(); }

}  // namespace sjacert
