#include "analysis/closed_loop.hpp"

#include "model/allocation.hpp"
#include "model/gust.hpp"
#include "model/reference.hpp"
#include "model/sja_actuator.hpp"

namespace sjacert {

ClosedLoop::ClosedLoop(const Scenario& scenario, const SjaParameters& theta_true)
    : scenario_(scenario),
      n_(scenario.n()),
      m_(scenario.m()),
      K_(allocation_matrix(scenario)),
      ks_plus_one_(scenario.gains.k_s.array() + 1.0),
      theta1_true_(theta_true.theta1),
      theta2_true_(theta_true.theta2),
      e0_(scenario.x0 - scenario.xm0),
      mu1_sign_(scenario.controller.mu1_sign == Mu1Sign::Convergent ? 1.0 : -1.0),
      mu_(scenario.n()) {
  signals_.e.resize(n_);
  signals_.u_d.resize(m_);
  signals_.v.resize(m_);
  signals_.u.resize(m_);
  signals_.f.resize(n_);
  signals_.clipped.resize(m_);
}

Eigen::VectorXd ClosedLoop::initial_state() const {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(4 * n_);
  y.segment(0, n_) = scenario_.x0;
  y.segment(n_, n_) = scenario_.xm0;
  return y;
}

void ClosedLoop::derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dydt) {
  const auto x = y.segment(0, n_);
  const auto xm = y.segment(n_, n_);
  const auto int_e = y.segment(2 * n_, n_);
  const auto mu1 = y.segment(3 * n_, n_);
  ClosedLoopSignals& s = signals_;
  const Scenario& sc = scenario_;

  s.e = x - xm;
  // μ0 − μ1 with μ0 = −(k_s + I)[e − e(0) + γ ∫e]  (PAPER-NOTES §2)
  mu_ = -(ks_plus_one_.array() * (s.e - e0_ + sc.gains.gamma * int_e).array()).matrix() - mu1;
  s.u_d.noalias() = K_ * mu_;  // (15)
  for (int i = 0; i < m_; ++i) {
    bool clipped = false;
    const double ud = sja_guard(s.u_d(i), sc.theta_hat.theta2(i), sc.controller.epsilon_sat, clipped);
    s.clipped(i) = clipped;
    s.u_d(i) = ud;
    s.v(i) = sja_inverse(sc.theta_hat.theta1(i), sc.theta_hat.theta2(i), ud);   // (5)
    s.u(i) = sja_deflection(theta1_true_(i), theta2_true_(i), s.v(i));        // (2)
  }
  gust_force(sc.gust, t, s.f);  // (4)

  auto dx = dydt.segment(0, n_);
  dx.noalias() = sc.A * x;
  dx.noalias() += sc.B * s.u;
  dx += s.f;  // (1)
  auto dxm = dydt.segment(n_, n_);
  dxm.noalias() = sc.reference.A_m * xm;
  dxm += sc.reference.B_m * reference_signal(sc.reference.input, t).value;  // (7)
  dydt.segment(2 * n_, n_) = s.e;
  // μ1' = ±β sgn(e), (16); sgn(0) = 0.
  for (int i = 0; i < n_; ++i) {
    const double sgn = (s.e(i) > 0.0) - (s.e(i) < 0.0);
    dydt(3 * n_ + i) = mu1_sign_ * sc.gains.beta(i) * sgn;
  }
}

}  // namespace sjacert
