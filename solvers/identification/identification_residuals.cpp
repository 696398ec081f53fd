#include "solvers/identification/identification_residuals.hpp"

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

struct OneStepError {
  std::shared_ptr<const SampledLog> log;
  template <class T>
  bool operator()(T const* const* p, T* residual) const {
    const Eigen::Index K = log->samples(), n = log->x.cols();
    predict_one_step(*log, p[0], p[1], p[2][0], residual);
    for (Eigen::Index k = 0; k + 1 < K; ++k)
      for (Eigen::Index i = 0; i < n; ++i) residual[k * n + i] -= log->x(k + 1, i);
    return true;
  }
};

/// Derivatives with respect to 8 parameters per pass (bantam has 2·6 + 1 = 13, so two passes
/// over the recursion, which is linear in all of them).
constexpr int kOneStepStride = 8;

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

std::shared_ptr<const ResidualFunction> one_step_residual(std::shared_ptr<const SampledLog> log) {
  assert(!log->plants.empty() && log->samples() >= 2);
  const Eigen::Index n = log->x.cols(), m = log->w.cols();
  const auto residuals = static_cast<int>((log->samples() - 1) * n);
  auto* cost = new ceres::DynamicAutoDiffCostFunction<OneStepError, kOneStepStride>(new OneStepError{std::move(log)});
  cost->AddParameterBlock(static_cast<int>(m));
  cost->AddParameterBlock(static_cast<int>(m));
  cost->AddParameterBlock(1);
  cost->SetNumResiduals(residuals);
  return std::make_shared<CeresResidual>(std::unique_ptr<ceres::CostFunction>(cost));
}

}  // namespace sjacert
