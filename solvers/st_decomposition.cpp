#include "solvers/st_decomposition.hpp"

#include "solvers/ldu_recurrence.hpp"
#include "solvers/option_check.hpp"

#include <cassert>
#include <cstdio>
#include <limits>

namespace sjacert {

void StDecompositionOptions::validate() const {
  option_check::require(pivot_tolerance_factor >= 0.0 && std::isfinite(pivot_tolerance_factor), "StDecompositionOptions",
                        "pivot_tolerance_factor", pivot_tolerance_factor, "must be finite and >= 0");
}

double st_pivot_threshold(const Eigen::Ref<const Eigen::MatrixXd>& X,
                          const StDecompositionOptions& options) {
  options.validate();
  const double norm_inf = X.size() == 0 ? 0.0 : X.cwiseAbs().rowwise().sum().maxCoeff();
  return options.pivot_tolerance_factor * static_cast<double>(X.rows()) *
         std::numeric_limits<double>::epsilon() * norm_inf;
}

std::string st_failure_message(int failed_minor, double pivot, double minor, double threshold) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "leading principal minor %d is not positive (pivot %.6g, minor %.6g, pivot "
                "threshold %.3g): no S*T factorization exists",
                failed_minor + 1, pivot, minor, threshold);
  return buffer;
}

StWorkspace::StWorkspace(Eigen::Index n)
    : n_(n),
      work_(n, n),
      L_(n, n),
      U_(n, n),
      L_inv_(n, n),
      S_(n, n),
      T_(n, n),
      S_inv_(n, n),
      tmp_(n, n),
      d_(n),
      minors_(n) {}

namespace {

/// The double policy of solvers/ldu_recurrence.hpp: pivots accepted above τ, divisions by a
/// pivot as products with its reciprocal.
struct ThresholdArithmetic {
  using S = double;
  double tau = 0.0;
  static double add(double a, double b) { return a + b; }
  static double sub(double a, double b) { return a - b; }
  static double mul(double a, double b) { return a * b; }
  static double negate(double a) { return -a; }
  static double constant(double x) { return x; }
  static double pivot(double d) { return 1.0 / d; }
  static double divide(double a, double inverse_pivot) { return a * inverse_pivot; }
  PivotStatus accept(double d) const { return d > tau ? PivotStatus::Positive : PivotStatus::NotPositive; }  // NaN fails
};

/// The workspace matrices as the recurrence's storage.
struct MatrixStore {
  const Eigen::Ref<const Eigen::MatrixXd>& x;
  Eigen::MatrixXd &up, &l, &u, &w, &t;
  Eigen::VectorXd &d, &m;
  double X(int i, int j) const { return x(i, j); }
  double& Up(int i, int j) { return up(i, j); }
  double& L(int i, int j) { return l(i, j); }
  double& U(int i, int j) { return u(i, j); }
  double& W(int i, int j) { return w(i, j); }
  double& T(int i, int j) { return t(i, j); }
  double& D(int k) { return d(k); }
  double& minors(int k) { return m(k); }
};

/// S⁻¹ as the storage of s_inverse_recurrence (W = L⁻¹ and the pivots from the recurrence).
struct InverseStore {
  const Eigen::MatrixXd &w;
  const Eigen::VectorXd &d;
  Eigen::MatrixXd& s_inv;
  double W(int i, int j) const { return w(i, j); }
  double D(int k) const { return d(k); }
  double& S_inv(int a, int b) { return s_inv(a, b); }
};

}  // namespace

StStatus StWorkspace::factor(const Eigen::Ref<const Eigen::MatrixXd>& X,
                             const StDecompositionOptions& options) {
  assert(X.rows() == n_ && X.cols() == n_);
  tau_ = st_pivot_threshold(X, options);
  L_.setIdentity();
  U_.setIdentity();
  L_inv_.setIdentity();
  T_.setIdentity();
  d_.setZero();
  minors_.setZero();
  MatrixStore store{X, work_, L_, U_, L_inv_, T_, d_, minors_};
  const LduOutcome outcome = ldu_recurrence(ThresholdArithmetic{tau_}, store, static_cast<int>(n_));
  failed_ = outcome.failed;
  if (outcome.pivots != PivotStatus::Positive) {
    status_ = StStatus::NonPositiveMinor;
    return status_;
  }
  // S = L·D·Lᵀ; S⁻¹ = L⁻ᵀ·D⁻¹·L⁻¹ by the recurrence the interval enclosures use
  // (solvers/ldu_recurrence.hpp); T = L⁻ᵀ·U comes from the factorization.
  tmp_.noalias() = L_ * d_.asDiagonal();
  S_.noalias() = tmp_ * L_.transpose();
  InverseStore inverse{L_inv_, d_, S_inv_};
  s_inverse_recurrence(ThresholdArithmetic{tau_}, inverse, static_cast<int>(n_));
  // Exact symmetry (the product above is symmetric up to rounding).
  const Eigen::Index n = n_;
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i) S_(j, i) = S_(i, j) = 0.5 * (S_(i, j) + S_(j, i));
  status_ = StStatus::Exists;
  return status_;
}

StDecomposition st_decompose(const Eigen::MatrixXd& X, const StDecompositionOptions& options) {
  assert(X.rows() == X.cols());
  const Eigen::Index n = X.rows();
  StDecomposition r;
  StWorkspace ws(n);
  r.status = ws.factor(X, options);
  r.failed_minor = ws.failed_minor();
  r.pivot_threshold = ws.pivot_threshold();
  r.minors.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) r.minors(k) = X.topLeftCorner(k + 1, k + 1).determinant();
  r.D = ws.D();
  r.L = ws.L();
  r.U = ws.U();
  if (!r.exists()) {
    const int k = r.failed_minor;
    r.message = st_failure_message(k, ws.D()(k), r.minors(k), r.pivot_threshold);
    return r;
  }
  r.S = ws.S();
  r.T = ws.T();
  r.S_inv = ws.S_inv();
  r.S_eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.S, Eigen::EigenvaluesOnly)
                        .eigenvalues();
  r.residual = (X - r.S * r.T).norm();
  const double x_norm = X.norm();
  r.relative_residual = x_norm > 0.0 ? r.residual / x_norm : r.residual;
  char buffer[160];
  std::snprintf(buffer, sizeof buffer,
                "all %d leading principal minors positive; ||X - S*T||_F = %.3g", static_cast<int>(n),
                r.residual);
  r.message = buffer;
  return r;
}

}  // namespace sjacert
