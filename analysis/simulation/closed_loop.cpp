#include "analysis/simulation/closed_loop.hpp"

#include "model/allocation.hpp"
#include <limits>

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
      lambda_(theta_true.theta1.cwiseQuotient(scenario.theta_hat.theta1)),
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
  const int n = n_;
  const double* x = y.data();
  double* dx = dydt.data();
  control(x, x + n, x + 2 * n, x + 3 * n);
  plant(t, x, x + n, signals_.u.data(), dx, dx + n);
  const double* __restrict e = signals_.e.data();
  const double* __restrict beta = scenario_.gains.beta.data();
  double* __restrict d_int_e = dx + 2 * n;
  double* __restrict dmu1 = dx + 3 * n;
  const double sign = mu1_sign_;
  for (int i = 0; i < n; ++i) {
    d_int_e[i] = e[i];
    // μ1' = ±β sgn(e), (16); sgn(0) = 0.
    dmu1[i] = sign * beta[i] * static_cast<double>((e[i] > 0.0) - (e[i] < 0.0));
  }
}

// Written as plain loops over the column-major storage: for these tiny dynamic sizes each
// Eigen expression costs more in size and aliasing bookkeeping than in arithmetic, and these
// functions are the whole cost of a simulation.  Local restrict-qualified pointers: the stores
// cannot alias the inputs, which lets the compiler keep the loop operands in registers.
void ClosedLoop::control(const double* __restrict x, const double* __restrict xm, const double* __restrict int_e,
                         const double* __restrict mu1) {
  const int n = n_, m = m_;
  const Scenario& sc = scenario_;
  ClosedLoopSignals& s = signals_;
  const double gamma = sc.gains.gamma, eps_sat = sc.controller.epsilon_sat;
  const double* __restrict ks1 = ks_plus_one_.data();
  const double* __restrict e0 = e0_.data();
  const double* __restrict K = K_.data();
  const double* __restrict th1_hat = sc.theta_hat.theta1.data();
  const double* __restrict th2_hat = sc.theta_hat.theta2.data();
  const double* __restrict lambda = lambda_.data();
  const double* __restrict th2 = theta2_true_.data();
  double* __restrict e = s.e.data();
  double* __restrict mu = mu_.data();
  double* __restrict ud_out = s.u_d.data();
  double* __restrict v_out = s.v.data();
  double* __restrict u_out = s.u.data();
  bool* __restrict clipped_out = s.clipped.data();

  for (int i = 0; i < n; ++i) {
    e[i] = x[i] - xm[i];
    // μ0 − μ1 with μ0 = −(k_s + I)[e − e(0) + γ ∫e]  (docs/paper-notes.md §2)
    mu[i] = -ks1[i] * (e[i] - e0[i] + gamma * int_e[i]) - mu1[i];
  }
  for (int j = 0; j < m; ++j) {
    double ud = 0.0;
    for (int i = 0; i < n; ++i) ud += K[j + i * m] * mu[i];  // (15)
    const GuardedCommand guarded = sja_guard(ud, th2_hat[j], eps_sat);  // (6)
    ud = guarded.u_d;
    clipped_out[j] = guarded.clipped;
    ud_out[j] = ud;
    v_out[j] = sja_inverse(th1_hat[j], th2_hat[j], ud);  // (5), reported
    // (2) with v from (5), in the division-free form u = θ2* − (θ1*/θ̂1)(θ̂2 − u_d): the same
    // value in exact arithmetic, and the form of the batched kernel, so that both paths
    // follow the same trajectory bit for bit.
    u_out[j] = sja_deflection_through_inverse(lambda[j], th2[j], th2_hat[j], ud);
  }
}

void ClosedLoop::plant(double t, const double* __restrict x, const double* __restrict xm, const double* __restrict u,
                       double* __restrict dx, double* __restrict dxm) {
  const int n = n_, m = m_;
  const Scenario& sc = scenario_;
  // δ(t) and the gust profile: RK4 evaluates each time twice (stages 2–3, stage 4 and the next
  // step's stage 1), so the last time's values are reused.
  if (t != cached_t_) {
    cached_t_ = t;
    cached_delta_ = reference_value(sc.reference.input, t);
    cached_gust_ = gust_value(sc.gust, t);
  }
  const double* __restrict A = sc.A.data();
  const double* __restrict B = sc.B.data();
  const double* __restrict Am = sc.reference.A_m.data();
  const double* __restrict Bm = sc.reference.B_m.data();
  const double* __restrict g = sc.gust.enabled ? sc.gust.direction.data() : nullptr;
  double* __restrict f_out = signals_.f.data();
  for (int i = 0; i < n; ++i) {
    f_out[i] = g ? g[i] * cached_gust_ : 0.0;  // (4)
    double ax = f_out[i], am = Bm[i] * cached_delta_;
    for (int k = 0; k < n; ++k) {
      ax += A[i + k * n] * x[k];
      am += Am[i + k * n] * xm[k];
    }
    for (int j = 0; j < m; ++j) ax += B[i + j * n] * u[j];
    dx[i] = ax;    // (1)
    dxm[i] = am;   // (7)
  }
}

}  // namespace sjacert
