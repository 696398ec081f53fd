#include "analysis/region/guard_bound.hpp"

#include <cmath>
#include <complex>
#include <limits>

#include <fmt/format.h>

#include "model/gust.hpp"
#include "model/reference.hpp"

namespace sjacert {

namespace {

using cd = std::complex<double>;

/// ‖x‖_P = √(xᵀPx).
double p_norm(const Eigen::MatrixXd& P, const Eigen::VectorXd& x) { return std::sqrt(std::max(0.0, x.dot(P * x))); }

}  // namespace

Eigen::MatrixXd lyapunov_solution(const Eigen::MatrixXd& A_m) {
  const Eigen::Index n = A_m.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n * n, n * n);
  // vec(A_mᵀP) = (I⊗A_mᵀ) vec P,  vec(P A_m) = (A_mᵀ⊗I) vec P  (column-major vec).
  for (Eigen::Index b = 0; b < n; ++b)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index k = 0; k < n; ++k) {
        K(b * n + i, b * n + k) += A_m(k, i);
        K(b * n + i, k * n + i) += A_m(k, b);
      }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(I.data(), n * n);
  const Eigen::VectorXd p = K.fullPivLu().solve(rhs);
  const Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  return 0.5 * (P + P.transpose());
}

GuardBoundModel::GuardBoundModel(const Scenario& s) : scenario_(s) {
  const Eigen::Index n = s.n();
  const Eigen::MatrixXd& A_m = s.reference.A_m;
  A_minus_Am_ = s.A - A_m;
  periodic_ = Eigen::VectorXcd::Zero(n);
  constant_after_ = Eigen::VectorXd::Zero(n);
  gust_extreme_ = s.gust.enabled ? Eigen::VectorXd(s.gust.direction * (s.gust.U_ds / s.gust.V0))
                                 : Eigen::VectorXd(Eigen::VectorXd::Zero(n));

  const Eigen::VectorXcd eig = A_m.eigenvalues();
  stable_ = n > 0 && (eig.real().array() < 0.0).all();
  if (!stable_) return;
  const Eigen::MatrixXd P = lyapunov_solution(A_m);
  P_inv_ = P.inverse();

  const ReferenceInput& in = s.reference.input;
  switch (in.kind) {
    case ReferenceInput::Kind::Sine: {
      const cd jw(0.0, in.frequency);
      const Eigen::MatrixXcd J = jw * Eigen::MatrixXcd::Identity(n, n) - A_m.cast<cd>();
      const cd u = in.amplitude * std::exp(cd(0.0, in.phase));
      const Eigen::VectorXcd x_hat = J.fullPivLu().solve(s.reference.B_m.cast<cd>() * u);
      const Eigen::VectorXcd c_hat = A_minus_Am_.cast<cd>() * x_hat - s.reference.B_m.cast<cd>() * u;
      if (in.frequency != 0.0) {
        periodic_ = c_hat;
        rotating_ = true;
      } else {
        constant_after_ = c_hat.imag();  // δ ≡ a sin φ: x_p and the part are constants
      }
      rho_tr_ = p_norm(P, s.xm0 - x_hat.imag());
      break;
    }
    case ReferenceInput::Kind::Step: {
      const Eigen::VectorXd x_ss = -A_m.fullPivLu().solve(s.reference.B_m * in.amplitude);
      constant_after_ = A_minus_Am_ * x_ss - s.reference.B_m * in.amplitude;
      if (in.step_time > 0.0) {
        constant_before_zero_ = true;
        rho_tr_ = p_norm(P, s.xm0) + p_norm(P, x_ss);
      } else {
        rho_tr_ = p_norm(P, s.xm0 - x_ss);
      }
      break;
    }
    case ReferenceInput::Kind::Zero:
      rho_tr_ = p_norm(P, s.xm0);
      break;
  }
}

GuardBound GuardBoundModel::evaluate(const SjaParameters& theta, const Eigen::MatrixXd& K,
                                     const Eigen::MatrixXd& X) const {
  const Scenario& s = scenario_;
  const Eigen::Index n = s.n(), m = s.m();
  GuardBound g;
  g.ceiling = s.theta_hat.theta2.array() - s.controller.epsilon_sat;
  const Eigen::VectorXd lambda = theta.theta1.cwiseQuotient(s.theta_hat.theta1);
  g.d0 = s.B * (theta.theta2 - lambda.cwiseProduct(s.theta_hat.theta2));

  // N(0) and N_d(0) exactly, from the model (7) and the gust (4).
  const ReferenceDerivatives rd = reference_derivatives(s.reference, s.xm0, 0.0);
  const double delta0 = reference_signal(s.reference.input, 0.0).value;
  const GustProfile gust0 = gust_profile(s.gust, 0.0);
  const Eigen::VectorXd g_dir = s.gust.enabled ? s.gust.direction : Eigen::VectorXd::Zero(n);
  g.N0 = A_minus_Am_ * s.xm0 - s.reference.B_m * delta0 + g_dir * gust0.value + g.d0;
  g.Nd0 = s.A * rd.xm_dot - rd.xm_ddot + g_dir * gust0.rate;

  if (!stable_) {
    g.status = GuardBoundStatus::ReferenceUnstable;
    g.message = "the reference model A_m is not Hurwitz: x_m(t) is unbounded (Assumption 2), no guard bound";
    g.headroom = -std::numeric_limits<double>::infinity();
    return g;
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(X);
  if (!lu.isInvertible()) {
    g.status = GuardBoundStatus::SingularX;
    g.message = "X = Omega K is singular: mu is not determined by z, no guard bound";
    g.headroom = -std::numeric_limits<double>::infinity();
    return g;
  }
  // F = K X⁻¹: solve Xᵀ Fᵀ = Kᵀ.
  g.F = X.transpose().fullPivLu().solve(K.transpose()).transpose();
  const Eigen::MatrixXd G = s.A + s.gains.gamma * Eigen::MatrixXd::Identity(n, n);
  g.a.resize(2 * n, m);
  g.a.topRows(n) = -G.transpose() * g.F.transpose();
  g.a.bottomRows(n) = g.F.transpose();

  g.signal_constant = -(g.F * g.d0);
  g.signal_periodic.resize(m);
  g.signal_transient.resize(m);
  g.signal_gust.resize(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::RowVectorXd Fi = g.F.row(i);
    if (rotating_) {
      g.signal_periodic(i) = std::abs((Fi.cast<cd>() * periodic_)(0));
    } else {
      const double after = -Fi.dot(constant_after_);
      g.signal_periodic(i) = constant_before_zero_ ? std::max(0.0, after) : after;
    }
    const Eigen::VectorXd c = A_minus_Am_.transpose() * Fi.transpose();
    g.signal_transient(i) = rho_tr_ * std::sqrt(std::max(0.0, c.dot(P_inv_ * c)));
    g.signal_gust(i) = std::max(0.0, -Fi.dot(gust_extreme_));
  }
  g.signal = g.signal_constant + g.signal_periodic + g.signal_transient + g.signal_gust;
  g.headroom = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < m; ++i) {
    const double h = (g.ceiling(i) - g.signal(i)) / g.ceiling(i);
    if (h < g.headroom) {
      g.headroom = h;
      g.tightest_array = static_cast<int>(i);
    }
  }
  g.message = fmt::format(
      "u_d = K X^-1 ([-G, I] z - N(t)); signal bound b_i (sum of exact sups of the parts, Lyapunov bound of the "
      "reference transient); tightest array {}: headroom {:.4g} of its ceiling",
      g.tightest_array + 1, g.headroom);
  return g;
}

}  // namespace sjacert
