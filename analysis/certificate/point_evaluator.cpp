#include "analysis/certificate/point_evaluator.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include "analysis/certificate/dominance.hpp"
#include "model/state_order.hpp"

namespace sjacert {

PointEvaluator::PointEvaluator(const Scenario& scenario, const StDecompositionOptions& options)
    : gamma_(scenario.gains.gamma),
      options_(options),
      B_(ordered_B(scenario)),
      K_(ordered_allocation(scenario)),
      B_scaled_(scenario.n(), scenario.m()),
      X_(scenario.n(), scenario.n()),
      theta1_hat_inv_(scenario.theta_hat.theta1.cwiseInverse()),
      lambda_(scenario.m()),
      margins_(scenario.n() > 0 ? scenario.n() - 1 : 0),
      st_(scenario.n()) {}

PointEvaluator::PointEvaluator(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const StDecompositionOptions& options)
    : gamma_(std::numeric_limits<double>::quiet_NaN()),
      options_(options),
      B_(B),
      K_(K),
      B_scaled_(B.rows(), B.cols()),
      X_(B.rows(), B.rows()),
      lambda_(B.cols()),
      margins_(B.rows() > 0 ? B.rows() - 1 : 0),
      st_(B.rows()) {
  assert(K.rows() == B.cols() && K.cols() == B.rows());
}

const PointAnalysis& PointEvaluator::evaluate(const Eigen::Ref<const Eigen::VectorXd>& lambda) {
  assert(lambda.size() == B_.cols());
  // X = Ω·K = B·diag(λ)·K.
  B_scaled_.noalias() = B_ * lambda.asDiagonal();
  X_.noalias() = B_scaled_ * K_;
  PointAnalysis& r = result_;
  r.status = st_.factor(X_, options_);
  r.failed_minor = st_.failed_minor();
  if (!r.exists()) {
    r.epsilon = -std::numeric_limits<double>::infinity();
    r.Q = r.epsilon;
    return r;
  }
  const DominanceMargins dm = dominance_margins(st_.T(), margins_);
  r.epsilon = dm.epsilon;
  r.Q = dm.Q;
  return r;
}

const PointAnalysis& PointEvaluator::evaluate_theta1(const Eigen::Ref<const Eigen::VectorXd>& theta1_star) {
  assert(theta1_hat_inv_.size() == theta1_star.size());
  lambda_ = theta1_star.cwiseProduct(theta1_hat_inv_);
  return evaluate(lambda_);
}

ZetaEvaluator::Values PointEvaluator::zeta(const ZetaBlocks& blocks) {
  assert(result_.exists());
  if (!zeta_ || &zeta_->blocks() != &blocks) zeta_.emplace(blocks);
  return (*zeta_)(st_.S_inv());
}

double PointEvaluator::beta_required_above(const ZetaBlocks& blocks, double relevant_above, long& visited,
                                           bool& exact) {
  assert(result_.exists());
  assert(!std::isnan(gamma_));  // needs the Scenario constructor
  if (!zeta_ || &zeta_->blocks() != &blocks) zeta_.emplace(blocks);
  return zeta_->beta_required_above(st_.S_inv(), gamma_, result_.epsilon, relevant_above, visited, exact);
}

double PointEvaluator::beta_required(const ZetaBlocks& blocks) {
  assert(!std::isnan(gamma_));  // needs the Scenario constructor
  if (!result_.dominance_passed()) return std::numeric_limits<double>::infinity();
  const ZetaEvaluator::Values z = zeta(blocks);
  return sjacert::beta_required(z.zeta_Nd1, z.zeta_Nd1_dot, gamma_, result_.epsilon);
}

}  // namespace sjacert
