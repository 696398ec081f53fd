#pragma once
/// The adaptive time sampling of N_d(t), Ṅ_d(t) (analysis/certificate/disturbance_model.hpp) behind the
/// sups over t ≥ 0 of eq. (24).  The samples do not depend on S: they are built once per
/// scenario and serve every ζ evaluation (analysis/certificate/zeta.hpp).
///
/// What it guarantees.
///  * On [0, T] the samples are taken on an adaptive grid: every base interval is bisected until
///    both the midpoint's deviation from the chord (an estimate) and the rigorous interpolation
///    bound h²/8·sup‖v̈‖ of each half are at most relative_tolerance·max‖·‖, for N_d and Ṅ_d
///    alike.  sup‖v̈‖ on an interval is bounded in closed form from its left end (the periodic
///    part's ω²·amplitude, the transient through the Lyapunov matrix P of A_m, the gust's
///    derivatives: analysis/certificate/disturbance_sampling.cpp, CurvatureBound).  The norm being convex,
///    ‖S⁻¹·chord‖ is at most the larger end value, so for EVERY S
///        sup_{t ∈ [0, T]} ‖S⁻¹v(t)‖ ≤ max_k ‖S⁻¹v(t_k)‖ + ‖S⁻¹‖₂·E,
///    E = interpolation_bound (the largest h²/8·sup‖v̈‖ over the intervals): a proven upper bound
///    from the samples, not an estimate.  Discontinuities (gust onset and end, a step of δ) are
///    segment boundaries, sampled from both sides, so their one-sided limits are included.
///  * For t ≥ T (after the gust and any step), N_d(t) = N_p(t) + C x_tr(t) with the periodic
///    part N_p, whose sup is exact (sinusoid_amplitude), and the transient bounded rigorously
///    with the Lyapunov matrix P of A_m (A_mᵀP + PA_m = −I, solvers/lyapunov.hpp):
///    ‖x_tr(t)‖ ≤ √(x_tr(T)ᵀPx_tr(T)/λ_min(P)) for all t ≥ T.  The horizon T is the smallest
///    one (bisection) at which that tail bound is below tail_tolerance·max‖·‖, capped at
///    max_horizon: τ = ‖C‖₂·√(…) bounds ‖N_d(t) − N_p(t)‖ for every t ≥ T.

#include <cstdint>
#include <array>
#include <string>
#include <string_view>
#include <utility>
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
  /// Bound on the samples (memory: 2n+1 doubles each).  A scenario whose base grid alone
  /// would exceed it is rejected (InputError naming the key that sets the spacing or the
  /// window); the adaptive refinement stops refining once it is reached (flagged in the
  /// message as "refinement limited").
  std::int64_t max_samples = 2'000'000;

  /// Throws InputError naming the field: relative_tolerance, tail_tolerance and max_horizon
  /// > 0 (finite), max_refinement_depth >= 0, max_samples >= 1.
  void validate() const;
  /// Every field equal: the same samples.
  bool operator==(const DisturbanceSamplingOptions&) const = default;
};

enum class DisturbanceStatus {
  Bounded,            ///< A_m is Hurwitz: the sups are finite and computed as described
  ReferenceUnstable,  ///< A_m has an eigenvalue with Re ≥ 0: Assumption 2 fails, ζ = +∞
};
inline constexpr std::array<std::pair<DisturbanceStatus, std::string_view>, 2> kDisturbanceStatusNames{
    {{DisturbanceStatus::Bounded, "bounded"}, {DisturbanceStatus::ReferenceUnstable, "reference_unstable"}}};
constexpr const auto& enum_names(DisturbanceStatus) { return kDisturbanceStatusNames; }

/// N_d(t_k), Ṅ_d(t_k) on the adaptive grid over [0, horizon] plus the exact periodic part and
/// the tail bounds; independent of S.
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

  double omega = 0.0;              ///< rad/s of the periodic part
  Eigen::MatrixXd Nd_periodic;     ///< n×2: N_p(t) = col0·sin ωt + col1·cos ωt (zero if none)
  Eigen::MatrixXd Nd_dot_periodic; ///< n×2, the same for Ṅ_d

  double horizon = 0.0;            ///< T, s
  double events_end = 0.0;         ///< the last discontinuity (gust end, step), s; T ≥ this
  double tail_bound_Nd = 0.0;      ///< τ: sup_{t≥T} ‖N_d(t) − N_p(t)‖ ≤ τ (rigorous)
  double tail_bound_Nd_dot = 0.0;
  double chord_error_Nd = 0.0;     ///< δ: largest accepted midpoint deviation from the chord
  double chord_error_Nd_dot = 0.0;
  /// E: the largest rigorous interpolation bound h²/8·sup‖v̈‖ over the sample intervals (see
  /// the file comment): ‖v(t) − chord(t)‖ ≤ E for every t ∈ [0, T].
  double interpolation_bound_Nd = 0.0;
  double interpolation_bound_Nd_dot = 0.0;
  double min_step = 0.0, max_step = 0.0;  ///< smallest / largest sample spacing, s
  bool refinement_limited = false; ///< some interval hit max_refinement_depth before tolerance
  bool horizon_capped = false;     ///< T = max_horizon before the tail tolerance was met

  Eigen::Index samples() const { return t.size(); }
};

/// Builds the samples for a scenario (see the file comment).
DisturbanceSamples sample_disturbances(const Scenario& scenario,
                                       const DisturbanceSamplingOptions& options = {});

}  // namespace sjacert
