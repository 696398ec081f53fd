#include "analysis/simulation/step_stability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <complex>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "model/allocation.hpp"

namespace sjacert {

namespace {

/// Bisection steps for the largest stable step along one eigenvalue's ray: the bracket shrinks
/// to 2⁻⁶⁰ of its initial width, far below any step a user would set.
constexpr int kStepBisections = 60;
/// RK4's stability interval on the negative real axis is (−2.785, 0]; no decaying mode is
/// stable beyond |hλ| = 3, so h = 3/|λ| brackets the boundary from above.
constexpr double kStabilityRadiusBracket = 3.0;
/// Arrays up to which every corner of the box is examined (2^12 = 4096 eigenproblems).
constexpr int kMaxCornerArrays = 12;

/// The largest step h with |R(hλ)| ≤ 1, by bisection between 0 and the bracket.
double max_stable_step(std::complex<double> lambda) {
  double lo = 0.0, hi = kStabilityRadiusBracket / std::abs(lambda);
  for (int it = 0; it < kStepBisections; ++it) {
    const double mid = 0.5 * (lo + hi);
    (rk4_amplification(mid * lambda) <= 1.0 ? lo : hi) = mid;
  }
  return lo;
}

/// The 2n×2n block of J that holds every gain-dependent mode, for K and λ.
Eigen::MatrixXd controlled_block(const Scenario& s, const Eigen::MatrixXd& K, const Eigen::VectorXd& lambda) {
  const Eigen::Index n = s.n();
  const Eigen::MatrixXd BLK = s.B * lambda.asDiagonal() * K;
  const Eigen::MatrixXd G = BLK * (s.gains.k_s.array() + 1.0).matrix().asDiagonal();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  J.block(0, 0, n, n) = s.A - G;
  J.block(0, n, n, n) = -s.gains.gamma * G;
  J.block(n, 0, n, n) = Eigen::MatrixXd::Identity(n, n);
  return J;
}

Eigen::VectorXcd eigenvalues_of(const Scenario& s, const Eigen::MatrixXd& K, const Eigen::VectorXcd& reference_modes,
                                const Eigen::VectorXd& lambda) {
  const Eigen::Index n = s.n();
  Eigen::VectorXcd out = Eigen::VectorXcd::Zero(4 * n);
  out.head(2 * n) = controlled_block(s, K, lambda).eigenvalues();
  out.segment(2 * n, n) = reference_modes;
  return out;
}

std::vector<Eigen::VectorXd> examined_points(const Scenario& s) {
  const int m = s.m();
  const Eigen::VectorXd lo = Eigen::VectorXd::Ones(m) - s.uncertainty.theta1.minus;
  const Eigen::VectorXd hi = Eigen::VectorXd::Ones(m) + s.uncertainty.theta1.plus;
  std::vector<Eigen::VectorXd> points{Eigen::VectorXd::Ones(m)};
  if (m <= kMaxCornerArrays) {
    for (std::uint32_t v = 0; v < (1u << m); ++v) {
      Eigen::VectorXd x(m);
      for (int j = 0; j < m; ++j) x(j) = (v >> j) & 1u ? hi(j) : lo(j);
      points.push_back(x);
    }
  } else {
    for (int j = 0; j < m; ++j)
      for (double end : {lo(j), hi(j)}) {
        Eigen::VectorXd x = Eigen::VectorXd::Ones(m);
        x(j) = end;
        points.push_back(x);
      }
  }
  return points;
}

}  // namespace

double rk4_amplification(std::complex<double> z) {
  return std::abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))));
}

Eigen::MatrixXd closed_loop_linear_part(const Scenario& s, const Eigen::VectorXd& lambda) {
  return closed_loop_linear_part_of(s, s.B * lambda.asDiagonal() * allocation_matrix(s));
}

Eigen::MatrixXd closed_loop_linear_part_of(const Scenario& s, const Eigen::MatrixXd& BLK) {
  const Eigen::Index n = s.n();
  const Eigen::MatrixXd G = BLK * (s.gains.k_s.array() + 1.0).matrix().asDiagonal();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(4 * n, 4 * n);
  J.block(0, 0, n, n) = s.A - G;
  J.block(0, n, n, n) = G;
  J.block(0, 2 * n, n, n) = -s.gains.gamma * G;
  J.block(0, 3 * n, n, n) = -BLK;
  J.block(n, n, n, n) = s.reference.A_m;
  J.block(2 * n, 0, n, n) = I;
  J.block(2 * n, n, n, n) = -I;
  return J;
}

