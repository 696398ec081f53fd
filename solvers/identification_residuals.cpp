#include "solvers/identification_residuals.hpp"

#include <cassert>
#include <cmath>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include "model/sja_actuator.hpp"

namespace sjacert {

namespace {

/// A ceres::CostFunction (automatic differentiation) behind our ResidualFunction interface.
class CeresResidual final : public ResidualFunction {
 public:
  explicit CeresResidual(std::unique_ptr<ceres::CostFunction> cost) : cost_(std::move(cost)) {}
  int residual_count() const override { return cost_->num_residuals(); }
  const std::vector<int>& parameter_block_sizes() const override { return cost_->parameter_block_sizes(); }
  bool evaluate(const double* const* parameters, double* residuals, double** jacobians) const override {
    return cost_->Evaluate(parameters, residuals, jacobians);
  }

 private:
  std::unique_ptr<ceres::CostFunction> cost_;
};

struct SjaSample {
  double v, u, sqrt_weight;
  template <class T>
  bool operator()(const T* theta, T* residual) const {
    residual[0] = sqrt_weight * (u - sja_deflection(theta[0], theta[1], v));
    return true;
  }
};

struct SjaSampleEiv {
  double v, u, sqrt_weight, inv_sqrt_ratio;
  template <class T>
  bool operator()(const T* theta, const T* v_true, T* residual) const {
    residual[0] = sqrt_weight * (u - sja_deflection(theta[0], theta[1], v_true[0]));
    residual[1] = sqrt_weight * inv_sqrt_ratio * (v - v_true[0]);
    return true;
  }
};

struct OpenLoopSegmentError {
  std::shared_ptr<const OpenLoopSegment> segment;
  Eigen::MatrixXd x_measured;  // K×n
  template <class T>
  bool operator()(T const* const* p, T* residual) const {
    const Eigen::Index K = x_measured.rows(), n = x_measured.cols();
    std::vector<T> x(static_cast<std::size_t>(K * n));
    predict_open_loop(*segment, p[0], p[1], p[2][0], p[3], x.data());
    for (Eigen::Index k = 0; k < K; ++k)
      for (Eigen::Index i = 0; i < n; ++i)
        residual[k * n + i] = x[static_cast<std::size_t>(k * n + i)] - x_measured(k, i);
    return true;
  }
};

/// Derivatives with respect to 8 parameters per pass (a segment of the bantam log has
/// 2·6 + 1 + 3 = 16, so two passes).
constexpr int kSegmentStride = 8;

}  // namespace

std::shared_ptr<const ResidualFunction> sja_sample_residual(double v, double u, double weight) {
  assert(v > 0.0 && weight > 0.0);
  auto* cost = new ceres::AutoDiffCostFunction<SjaSample, 1, 2>(new SjaSample{v, u, std::sqrt(weight)});
  return std::make_shared<CeresResidual>(std::unique_ptr<ceres::CostFunction>(cost));
}

std::shared_ptr<const ResidualFunction> sja_sample_residual_eiv(double v, double u, double weight,
                                                                double variance_ratio) {
  assert(v > 0.0 && weight > 0.0 && variance_ratio > 0.0);
  auto* cost = new ceres::AutoDiffCostFunction<SjaSampleEiv, 2, 2, 1>(
      new SjaSampleEiv{v, u, std::sqrt(weight), 1.0 / std::sqrt(variance_ratio)});
  return std::make_shared<CeresResidual>(std::unique_ptr<ceres::CostFunction>(cost));
}

std::shared_ptr<const ResidualFunction> open_loop_segment_residual(
    std::shared_ptr<const OpenLoopSegment> segment, Eigen::MatrixXd x_measured) {
  const Eigen::Index n = segment->A->rows(), m = segment->B->cols();
  assert(x_measured.rows() == segment->t.size() && x_measured.cols() == n);
  const auto residuals = static_cast<int>(x_measured.size());
  auto* cost = new ceres::DynamicAutoDiffCostFunction<OpenLoopSegmentError, kSegmentStride>(
      new OpenLoopSegmentError{std::move(segment), std::move(x_measured)});
  cost->AddParameterBlock(static_cast<int>(m));
  cost->AddParameterBlock(static_cast<int>(m));
  cost->AddParameterBlock(1);
  cost->AddParameterBlock(static_cast<int>(n));
  cost->SetNumResiduals(residuals);
  return std::make_shared<CeresResidual>(std::unique_ptr<ceres::CostFunction>(cost));
}

}  // namespace sjacert
