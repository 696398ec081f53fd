#pragma once
/// The control allocation K of (15): u_d = K (μ0 − μ1).

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

/// K = Ω̂⁺ with Ω̂ = B̂ (λ̂ = 1) unless the scenario gives K explicitly (m×n).
/// Throws InputError when B̂ does not have full row rank (then Ω̂Ω̂⁺ ≠ I and no K can make
/// X = Ω K the identity at the nominal point).
Eigen::MatrixXd allocation_matrix(const Scenario& scenario);

/// Numerical rank of a matrix with the threshold max(rows, cols)·ε_machine·σ_max
/// (the LAPACK/NumPy convention).
int numerical_rank(const Eigen::MatrixXd& matrix);

}  // namespace sjacert
