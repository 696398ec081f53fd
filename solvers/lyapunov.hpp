#pragma once
/// The continuous Lyapunov equation Aᵀ P + P A + Q = 0.
///
/// For a Hurwitz A and a symmetric positive definite Q its solution P = ∫₀^∞ e^{Aᵀt} Q e^{At} dt
/// is unique, symmetric and positive definite, and V(x) = xᵀPx decreases along ẋ = A x
/// (V̇ = −xᵀQx).  Solved in Kronecker form, (I⊗Aᵀ + Aᵀ⊗I) vec P = −vec Q, by a full-pivoting LU:
/// n² unknowns, meant for the small n of a reference model (n ≤ 10 or so), not for large systems
/// (Bartels–Stewart would be the choice there).  The result is symmetrized, ½(P + Pᵀ).

#include <Eigen/Dense>

namespace sjacert {

/// P with Aᵀ P + P A + Q = 0.  A and Q square of the same size (asserted); A should be Hurwitz
/// (otherwise the system may be singular and P meaningless: the caller checks the spectrum).
Eigen::MatrixXd continuous_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

}  // namespace sjacert
