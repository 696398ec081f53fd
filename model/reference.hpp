#pragma once
/// Reference input δ(t) and the exact derivatives of the reference model (7).

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

/// δ, δ', δ'' at time t.  A step has zero derivatives away from its jump (the jump itself is
/// a distribution that the bounds of Assumption 2 exclude).
struct ReferenceSignal {
  double value = 0.0;
  double rate = 0.0;
  double acceleration = 0.0;
};

ReferenceSignal reference_signal(const ReferenceInput& input, double t);

/// δ(t) alone: the same value as reference_signal(input, t).value, without the derivatives.
double reference_value(const ReferenceInput& input, double t);

/// x_m', x_m'', x_m''' from the model: x_m'' = A_m x_m' + B_m δ', x_m''' = A_m x_m'' + B_m δ''.
struct ReferenceDerivatives {
  Eigen::VectorXd xm_dot, xm_ddot, xm_dddot;
};

ReferenceDerivatives reference_derivatives(const ReferenceModel& model, const Eigen::VectorXd& xm,
                                           double t);

}  // namespace sjacert
