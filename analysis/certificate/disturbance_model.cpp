#include "analysis/certificate/disturbance_model.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "model/gust.hpp"
#include "model/reference.hpp"

namespace sjacert {

namespace {
using cd = std::complex<double>;
}  // namespace

double sinusoid_amplitude(const Eigen::Ref<const Eigen::MatrixXd>& P) {
  const double a = P.col(0).squaredNorm(), c = P.col(1).squaredNorm(), b = P.col(0).dot(P.col(1));
  const double h = 0.5 * (a - c);
  return std::sqrt(std::max(0.0, 0.5 * (a + c) + std::sqrt(h * h + b * b)));
}

DisturbanceModel::DisturbanceModel(const Scenario& s)
    : A_(s.A), A_m_(s.reference.A_m), B_m_(s.reference.B_m), input_(s.reference.input),
      n_(s.n()), prop_(s.reference.A_m) {
  const ReferenceInput& in = input_;
  xp_hat_ = Eigen::VectorXcd::Zero(n_);
  switch (in.kind) {
    case ReferenceInput::Kind::Sine: {
      omega_ = in.frequency;
      const cd jw(0.0, omega_);
      const Eigen::MatrixXcd M = jw * Eigen::MatrixXcd::Identity(n_, n_) - A_m_.cast<cd>();
      xp_hat_ = M.fullPivLu().solve(B_m_.cast<cd>() * (in.amplitude * std::exp(cd(0.0, in.phase))));
      // x_p(t) = Im(x̂ e^{jωt}); N_p = Im(c e^{jωt}), c = jω(A − jωI)x̂; Ṅ_p: jω c.
      const Eigen::VectorXcd c = jw * ((A_.cast<cd>() - jw * Eigen::MatrixXcd::Identity(n_, n_)) * xp_hat_);
      const Eigen::VectorXcd cd_ = jw * c;
      Np_.resize(n_, 2);
      Np_.col(0) = c.real();  // Im(c e^{jωt}) = Re(c) sin ωt + Im(c) cos ωt
      Np_.col(1) = c.imag();
      Ndp_.resize(n_, 2);
      Ndp_.col(0) = cd_.real();
      Ndp_.col(1) = cd_.imag();
      transient0_ = s.xm0 - xp_hat_.imag();
      final_t0_ = 0.0;
      final_x0_ = transient0_;
      break;
    }
    case ReferenceInput::Kind::Step: {
      Np_ = Ndp_ = Eigen::MatrixXd::Zero(n_, 2);
      step_time_ = std::max(0.0, in.step_time);
      x_ss_ = -A_m_.fullPivLu().solve(B_m_ * in.amplitude);
      const Eigen::VectorXd x_at_step = prop_.apply(step_time_, s.xm0);
      transient0_ = s.xm0;
      final_t0_ = step_time_;
      final_x0_ = x_at_step - x_ss_;
      has_step_ = true;
      break;
    }
    case ReferenceInput::Kind::Zero:
      Np_ = Ndp_ = Eigen::MatrixXd::Zero(n_, 2);
      transient0_ = s.xm0;
      final_t0_ = 0.0;
      final_x0_ = s.xm0;
      break;
  }
  if (s.gust.enabled) {
    gust_ = true;
    g_ = s.gust.direction;
    onset_ = s.gust.onset;
    end_ = onset_ + gust_duration(s.gust);
    a_ = s.gust.U_ds / (2.0 * s.gust.V0);
    w_ = std::numbers::pi * s.gust.V0 / s.gust.H;
  }
  C_N_ = (A_ - A_m_) * A_m_;
  C_dN_ = C_N_ * A_m_;
}

double DisturbanceModel::events_end() const {
  double e = 0.0;
  if (gust()) e = std::max(e, end_);
  if (has_step()) e = std::max(e, step_time_);
  return e;
}

Eigen::VectorXd DisturbanceModel::final_transient(double t) const { return prop_.apply(t - final_t0_, final_x0_); }

Eigen::VectorXd DisturbanceModel::transient(double t, const DisturbanceSegment& seg) const {
  if (input_.kind == ReferenceInput::Kind::Step && (seg.after_step || step_time_ <= 0.0))
    return prop_.apply(t - final_t0_, final_x0_);
  return prop_.apply(t, transient0_);
}

double DisturbanceModel::gust_derivative_bound(int k) const {
  if (!gust()) return 0.0;
  return g_.norm() * a_ * std::pow(w_, k);
}

Eigen::VectorXd DisturbanceModel::evaluate(double t, const DisturbanceSegment& seg) const {
  Eigen::VectorXd x;
  double d = 0.0, d1 = 0.0, d2 = 0.0;
  switch (input_.kind) {
    case ReferenceInput::Kind::Sine: {
      const cd e = std::exp(cd(0.0, omega_ * t));
      x = (xp_hat_ * e).imag() + prop_.apply(t, transient0_);
      const ReferenceSignal r = reference_signal(input_, t);
      d = r.value;
      d1 = r.rate;
      d2 = r.acceleration;
      break;
    }
    case ReferenceInput::Kind::Step:
      if (seg.after_step || step_time_ <= 0.0) {
        x = x_ss_ + prop_.apply(t - final_t0_, final_x0_);
        d = input_.amplitude;
      } else {
        x = prop_.apply(t, transient0_);
      }
      break;
    case ReferenceInput::Kind::Zero:
      x = prop_.apply(t, transient0_);
      break;
  }
  const Eigen::VectorXd xd = A_m_ * x + B_m_ * d;
  const Eigen::VectorXd xdd = A_m_ * xd + B_m_ * d1;
  const Eigen::VectorXd xddd = A_m_ * xdd + B_m_ * d2;
  Eigen::VectorXd v(2 * n_);
  v.head(n_) = A_ * xd - xdd;
  v.tail(n_) = A_ * xdd - xddd;
  if (gust_ && seg.in_gust) {
    // The closed form of model/gust.hpp on the closed interval [onset, end].
    const double phase = w_ * (t - onset_);
    v.head(n_) += g_ * (a_ * w_ * std::sin(phase));
    v.tail(n_) += g_ * (a_ * w_ * w_ * std::cos(phase));
  }
  return v;
}

}  // namespace sjacert