StepStabilityResult check_rk4_step(const Scenario& s, const SimulationSettings& settings) {
  StepStabilityResult r;
  r.step = settings.step;
  if (settings.integrator == Integrator::Auto) {
    SimulationSettings rk4 = settings;
    rk4.integrator = Integrator::Rk4;
    r = check_rk4_step(s, rk4);
    if (r.status == StepStability::Stable) return r;
    r.status = StepStability::Stable;
    r.message = fmt::format("integrator auto: the exponential integrator, because {}", r.message);
    return r;
  }
  if (settings.integrator == Integrator::Exponential) {
    r.status = StepStability::Stable;
    r.message = "exponential integrator: the linear part is integrated exactly, stable at any step";
    return r;
  }
  if (settings.integrator != Integrator::Rk4) {
    r.status = StepStability::NotFixedStep;
    r.message = "adaptive integrator: the step is chosen by the error control";
    return r;
  }
  r.max_stable_step = std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd K = allocation_matrix(s);
  const Eigen::VectorXcd reference_modes = s.reference.A_m.eigenvalues();
  for (const Eigen::VectorXd& lambda : examined_points(s)) {
    ++r.points;
    const Eigen::VectorXcd eig = eigenvalues_of(s, K, reference_modes, lambda);
    for (Eigen::Index i = 0; i < eig.size(); ++i) {
      r.spectral_radius = std::max(r.spectral_radius, std::abs(eig(i)));
      if (eig(i).real() >= 0.0) {
        // Zero modes (∫e and μ1 directions) are neutral; a positive real part is the loop's own.
        if (std::abs(eig(i)) > 0.0 && eig(i).real() > 0.0) r.growing_modes = true;
      }
    }
    const double h = max_stable_rk4_step(eig);
    if (h < r.max_stable_step) {
      r.max_stable_step = h;
      r.worst_lambda = lambda;
    }
  }
  r.status = settings.step <= r.max_stable_step ? StepStability::Stable : StepStability::Unstable;
  const std::string growing =
      r.growing_modes ? "; note: the linear part has growing modes at some point of the box (a property of the loop, "
                        "not of the step)"
                      : "";
  if (r.status == StepStability::Stable)
    r.message = fmt::format("RK4 step {} s is inside the stability region of every decaying linear mode at {} points of "
                            "the theta1 box (largest stable step {:.3g} s, fastest mode {:.3g} 1/s){}",
                            settings.step, r.points, r.max_stable_step, r.spectral_radius, growing);
  else
    r.message = fmt::format("RK4 step {} s is outside the stability region of the closed loop's fastest linear mode "
                            "(|lambda| up to {:.3g} 1/s over {} points of the theta1 box): a fixed-step run would diverge "
                            "for numerical reasons; use simulation.step <= {:.3g} or simulation.integrator = \"dp54\"{}",
                            settings.step, r.spectral_radius, r.points, r.max_stable_step, growing);
  return r;
}

Integrator resolved_integrator(const Scenario& s, const SimulationSettings& settings) {
  if (settings.integrator != Integrator::Auto) return settings.integrator;
  SimulationSettings rk4 = settings;
  rk4.integrator = Integrator::Rk4;
  return check_rk4_step(s, rk4).status == StepStability::Stable ? Integrator::Rk4 : Integrator::Exponential;
}

Eigen::VectorXcd closed_loop_eigenvalues(const Scenario& s, const Eigen::VectorXd& lambda) {
  return eigenvalues_of(s, allocation_matrix(s), s.reference.A_m.eigenvalues(), lambda);
}

double max_stable_rk4_step(const Eigen::VectorXcd& eigenvalues) {
  double h = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i)
    if (eigenvalues(i).real() < 0.0) h = std::min(h, max_stable_step(eigenvalues(i)));
  return h;
}

double rk4_run_step(const SimulationSettings& settings) {
  const double T = settings.horizon;
  const auto steps = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(T / settings.step - 1e-9)));
  return T / static_cast<double>(steps);
}

RunStepCheck::RunStepCheck(const Scenario& scenario, const SimulationSettings& settings)
    : scenario_(&scenario),
      fixed_step_(resolved_integrator(scenario, settings) == Integrator::Rk4),
      exponential_(resolved_integrator(scenario, settings) == Integrator::Exponential) {
  if (!fixed_step_) return;
  step_ = rk4_run_step(settings);
  K_ = allocation_matrix(scenario);
  reference_modes_ = scenario.reference.A_m.eigenvalues();
}

StepStability RunStepCheck::operator()(const SjaParameters& theta) const {
  if (exponential_) return StepStability::Stable;
  if (!fixed_step_) return StepStability::NotFixedStep;
  const Eigen::VectorXd lambda = theta.theta1.cwiseQuotient(scenario_->theta_hat.theta1);
  const Eigen::VectorXcd eig = eigenvalues_of(*scenario_, K_, reference_modes_, lambda);
  // The definition itself, |R(hλ)| ≤ 1 for every decaying mode, at the step the run takes
  // (check_rk4_step bisects for the largest such h; here h is given).
  for (Eigen::Index i = 0; i < eig.size(); ++i)
    if (eig(i).real() < 0.0 && rk4_amplification(step_ * eig(i)) > 1.0) return StepStability::Unstable;
  return StepStability::Stable;
}

}  // namespace sjacert
