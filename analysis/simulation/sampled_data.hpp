#pragma once
/// The controller as a flight computer runs it: sampled, with a zero-order hold and a transport
/// delay (controller.sample_period T_s and controller.delay τ).
///
/// At t_k = k·T_s the computer samples x and x_m, forms e_k = x(t_k) − x_m(t_k) and the command
/// of (15), (6), (5) from its states, and advances them by forward Euler, as a flight computer
/// integrates:  ∫e ← ∫e + T_s e_k,  μ1 ← μ1 ± T_s β sgn(e_k)  (16).  The command reaches the
/// arrays at t_k + τ and is held until the next one arrives (zero-order hold); before the first
/// arrives (t < τ) the arrays hold the command of the initial state (an assumption: the loop
/// was running at x0 before t = 0).  The plant (1) with the true SJA model (2) and the reference
/// model (7) are integrated between these instants by classical RK4 with steps of at most
/// simulation.step that end on every sample and every arrival, so the piecewise-constant input
/// never falls inside a step and the integration keeps its fourth order.  With T_s = 0 and
/// τ > 0 the computer runs at every integration step (T_s = the RK4 step).
///
/// The summary and the series are those of simulate(), with u, v, u_d and the guard's state the
/// ones the arrays hold at each step.  Step stability is that of RK4 for the plant and the
/// reference model alone (A and A_m): the controller is not integrated.

#include "analysis/simulation/simulation.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// simulate() for a scenario with scenario.controller.sampled().  Throws InputError naming
/// controller.sample_period when the run would take more than simulation.max_steps steps.
SimulationResult simulate_sampled(const Scenario& scenario, const SjaParameters& theta_true,
                                  const SimulationOptions& options);

/// The spectral radius of the one-sample map of the sampled loop's linear part at λ = θ1*/θ̂1:
/// the guard (6) inactive, the sign term of μ1 and the exogenous inputs (reference, gust, the
/// offset of (2)) removed, so that u_k = −ΛK(k_s + I)(e_k + γ∫e_k).  With τ = d·T_s + r
/// (0 ≤ r < T_s) the command of sample k − d − 1 acts on [t_k, t_k + r) and that of k − d on
/// [t_k + r, t_{k+1}), so over one sample x_{k+1} = Φ(T_s) x_k + Φ(T_s − r) Γ(r) u_{k−d−1} +
/// Γ(T_s − r) u_{k−d} (Φ(h) = e^{Ah}, Γ(h) = ∫₀ʰ e^{As} ds B, from one exponential of the
/// augmented matrix); the state is [x; ∫e; the d + 1 commands on their way].  Below 1 the linear
/// part is stable; NaN when the state would exceed kMaxSampledMapSize (a delay of very many samples).
double sampled_spectral_radius(const Scenario& scenario, const Eigen::VectorXd& lambda, double sample_period,
                               double delay);
inline constexpr int kMaxSampledMapSize = 600;

/// The sample period the computer runs at: controller.sample_period, or the RK4 step when it is
/// 0 (a delay alone).
double effective_sample_period(const Scenario& scenario, const SimulationSettings& settings);

}  // namespace sjacert
