#pragma once
/// The disturbance bounds ζ_Nd1, ζ_Ṅd1 of eq. (24):
///     ζ_Nd1 = sup_{t≥0} ‖S⁻¹N_d(t)‖,   ζ_Ṅd1 = sup_{t≥0} ‖S⁻¹Ṅ_d(t)‖   (Euclidean norm),
///     N_d = A ẋ_m − ẍ_m + ḟ(t),        Ṅ_d = A ẍ_m − x⃛_m + f̈(t)       (eq. (12), PAPER-NOTES §3)
/// along the reference trajectory x_m(t) of (7) from x_m(0) = scenario.xm0, with the gust (4)
/// (which depends on t only, so ḟ(x_m,t) = ḟ(t)).
///
/// How the sup is obtained (and what it guarantees).
///  * The reference solution is exact: x_m(t) = x_p(t) + e^{A_m t}(x_m(0) − x_p(0)), with the
///    sinusoidal steady state x_p(t) = Im[(jωI − A_m)⁻¹ B_m a e^{j(ωt+φ)}] (or the constant
///    −A_m⁻¹B_m a after a step); derivatives follow from the model, the gust's in closed form.
///  * On [0, T] the samples are taken on an adaptive grid: every base interval is bisected until
///    the midpoint deviates from the chord by at most relative_tolerance·max‖·‖, for N_d and Ṅ_d
///    alike.  The norm being convex, the max of ‖S⁻¹v‖ over the piecewise-linear interpolant is
///    attained at a sample, so for EVERY S the sampled max is within ‖S⁻¹‖·δ of the sup over
///    the interpolant (δ the largest accepted chord deviation, an estimate from the samples, not
///    a proof).  The grid does not depend on S: it is built once per scenario and reused.
///    Discontinuities (gust onset and end, a step of δ) are segment boundaries, sampled from
///    both sides, so their one-sided limits are included.
///  * For t ≥ T (after the gust and any step), N_d(t) = N_p(t) + C x_tr(t) with the periodic
///    part N_p(t) = n_s sin ωt + n_c cos ωt, whose sup is exact:
///    sup_t ‖S⁻¹N_p(t)‖ = σ_max([S⁻¹n_s, S⁻¹n_c]); the transient is bounded rigorously with the
///    Lyapunov matrix P of A_m (A_mᵀP + PA_m = −I): ‖x_tr(t)‖ ≤ √(x_tr(T)ᵀPx_tr(T)/λ_min(P)) for
///    all t ≥ T.  The horizon T is the smallest one (bisection) at which that tail bound is below
///    tail_tolerance·max‖·‖, capped at max_horizon; the tail contributes
///    amplitude + ‖S⁻¹‖_F·τ, an upper bound for every t ≥ T.
///  ζ = max(sampled max on [0, T], tail bound).

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

struct DisturbanceSamplingOptions {
  /// Chord tolerance of the adaptive grid, relative to max‖N_d‖ (resp. max‖Ṅ_d‖).
  double relative_tolerance = 1e-6;
  /// The horizon is extended until the rigorous bound on the transient after it is below
  /// this fraction of max‖N_d‖ (resp. max‖Ṅ_d‖).
  double tail_tolerance = 1e-6;
  double max_horizon = 1000.0;  ///< s; a cap, the tail bound stays rigorous (only larger)
  int max_refinement_depth = 30;  ///< bisection levels below the base grid
  bool include_gust = true;       ///< false: the same analysis with the gust switched off
};

enum class DisturbanceStatus {
  Bounded,            ///< A_m is Hurwitz: the sups are finite and computed as described
  ReferenceUnstable,  ///< A_m has an eigenvalue with Re ≥ 0: Assumption 2 fails, ζ = +∞
};

/// N_d(t_k), Ṅ_d(t_k) on the adaptive grid over [0, horizon] plus the exact periodic part and
/// the tail bounds; independent of S.  Build once per scenario, evaluate ζ for many S.
struct DisturbanceSamples {
  DisturbanceStatus status = DisturbanceStatus::Bounded;
  std::string message;
  bool gust_included = false;

  Eigen::VectorXd t;          ///< sample times (nondecreasing; a time repeats at a discontinuity)
  Eigen::MatrixXd Nd;         ///< n×K, N_d(t_k)
  Eigen::MatrixXd Nd_dot;     ///< n×K, Ṅ_d(t_k)
  /// 1 for the samples added by the last bisection level of their interval; the max over the
  /// other samples is what the grid gave before its final refinement.
  std::vector<unsigned char> final_level;
  /// The same samples ordered by decreasing norm, with the norms and the original indices:
  /// since ‖S⁻¹v‖ ≤ ‖S⁻¹‖₂‖v‖, the max over samples can stop at the first sample whose bound
  /// is below the max found so far.  The result is the same max, usually after few samples.
  Eigen::MatrixXd Nd_by_norm, Nd_dot_by_norm;
  Eigen::VectorXd Nd_norms, Nd_dot_norms;  ///< decreasing
  std::vector<Eigen::Index> Nd_order, Nd_dot_order;

