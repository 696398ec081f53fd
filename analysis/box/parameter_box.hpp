#pragma once
/// The parameter box of the envelope analysis (issue 4).
///
/// Θ(p) = { θ* : θ1_i*/θ̂1_i ∈ [1 − p·w⁻_i, 1 + p·w⁺_i] } (one common p; the weights w± default
/// to 1, giving the symmetric ±p box; θ2 ranges by the same p — it matters only for
/// simulation, since θ2 does not enter Ω = B·diag(λ), docs/paper-notes.md §1).  In λ = θ1*/θ̂1
/// coordinates the box is [1 − p w⁻, 1 + p w⁺].

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

/// Θ(p) in λ coordinates.
struct ParameterBox {
  double p = 0.0;                   ///< the common deviation
  Eigen::VectorXd lambda_lo;        ///< 1 − p w⁻ (m)
  Eigen::VectorXd lambda_hi;        ///< 1 + p w⁺ (m)
  RelativeBounds theta2_deviation;  ///< θ2*/θ̂2 bounds (simulation only)
};

/// Shape of the box: relative weights of the lower and upper deviation per array; empty means
/// all ones (the symmetric box).
struct BoxShape {
  Eigen::VectorXd minus;
  Eigen::VectorXd plus;
};

/// [1 − p w⁻, 1 + p w⁺] for m arrays.
struct LambdaBounds {
  Eigen::VectorXd lo, hi;
};

/// The λ bounds of Θ(p) for m arrays.  Throws InputError when p < 0 or is not finite, a weight
/// is negative, the weights are not m, or p·w⁻ ≥ 1 (a non-positive θ1*).
LambdaBounds lambda_bounds(Eigen::Index m, double p, const BoxShape& shape = {});

/// Θ(p) for a scenario (the checks of lambda_bounds).
ParameterBox deviation_box(const Scenario& scenario, double p, const BoxShape& shape = {});

/// The scenario's own box, [1 − d⁻_i, 1 + d⁺_i] with d± = uncertainty.theta1;
/// p = max_i max(d⁻_i, d⁺_i).
ParameterBox scenario_box(const Scenario& scenario);

}  // namespace sjacert
