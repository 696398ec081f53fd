#include "solvers/matrix_exponential.hpp"

#include <cassert>
#include <complex>

#include <unsupported/Eigen/MatrixFunctions>

#include "solvers/option_check.hpp"

namespace sjacert {

void MatrixExponentialOptions::validate() const {
  option_check::require(max_eigenvector_condition >= 1.0, "MatrixExponentialOptions", "max_eigenvector_condition",
                        max_eigenvector_condition, "must be at least 1 (inf: the eigendecomposition whenever it exists)");
}

MatrixExponential::MatrixExponential(const Eigen::MatrixXd& A, const MatrixExponentialOptions& options) : A_(A) {
  options.validate();
  assert(A.rows() == A.cols());
  Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  if (es.info() == Eigen::Success) {
    V_ = es.eigenvectors();
    lambda_ = es.eigenvalues();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(V_);
    const auto& sv = svd.singularValues();
    diagonal_ = sv.size() > 0 && sv(sv.size() - 1) > 0.0 &&
                sv(0) / sv(sv.size() - 1) < options.max_eigenvector_condition;
    if (diagonal_) V_inv_ = V_.inverse();
  }
}

Eigen::VectorXd MatrixExponential::apply(double s, const Eigen::VectorXd& x) const {
  if (x.size() == 0) return x;
  if (diagonal_) {
    Eigen::VectorXcd w = V_inv_ * x.cast<std::complex<double>>();
    for (Eigen::Index i = 0; i < w.size(); ++i) w(i) *= std::exp(lambda_(i) * s);
    return (V_ * w).real();
  }
  const Eigen::MatrixXd E = (A_ * s).exp();
  return E * x;
}

}  // namespace sjacert
