#pragma once
/// Whether a fixed RK4 step can integrate the closed loop stably, decided before the run.
///
/// The closed loop of analysis/closed_loop is linear apart from the guard (6) and the sign term
/// of (16).  With the guard inactive and u = c + Λ u_d, Λ = diag(θ1*/θ̂1) (docs/paper-notes.md
/// §1), the state y = [x; x_m; ∫e; μ1] obeys y' = J y + (bounded terms) with
///     ẋ  = (A − G) x + G x_m − γ G ∫e − BΛK μ1 + …,   G = BΛK(k_s + I),
///     ẋ_m = A_m x_m,   d∫e/dt = x − x_m,   μ̇1 = β sgn(e) (bounded: no linear part).
/// Classical RK4 applied to y' = J y multiplies each eigen-component by
/// R(hλ) = 1 + hλ + (hλ)²/2 + (hλ)³/6 + (hλ)⁴/24, so the step h is stable for the linear part
/// iff |R(hλ)| ≤ 1 for every eigenvalue λ of J with Re λ < 0 (eigenvalues with Re λ ≥ 0 are a
/// property of the loop itself, not of the step, and are reported separately).  J depends on
/// θ1* only through Λ; the check covers the 2^m corners of the scenario's θ1 box (m ≤ 12; for
/// more arrays the nominal point and the 2m axis points), and reports the largest stable step
/// over them.  A necessary condition only for the nonlinear loop, but one that the runs it
/// refuses would otherwise violate at once: a divergence there is numerical, not evidence
/// against the gains.

#include <array>
#include <complex>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

#include "model/run_settings.hpp"
#include "model/scenario.hpp"

namespace sjacert {

enum class StepStability {
  Stable,          ///< |R(hλ)| ≤ 1 for every decaying mode at every examined point
  Unstable,        ///< some decaying mode is amplified by the RK4 step
  NotFixedStep,    ///< the integrator is adaptive (dp54): nothing to check
};
inline constexpr std::array<std::pair<StepStability, std::string_view>, 3> kStepStabilityNames{
    {{StepStability::Stable, "stable"}, {StepStability::Unstable, "unstable"}, {StepStability::NotFixedStep, "not_fixed_step"}}};
constexpr const auto& enum_names(StepStability) { return kStepStabilityNames; }

struct StepStabilityResult {
  StepStability status = StepStability::Stable;
  std::string message;
  double step = 0.0;              ///< the configured step, s
  double max_stable_step = 0.0;   ///< largest h stable for every decaying mode examined, s
  double spectral_radius = 0.0;   ///< max |λ| of J over the points examined, 1/s
  Eigen::VectorXd worst_lambda;   ///< θ1*/θ̂1 where the largest stable step is smallest
  int points = 0;                 ///< parameter points examined
  bool growing_modes = false;     ///< some point has an eigenvalue with Re λ ≥ 0 (not a step matter)
};

/// |R(z)| for classical RK4's stability function R.
double rk4_amplification(std::complex<double> z);

/// The linear part J (4n×4n) of the closed loop at λ = θ1*/θ̂1 (see the file comment).
Eigen::MatrixXd closed_loop_linear_part(const Scenario& scenario, const Eigen::VectorXd& lambda);

/// The check of the file comment for the configured integrator and step.
StepStabilityResult check_rk4_step(const Scenario& scenario, const SimulationSettings& settings);

}  // namespace sjacert
