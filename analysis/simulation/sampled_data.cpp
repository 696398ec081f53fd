#include "analysis/simulation/sampled_data.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "analysis/simulation/closed_loop.hpp"
#include "analysis/simulation/run_record.hpp"
#include "analysis/simulation/step_stability.hpp"
#include "model/allocation.hpp"
#include "model/validation.hpp"
#include "solvers/ode.hpp"

namespace sjacert {

namespace {

/// The plant (1) and the reference model (7), y = [x; x_m], with the deflections the arrays hold.
class HeldPlant final : public OdeSystem {
 public:
  HeldPlant(ClosedLoop& loop, int n) : loop_(loop), n_(n) {}
  const double* u = nullptr;  ///< the held deflections (m)
  void derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dydt) override {
    loop_.plant(t, y.data(), y.data() + n_, u, dydt.data(), dydt.data() + n_);
  }

 private:
  ClosedLoop& loop_;
  int n_;
};

ClosedLoopSignals sized_signals(int n, int m) {
  ClosedLoopSignals s;
  s.e = Eigen::VectorXd::Zero(n);
  s.f = Eigen::VectorXd::Zero(n);
  s.u_d = Eigen::VectorXd::Zero(m);
  s.v = Eigen::VectorXd::Zero(m);
  s.u = Eigen::VectorXd::Zero(m);
  s.clipped = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(m, false);
  return s;
}

/// RK4 at the step h for the modes of A and A_m (the controller is not integrated).
StepStability plant_step_stability(const Scenario& sc, double h) {
  Eigen::VectorXcd modes(2 * sc.n());
  modes << Eigen::EigenSolver<Eigen::MatrixXd>(sc.A, false).eigenvalues(),
      Eigen::EigenSolver<Eigen::MatrixXd>(sc.reference.A_m, false).eigenvalues();
  return h <= max_stable_rk4_step(modes) ? StepStability::Stable : StepStability::Unstable;
}

}  // namespace

double sampled_spectral_radius(const Scenario& sc, const Eigen::VectorXd& lambda, double Ts, double tau) {
  const int n = sc.n(), m = sc.m();
  auto d = static_cast<long>(std::floor(tau / Ts));
  double r = tau - static_cast<double>(d) * Ts;
  if (r >= Ts) {  // rounding
    ++d;
    r = 0.0;
  }
  r = std::max(r, 0.0);
  const long size = 2L * n + (d + 1) * m;
  if (size > kMaxSampledMapSize) return std::numeric_limits<double>::quiet_NaN();
  // u_k = F [x_k; ∫e_k]
  Eigen::MatrixXd F(m, 2 * n);
  const Eigen::VectorXd ks1 = sc.gains.k_s.array() + 1.0;
  F.leftCols(n) = -(lambda.asDiagonal() * allocation_matrix(sc) * ks1.asDiagonal());
  F.rightCols(n) = sc.gains.gamma * F.leftCols(n);
  auto propagators = [&](double h) {  // Φ(h), Γ(h)
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
    M.topLeftCorner(n, n) = sc.A;
    M.topRightCorner(n, m) = sc.B;
    const Eigen::MatrixXd E = (M * h).exp();
    return std::pair<Eigen::MatrixXd, Eigen::MatrixXd>{E.topLeftCorner(n, n), E.topRightCorner(n, m)};
  };
  const auto [Phi, G] = propagators(Ts);
  const auto [Phi_r, G_r] = propagators(r);
  const auto [Phi_rest, G_rest] = propagators(Ts - r);
  (void)G;
  (void)Phi_r;
  // z = [x; ∫e; q_0 … q_d], q_j = u_{k−1−j}.
  const auto N = static_cast<Eigen::Index>(size);
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(N, N);
  auto q = [&](long j) { return static_cast<Eigen::Index>(2 * n + j * m); };
  Z.topLeftCorner(n, n) = Phi;
  Z.block(0, q(d), n, m) += Phi_rest * G_r;  // u_{k−d−1} on [t_k, t_k + r)
  if (d == 0) Z.topLeftCorner(n, 2 * n) += G_rest * F;  // u_k on [t_k + r, t_{k+1})
  else Z.block(0, q(d - 1), n, m) += G_rest;            // u_{k−d}
  Z.block(n, 0, n, n) = Ts * Eigen::MatrixXd::Identity(n, n);  // ∫e += T_s e_k
  Z.block(n, n, n, n) = Eigen::MatrixXd::Identity(n, n);
  Z.block(q(0), 0, m, 2 * n) = F;  // the command of this sample joins the queue
  for (long j = 1; j <= d; ++j) Z.block(q(j), q(j - 1), m, m) = Eigen::MatrixXd::Identity(m, m);
  return Z.eigenvalues().cwiseAbs().maxCoeff();
}

double effective_sample_period(const Scenario& sc, const SimulationSettings& settings) {
  return sc.controller.sample_period > 0.0 ? sc.controller.sample_period : rk4_run_step(settings);
}

