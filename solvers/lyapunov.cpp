#include "solvers/lyapunov.hpp"

#include <cassert>

namespace sjacert {

Eigen::MatrixXd continuous_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  assert(A.rows() == A.cols() && Q.rows() == A.rows() && Q.cols() == A.cols());
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n * n, n * n);
  // vec(AᵀP) = (I⊗Aᵀ) vec P,  vec(P A) = (Aᵀ⊗I) vec P  (column-major vec).
  for (Eigen::Index b = 0; b < n; ++b)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index k = 0; k < n; ++k) {
        K(b * n + i, b * n + k) += A(k, i);  // (Aᵀ)(i,k)
        K(b * n + i, k * n + i) += A(k, b);  // (Aᵀ)(b,k)
      }
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  const Eigen::VectorXd p = K.fullPivLu().solve(rhs);
  const Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  return 0.5 * (P + P.transpose());
}

}  // namespace sjacert
