#pragma once
/// The "actual" SJA parameter point θ* at which the certification is evaluated, and the
/// matrices it determines: λ = θ1*/θ̂1, Ω = B·diag(λ) (docs/paper-notes.md §1), X = Ω·K (eq. (18)).
/// θ2* does not enter Ω (only the constant offset that (10) differentiates away, and the guard).

#include <string>

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

/// θ* = θ̂ (the nominal point, X = I when B̂ = B has full row rank).
SjaParameters nominal_point(const Scenario& scenario);

/// θ*_j = θ̂_j·(1 + d_j) for θ1 and θ2 with the same relative deviation d (one per array).
/// Throws InputError naming `where` when d has the wrong length or some d_j ≤ −1 (≤ −100 %,
/// which would make θ* non-positive).
SjaParameters point_from_deviation(const Scenario& scenario, const Eigen::VectorXd& deviation,
                                   const std::string& where);

/// Checks an explicit θ* (lengths m, entries finite and positive); throws InputError naming
/// `where_theta1` / `where_theta2`.
void validate_point(const Scenario& scenario, const SjaParameters& theta_star,
                    const std::string& where_theta1, const std::string& where_theta2);

/// λ_j = θ1*_j / θ̂1_j.
Eigen::VectorXd parameter_ratios(const Scenario& scenario, const SjaParameters& theta_star);

/// Ω = B·diag(λ), n×m.
Eigen::MatrixXd omega_matrix(const Scenario& scenario, const SjaParameters& theta_star);

}  // namespace sjacert
