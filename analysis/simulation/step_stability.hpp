#pragma once
/// Whether a fixed RK4 step can integrate the closed loop stably, decided before the run.
///
/// The closed loop of analysis/simulation/closed_loop is linear apart from the guard (6) and the sign term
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
///
/// One run (RunStepCheck): the same test at the run's own θ* with the step it takes.  Every
/// simulation carries its outcome (SimulationResult::step_stability); a run outside the region
/// never counts as converged, whatever its numbers (with the guard (6) clipping, an unstable
/// step can chatter along a bounded, small-looking error for the whole horizon).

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
/// The same from the product BLK = B Λ K (the exponential integrator passes it with the clipped
/// arrays' rows of K removed): the one place the linear part is assembled.
Eigen::MatrixXd closed_loop_linear_part_of(const Scenario& scenario, const Eigen::MatrixXd& BLK);

/// The check of the file comment for the configured integrator and step.  The exponential
/// integrator (and auto when it resolves to it) is Stable at any step: |e^{hλ}| < 1 for every
/// decaying mode.
StepStabilityResult check_rk4_step(const Scenario& scenario, const SimulationSettings& settings);

/// The integrator a run with `settings` uses: Auto becomes Rk4 when check_rk4_step finds the
/// step stable over the θ1 box, Exponential otherwise; every other choice is itself.
Integrator resolved_integrator(const Scenario& scenario, const SimulationSettings& settings);

/// The eigenvalues of J at λ.  J is block upper triangular in the order [x, ∫e | x_m, μ1] (ẋ_m
/// and μ̇1 depend on x_m and μ1 alone), so its spectrum is that of the 2n×2n block
/// [[A − G, −γG], [I, 0]] together with that of A_m and n zeros (μ1): computed that way, with the
/// scenario's allocation K (allocation_matrix).  Order: the 2n block, then A_m, then the zeros.
Eigen::VectorXcd closed_loop_eigenvalues(const Scenario& scenario, const Eigen::VectorXd& lambda);

/// The largest h with |R(hλ)| ≤ 1 for every decaying eigenvalue (Re λ < 0) of `eigenvalues`, by
/// bisection to 2⁻⁶⁰ of the bracket; +∞ when none decays.
double max_stable_rk4_step(const Eigen::VectorXcd& eigenvalues);

/// The step a fixed-step RK4 run takes: the horizon split into max(1, ⌈horizon/step⌉) equal
/// steps, as simulate() and the batched kernel do (never larger than settings.step).
double rk4_run_step(const SimulationSettings& settings);

/// The step check of single runs of one scenario: Stable when |R(hλ)| ≤ 1 for every decaying
/// eigenvalue λ of the linear part at the run's θ1*/θ̂1, h = rk4_run_step(settings), Unstable
/// otherwise; NotFixedStep for DP5(4); Stable for the exponential integrator (Auto is resolved
/// first, with resolved_integrator).  K and A_m's eigenvalues are prepared once for every run
/// (about 2 µs per run for n = 3: one 6×6 eigenproblem).
class RunStepCheck {
 public:
  RunStepCheck(const Scenario& scenario, const SimulationSettings& settings);
  StepStability operator()(const SjaParameters& theta) const;

 private:
  const Scenario* scenario_;
  bool fixed_step_;
  bool exponential_;
  double step_;
  Eigen::MatrixXd K_;
  Eigen::VectorXcd reference_modes_;  ///< A_m's eigenvalues
};

}  // namespace sjacert