  double omega = 0.0;              ///< rad/s of the periodic part
  Eigen::MatrixXd Nd_periodic;     ///< n×2: N_p(t) = col0·sin ωt + col1·cos ωt (zero if none)
  Eigen::MatrixXd Nd_dot_periodic; ///< n×2, the same for Ṅ_d

  double horizon = 0.0;            ///< T, s
  double events_end = 0.0;         ///< the last discontinuity (gust end, step), s; T ≥ this
  double tail_bound_Nd = 0.0;      ///< τ: sup_{t≥T} ‖N_d(t) − N_p(t)‖ ≤ τ (rigorous)
  double tail_bound_Nd_dot = 0.0;
  double chord_error_Nd = 0.0;     ///< δ: largest accepted midpoint deviation from the chord
  double chord_error_Nd_dot = 0.0;
  double min_step = 0.0, max_step = 0.0;  ///< smallest / largest sample spacing, s
  bool refinement_limited = false; ///< some interval hit max_refinement_depth before tolerance
  bool horizon_capped = false;     ///< T = max_horizon before the tail tolerance was met

  Eigen::Index samples() const { return t.size(); }
};

/// Builds the samples for a scenario (see the file comment).
DisturbanceSamples sample_disturbances(const Scenario& scenario,
                                       const DisturbanceSamplingOptions& options = {});

/// One ζ of (24) for one S.
struct ZetaBound {
  double value = 0.0;    ///< ζ = max(sampled, tail)
  double sampled = 0.0;  ///< max_k ‖S⁻¹v(t_k)‖ over [0, T]
  double attained_at = 0.0;  ///< t of the sampled max, s
  double steady_state_amplitude = 0.0;  ///< exact sup_t ‖S⁻¹v_p(t)‖ of the periodic part
  double tail = 0.0;     ///< amplitude + ‖S⁻¹‖_F·τ: rigorous bound for t ≥ T
  double sampling_error_estimate = 0.0;  ///< ‖S⁻¹‖_F·δ
  /// max(sampled + sampling_error_estimate, tail): the sup allowing for the estimated
  /// between-sample excess (an estimate from the chord deviations, not a proof).
  double upper_estimate = 0.0;
  double last_refinement_change = 0.0;   ///< sampled max minus the max before the final level
  Eigen::VectorXd per_component;  ///< sup_t |(S⁻¹v(t))_i| (sampled on [0,T], bounded beyond)
  bool tail_dominates = false;    ///< the value is the tail bound, not a sample
};

struct ZetaBounds {
  ZetaBound Nd1;      ///< ζ_Nd1
  ZetaBound Nd1_dot;  ///< ζ_Ṅd1
};

/// ζ_Nd1 and ζ_Ṅd1 for one S (given as S⁻¹, symmetric positive definite, n×n).
ZetaBounds zeta_bounds(const DisturbanceSamples& samples, const Eigen::MatrixXd& S_inv);

/// Allocation-free evaluation of the two ζ values (no per-component data) for hot loops:
/// construct once per DisturbanceSamples (which must outlive it), call many times.  Visits the
/// samples by decreasing norm and stops as soon as min(‖S⁻¹‖_F, ‖S⁻¹‖_1)·‖v_k‖ cannot beat the
/// max found so far, so the cost is usually a few blocks, not the whole grid.
/// Columns per block in the ζ max: small, so that the early exit wastes little.
inline constexpr Eigen::Index kZetaBlockColumns = 32;

class ZetaEvaluator {
 public:
  explicit ZetaEvaluator(const DisturbanceSamples& samples, Eigen::Index block = kZetaBlockColumns);

  struct Values {
    double zeta_Nd1 = 0.0;
    double zeta_Nd1_dot = 0.0;
  };
  /// The same numbers as zeta_bounds(samples, S_inv).{Nd1,Nd1_dot}.value.
  Values operator()(const Eigen::Ref<const Eigen::MatrixXd>& S_inv);

 private:
  const DisturbanceSamples* samples_;
  Eigen::MatrixXd buffer_;
  Eigen::MatrixXd periodic_;
};

/// β bound (33): (ζ_Nd1 + ζ_Ṅd1/γ)/ε; +∞ when ε ≤ 0 or a ζ is infinite.
double beta_required(double zeta_Nd1, double zeta_Nd1_dot, double gamma, double epsilon);

}  // namespace sjacert
