#include "analysis/simulation/linear_split.hpp"

#include "analysis/simulation/step_stability.hpp"

#include <cassert>

#include "model/allocation.hpp"

namespace sjacert {

Eigen::MatrixXd closed_loop_pattern_linear_part(const Scenario& s, const Eigen::MatrixXd& K, const Eigen::VectorXd& lambda,
                                                std::uint64_t clipped_mask) {
  const Eigen::Index m = s.m();
  Eigen::VectorXd active(m);
  for (Eigen::Index j = 0; j < m; ++j) active(j) = (clipped_mask >> j) & 1u ? 0.0 : 1.0;
  // The linear part with the clipped arrays' rows of K removed.
  return closed_loop_linear_part_of(s, s.B * lambda.asDiagonal() * active.asDiagonal() * K);
}

ClosedLoopLinearSplit::ClosedLoopLinearSplit(const Scenario& scenario, const SjaParameters& theta_true, double h)
    : scenario_(&scenario),
      K_(allocation_matrix(scenario)),
      lambda_(theta_true.theta1.cwiseQuotient(scenario.theta_hat.theta1)),
      h_(h) {
  assert(scenario.m() <= 64);
  splits_.reserve(4);
}

const PatternSplit& ClosedLoopLinearSplit::split(const Eigen::Array<bool, Eigen::Dynamic, 1>& clipped) {
  std::uint64_t mask = 0;
  for (Eigen::Index j = 0; j < clipped.size(); ++j)
    if (clipped(j)) mask |= std::uint64_t{1} << j;
  if (!splits_.empty() && splits_[last_].clipped_mask == mask) return splits_[last_];
  for (std::size_t k = 0; k < splits_.size(); ++k)
    if (splits_[k].clipped_mask == mask) return splits_[last_ = k];
  PatternSplit p;
  p.clipped_mask = mask;
  p.L = closed_loop_pattern_linear_part(*scenario_, K_, lambda_, mask);
  // Rows in blocks of n columns (x, x_m, ∫e, μ1): the stepper skips those a row does not touch.
  p.step = exponential_step_matrices(p.L, h_, scenario_->n());
  splits_.push_back(std::move(p));
  last_ = splits_.size() - 1;
  return splits_.back();
}

}  // namespace sjacert
