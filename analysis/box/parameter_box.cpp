#include "analysis/box/parameter_box.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert {

LambdaBounds lambda_bounds(Eigen::Index m, double p, const BoxShape& shape) {
  if (!(p >= 0.0) || !std::isfinite(p)) fail_constraint("", "deviation", p, "must be a finite number >= 0");
  const Eigen::VectorXd wm = shape.minus.size() ? shape.minus : Eigen::VectorXd::Ones(m);
  const Eigen::VectorXd wp = shape.plus.size() ? shape.plus : Eigen::VectorXd::Ones(m);
  if (wm.size() != m || wp.size() != m)
    throw InputError("box shape", fmt::format("expected {} weights (one per SJA array)", m));
  if ((wm.array() < 0.0).any() || (wp.array() < 0.0).any()) throw InputError("box shape", "weights must be >= 0");
  LambdaBounds b{Eigen::VectorXd::Ones(m) - p * wm, Eigen::VectorXd::Ones(m) + p * wp};
  if ((b.lo.array() <= 0.0).any())
    fail_constraint("", "deviation", p, "makes theta1* <= 0 (p * weight must stay below 1)");
  return b;
}

ParameterBox deviation_box(const Scenario& s, double p, const BoxShape& shape) {
  ParameterBox b;
  b.p = p;
  LambdaBounds l = lambda_bounds(s.m(), p, shape);
  b.lambda_lo = std::move(l.lo);
  b.lambda_hi = std::move(l.hi);
  b.theta2_deviation = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), std::min(p, 0.999)));
  return b;
}

ParameterBox scenario_box(const Scenario& s) {
  const RelativeBounds& d = s.uncertainty.theta1;
  ParameterBox b;
  b.p = d.max_deviation();
  b.lambda_lo = Eigen::VectorXd::Ones(s.m()) - d.minus;
  b.lambda_hi = Eigen::VectorXd::Ones(s.m()) + d.plus;
  b.theta2_deviation = s.uncertainty.theta2;
  return b;
}

}  // namespace sjacert
