#pragma once
/// The guard (6) along the unclipped closed loop, as a constraint on z = [e; r] (issue 8).
///
/// Actuator offset.  Substituting (5) into (2), an unclipped array gives
///     u_i = c_i + λ_i u_d,i,   λ_i = θ1_i*/θ̂1_i,   c_i = θ2_i* − λ_i θ̂2_i,
/// so with u_d = K μ, μ = μ0 − μ1 (15) and X = B·diag(λ)·K (18):
///     B u = d0 + X μ,          d0 = B c = B(θ2* − λ∘θ̂2)           (a constant).
///
/// The error equation.  With e = x − x_m (8) and (1), (7):
///     ė = A e + X μ + N(t),     N(t) = A x_m + d0 + f(t) − ẋ_m
///                                    = (A − A_m) x_m(t) − B_m δ(t) + f(t) + d0,
/// a known signal of t alone (the reference and the gust; docs/paper-notes.md §1).  Its derivative is
/// the paper's N_d = A ẋ_m − ẍ_m + ḟ (12).  Since ė = r − γe (9), wherever X is invertible
///     μ = X⁻¹(r − G e − N(t)),  G = A + γI,
///     u_d = F [−G, I] z − F N(t),   F = K X⁻¹        (m×n),
/// i.e. u_d,i = a_iᵀ z − F_i N(t) with a_i = [−Gᵀ F_iᵀ; F_iᵀ] ∈ R²ⁿ.  This is an identity of the
/// unclipped loop at every instant (μ is the controller's state, ė follows from the plant).
///
/// The signal part.  b_i ≥ sup_{t≥0} (−F_i N(t)) is bounded by the sum of the suprema of the
/// parts of N (each exact, the transient one a Lyapunov bound), which makes b_i a rigorous
/// upper bound (attained only if the parts peak together):
///  * constant:  −F_i d0;
///  * periodic (sine input, ω ≠ 0):  x_m = x_p + x_tr with x_p(t) = Im(x̂ e^{jωt}),
///    x̂ = (jωI − A_m)⁻¹ B_m a e^{jφ}; the periodic part of (A − A_m)x_m − B_m δ is
///    Im(ĉ e^{jωt}), ĉ = (A − A_m) x̂ − B_m a e^{jφ}, whose sup of −F_i(·) over t is |F_i ĉ|
///    exactly (t ≥ 0 sweeps every phase).  A step input has a constant part after the step and
///    none before it (the sup of the two); a zero input none; a sine with ω = 0 is a constant;
///  * transient:  x_tr(t) = e^{A_m t} x_tr(0) stays in the ellipsoid x_trᵀ P x_tr ≤ ρ_tr² of the
///    Lyapunov matrix P (A_mᵀP + P A_m = −I), so −F_i (A − A_m) x_tr ≤ ρ_tr √(c_iᵀP⁻¹c_i),
///    c_i = (A − A_m)ᵀF_iᵀ; ρ_tr = ‖x_m(0) − x_p(0)‖_P (sine), ‖x_m(0)‖_P (zero), and
///    ‖x_m(0)‖_P + ‖x_ss‖_P for a step at t_s > 0 (the P-norm of the transient after the step
///    is at most ‖x_m(t_s)‖_P + ‖x_ss‖_P ≤ ‖x_m(0)‖_P + ‖x_ss‖_P);
///  * gust:  f = g φ(t) with φ between 0 and U_ds/V0 (4):  max(0, −F_i g U_ds/V0).
/// A_m must be Hurwitz (Assumption 2); otherwise the status says so and nothing is bounded.
///
/// The ceiling is h_i = θ̂2_i − ε_sat: the loop is unclipped while u_d,i < h_i for every i.

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

enum class GuardBoundStatus {
  Bounded,            ///< every quantity below is valid
  ReferenceUnstable,  ///< A_m is not Hurwitz: x_m is unbounded (Assumption 2 fails)
  SingularX,          ///< X = ΩK is singular: μ is not determined by z
};
inline constexpr std::array<std::pair<GuardBoundStatus, std::string_view>, 3> kGuardBoundStatusNames{
    {{GuardBoundStatus::Bounded, "bounded"},
     {GuardBoundStatus::ReferenceUnstable, "reference_unstable"},
     {GuardBoundStatus::SingularX, "singular_x"}}};
constexpr const auto& enum_names(GuardBoundStatus) { return kGuardBoundStatusNames; }

/// The guard constraint of one parameter point (see the file comment).
struct GuardBound {
  GuardBoundStatus status = GuardBoundStatus::Bounded;
  std::string message;
  Eigen::MatrixXd F;         ///< K X⁻¹ (m×n)
  Eigen::MatrixXd a;         ///< 2n×m; column i is a_i, u_d,i = a_iᵀ z − F_i N(t)
  Eigen::VectorXd ceiling;   ///< h_i = θ̂2_i − ε_sat
  Eigen::VectorXd signal;    ///< b_i ≥ sup_t −F_i N(t): the sum of the four parts below
  Eigen::VectorXd signal_constant, signal_periodic, signal_transient, signal_gust;  ///< the parts
  Eigen::VectorXd d0;        ///< B(θ2* − λ∘θ̂2)
  Eigen::VectorXd N0;        ///< N(0) (exact)
  Eigen::VectorXd Nd0;       ///< N_d(0) = A ẋ_m(0) − ẍ_m(0) + ḟ(0) (exact)
  /// min_i (h_i − b_i)/h_i: the fraction of the ceiling left at z = 0 (negative: the
  /// reference, gust and offset alone reach the guard).
  double headroom = 0.0;
  int tightest_array = -1;   ///< 0-based i of that minimum
};

/// The scenario's reference decomposition (periodic part, transient radius, gust range),
/// built once; evaluate() is const and thread-safe.
class GuardBoundModel {
 public:
  explicit GuardBoundModel(const Scenario& scenario);

  /// The guard constraint at θ* for the allocation K and X = B·diag(θ1*/θ̂1)·K.
  GuardBound evaluate(const SjaParameters& theta_star, const Eigen::MatrixXd& K, const Eigen::MatrixXd& X) const;

  bool reference_stable() const { return stable_; }
  double transient_radius() const { return rho_tr_; }  ///< ρ_tr (P-norm)

 private:
  Scenario scenario_;
  bool stable_ = true;
  Eigen::MatrixXd A_minus_Am_;   // A − A_m
  Eigen::MatrixXd P_inv_;        // P⁻¹ of A_mᵀP + P A_m = −I
  Eigen::VectorXcd periodic_;    // ĉ (complex amplitude of the rotating part), zero if none
  bool rotating_ = false;        // ĉ rotates with t (sine, ω ≠ 0)
  Eigen::VectorXd constant_after_;   // constant part (step after t_s, or ω = 0 sine)
  bool constant_before_zero_ = false;  // a phase with constant part 0 exists (step at t_s > 0)
  double rho_tr_ = 0.0;
  Eigen::VectorXd gust_extreme_;  // g·U_ds/V0 (zero when the gust is off)
};

/// Solves A_mᵀP + P A_m = −I by its Kronecker form (n is small); P is symmetrized.
Eigen::MatrixXd lyapunov_solution(const Eigen::MatrixXd& A_m);

}  // namespace sjacert