SimulationResult simulate_sampled(const Scenario& sc, const SjaParameters& theta_true,
                                  const SimulationOptions& options) {
  SimulationResult result;
  result.theta = theta_true;
  result.settings = options.settings;
  result.settings.integrator = Integrator::Rk4;  // between the samples, whatever was configured
  const SimulationSettings& cfg = result.settings;
  const double T = cfg.horizon, h_max = cfg.step;
  const double Ts = effective_sample_period(sc, cfg), tau = sc.controller.delay;
  // Every sample and every arrival ends a step: at most 2⌈T/T_s⌉ + ⌈T/h⌉ + 2 steps.
  const double budget = 2.0 * std::ceil(T / Ts) + std::ceil(T / h_max) + 2.0;
  if (budget > static_cast<double>(cfg.max_steps))
    fail_constraint(sc.source, "controller.sample_period", Ts,
                    fmt::format("with simulation.horizon = {:g} s the run takes up to {:.0f} steps, more than "
                                "simulation.max_steps = {}",
                                T, budget, cfg.max_steps));
  result.step_stability = plant_step_stability(sc, h_max);

  const int n = sc.n(), m = sc.m();
  ClosedLoop loop(sc, theta_true);
  HeldPlant held(loop, n);
  Eigen::VectorXd y(2 * n);
  y << sc.x0, sc.xm0;
  Eigen::VectorXd k1(2 * n);
  Rk4Stepper stepper(2 * n);
  Eigen::VectorXd int_e = Eigen::VectorXd::Zero(n), mu1 = Eigen::VectorXd::Zero(n);
  const double sign = loop.mu1_sign();

  // Commands on their way to the arrays, oldest first (a ring of ⌈τ/T_s⌉ + 2 slots, allocated
  // here: the loop below does not allocate).
  const auto capacity = static_cast<std::size_t>(std::ceil(tau / Ts)) + 2;
  std::vector<ClosedLoopSignals> ring(capacity, sized_signals(n, m));
  std::vector<double> arrival(capacity, 0.0);
  std::size_t head = 0, pending = 0;
  ClosedLoopSignals held_signals = sized_signals(n, m);  // what the arrays hold, with e and f of the step

  detail::Recorder recorder(options.recording, record_capacity(cfg), n, m, result.series);
  detail::SummaryAccumulator acc{T * (1.0 - options.tail_fraction), sc};
  double next_record = 0.0;
  std::int64_t record_index = 0;
  auto observe = [&](double time) {
    if (time + 1e-6 * cfg.record_interval >= next_record) {
      recorder.record(time, y, n, held_signals);
      ++record_index;
      next_record = static_cast<double>(record_index) * cfg.record_interval;
    }
  };
  auto take_command = [&](ClosedLoopSignals& into) {
    const ClosedLoopSignals& c = loop.signals();
    into.u_d = c.u_d;
    into.v = c.v;
    into.u = c.u;
    into.clipped = c.clipped;
  };

  // Before the first command arrives the arrays hold the command of the initial state.
  loop.control(y.data(), y.data() + n, int_e.data(), mu1.data());
  take_command(held_signals);

  const double tol = 1e-9 * std::min(Ts, h_max);
  std::int64_t k = 0;
  double next_sample = 0.0, t = 0.0;
  while (true) {
    while (next_sample <= t + tol && t < T - tol) {  // the computer samples, commands, integrates
      loop.control(y.data(), y.data() + n, int_e.data(), mu1.data());
      const std::size_t slot = (head + pending) % capacity;
      take_command(ring[slot]);
      arrival[slot] = next_sample + tau;
      ++pending;
      const Eigen::VectorXd& e = loop.signals().e;
      for (int i = 0; i < n; ++i) {
        int_e(i) += Ts * e(i);
        mu1(i) += Ts * sign * sc.gains.beta(i) * static_cast<double>((e(i) > 0.0) - (e(i) < 0.0));  // (16)
      }
      ++k;
      next_sample = static_cast<double>(k) * Ts;
    }
    while (pending > 0 && arrival[head] <= t + tol) {  // a command reaches the arrays
      held_signals.u_d.swap(ring[head].u_d);
      held_signals.v.swap(ring[head].v);
      held_signals.u.swap(ring[head].u);
      held_signals.clipped.swap(ring[head].clipped);
      head = (head + 1) % capacity;
      --pending;
    }
    if (t >= T - tol) break;
    const double t_end = std::min({next_sample, T, pending > 0 ? arrival[head] : T});
    const double span = t_end - t;
    const auto steps = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(span / h_max - 1e-9)));
    const double h = span / static_cast<double>(steps);
    held.u = held_signals.u.data();
    for (std::int64_t i = 0; i < steps; ++i) {
      const double ti = t + static_cast<double>(i) * h;
      held.derivative(ti, y, k1);
      held_signals.e = y.head(n) - y.segment(n, n);
      held_signals.f = loop.signals().f;
      observe(ti);
      acc.step(ti, h, held_signals);
      stepper.step(held, ti, h, k1, y);
      ++acc.s.steps;
      if (detail::diverged(y, n, cfg.divergence_bound)) {
        result.status = SimulationStatus::Diverged;
        result.message = fmt::format("diverged at t = {:.6g} s (state non-finite or beyond {:g})", ti + h,
                                     cfg.divergence_bound);
        t = ti + h;
        break;
      }
    }
    if (result.status != SimulationStatus::Completed) break;
    t = t_end;
  }

  if (result.status == SimulationStatus::Completed) {
    t = T;
    held.derivative(t, y, k1);
    held_signals.e = y.head(n) - y.segment(n, n);
    held_signals.f = loop.signals().f;
    next_record = t;  // force the final sample
    observe(t);
  }
  const bool completed = result.status == SimulationStatus::Completed;
  result.summary = acc.finish(completed, completed ? held_signals.e.norm() : 0.0, t);
  recorder.finish();
  return result;
}

}  // namespace sjacert
