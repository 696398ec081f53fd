#pragma once
/// The disturbance bounds ζ_Nd1, ζ_Ṅd1 of eq. (24) for a matrix S (given as S⁻¹):
///     ζ_Nd1 = sup_{t≥0} ‖S⁻¹N_d(t)‖,   ζ_Ṅd1 = sup_{t≥0} ‖S⁻¹Ṅ_d(t)‖   (Euclidean norm),
/// from the time samples of analysis/certificate/disturbance_sampling.hpp, one formula for both:
///     ζ ≤ ζ⁺ = max( max_k ‖M v_k‖ + ‖M‖₂ E ,  σ_max(M P) + ‖M‖_F τ ),   M = S⁻¹,
/// the sampled max over [0, T] plus the rigorous interpolation bound E of the samples (the sup
/// between samples exceeds the larger end value by at most ‖M‖₂ E), and the tail bound for
/// t ≥ T (P the periodic part, exact; τ the rigorous bound of the transient).  ζ⁺ is a proven
/// upper bound (up to the floating-point evaluation of the closed-form samples, covered by the
/// relative allowance kZetaRoundingAllowance); ζ⁻ = max(max_k ‖M v_k‖, σ_max(M P)) is a proven
/// lower bound (the samples are values of the signal, σ_max(M P) its limit superior).  Every
/// verdict uses ζ⁺; the sampled max is reported beside it.
///
/// One evaluator, ZetaEvaluator, computes every ζ of sjacert (the certification report, the
/// corners and the optimizer of the box analysis, the envelope sampler and the verified β
/// bounder), so the same S⁻¹ always gives the same number.  Its max over the samples is exact
/// (it is the max over every sample) but visits few of them: the samples are grouped in blocks
/// of consecutive times and the blocks in groups, each with a centre c and a radius r (the
/// largest distance of a member to c), so ‖M v‖ ≤ ‖M c‖ + σ r on a block for any σ ≥ ‖M‖₂; a
/// group or block whose bound is below the max found so far cannot hold the maximiser and is
/// skipped (branch and bound, two levels).

#include <array>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/certificate/disturbance_sampling.hpp"

namespace sjacert {

/// Relative allowance for the floating-point evaluation of the closed-form samples and of the
/// norms of n-term products (relative errors ≤ (n + 3)·2⁻⁵³ ≈ 1e-15 for n ≤ 6 on the products,
/// a few ulps of the matrix exponential on the samples): three orders of magnitude of headroom.
inline constexpr double kZetaRoundingAllowance = 1e-12;

/// Samples per block and blocks per group of the branch and bound: blocks small enough that a
/// visited block wastes little, groups large enough that the first level prunes most blocks.
inline constexpr Eigen::Index kZetaBlockSamples = 32;
inline constexpr Eigen::Index kZetaBlocksPerGroup = 16;

/// One sampled signal (N_d or Ṅ_d) arranged for ζ.
struct ZetaSignal {
  Eigen::MatrixXd samples;         ///< n×K, v_k in time order
  /// The same by row (each component's K values contiguous), for the products with n = 3.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> samples_by_row;
  Eigen::VectorXd norms;           ///< ‖v_k‖ (decides ties of the max, see attained_at)
  Eigen::MatrixXd block_centres;   ///< mean of each block of kZetaBlockSamples samples
  Eigen::VectorXd block_radii;     ///< max ‖v_k − c‖ over the block, rounded up
  Eigen::MatrixXd group_centres;   ///< the same for groups of kZetaBlocksPerGroup blocks
  Eigen::VectorXd group_radii;
  Eigen::MatrixXd periodic;        ///< n×2, N_p = col0 sin ωt + col1 cos ωt
  double tail_bound = 0.0;         ///< τ
  double chord_error = 0.0;        ///< δ of the adaptive grid (an estimate, reported)
  double interpolation_bound = 0.0;  ///< E: ‖v(t) − chord(t)‖ ≤ E on [0, T] (rigorous)
  /// Lipschitz constant of the true ζ(M) = sup_t ‖M v(t)‖ in ‖M‖_F: max(max_k ‖v_k‖ + E,
  /// ‖P‖₂ + τ) ≥ sup_t ‖v(t)‖, rounded up, since ‖Δ v‖ ≤ ‖Δ‖_F ‖v‖.
  double lipschitz = 0.0;
};

/// The samples of one scenario arranged for ζ: built once (allocates, O(K)), then shared,
/// read-only, by any number of evaluators (one per thread).
struct ZetaBlocks {
  explicit ZetaBlocks(const DisturbanceSamples& samples);

  DisturbanceStatus status = DisturbanceStatus::Bounded;
  Eigen::VectorXd t;                       ///< sample times
  std::vector<unsigned char> final_level;  ///< see DisturbanceSamples
  ZetaSignal Nd, Nd_dot;
  Eigen::Index samples() const { return t.size(); }
};

/// One ζ of (24) for one S, with what the report states about it.
struct ZetaBound {
  /// ζ⁺ = max(sampled + interpolation, tail), with the rounding allowance: a proven upper bound
  /// of sup_t ‖S⁻¹v(t)‖, what every verdict uses.
  double value = 0.0;
  double lower = 0.0;    ///< ζ⁻: a proven lower bound (the sampled max or the periodic amplitude)
  double sampled = 0.0;  ///< max_k ‖S⁻¹v(t_k)‖ over [0, T]
  double interpolation = 0.0;  ///< ‖S⁻¹‖₂·E: the most the sup between samples can exceed them
  /// t of the sampled max, s; among samples with the same ‖S⁻¹v‖, the one with the largest
  /// ‖v‖, then the earliest.
  double attained_at = 0.0;
  double steady_state_amplitude = 0.0;  ///< exact sup_t ‖S⁻¹v_p(t)‖ of the periodic part
  double tail = 0.0;     ///< amplitude + ‖S⁻¹‖_F·τ: rigorous bound for t ≥ T
  double sampling_error_estimate = 0.0;  ///< ‖S⁻¹‖_F·δ: the chord deviations (an estimate)
  double last_refinement_change = 0.0;   ///< sampled max minus the max before the final level
  /// sup_t |(S⁻¹v(t))_i| ≤ this (sampled on [0,T] plus the interpolation bound, bounded beyond)
  Eigen::VectorXd per_component;
  bool tail_dominates = false;    ///< the value is the tail bound, not a sample
};

struct ZetaBounds {
  ZetaBound Nd1;      ///< ζ_Nd1
  ZetaBound Nd1_dot;  ///< ζ_Ṅd1
};

/// The workspace of the ζ evaluation for one ZetaBlocks (which must outlive it); one per thread.
class ZetaEvaluator {
 public:
  explicit ZetaEvaluator(const ZetaBlocks& blocks);

  struct Values {
    double zeta_Nd1 = 0.0;      ///< ζ⁺_Nd1 (proven upper bound)
    double zeta_Nd1_dot = 0.0;  ///< ζ⁺_Ṅd1
    double zeta_Nd1_lower = 0.0;      ///< ζ⁻_Nd1 (proven lower bound)
    double zeta_Nd1_dot_lower = 0.0;  ///< ζ⁻_Ṅd1
    long visited = 0;  ///< time samples scanned (max over the two signals)
  };
  /// ζ_Nd1 and ζ_Ṅd1 for S⁻¹ (symmetric positive definite, n×n): the proven upper bounds and
  /// the proven lower bounds (the file comment).  No allocation.
  Values operator()(const Eigen::MatrixXd& S_inv);

  /// The β bound (33), (ζ⁺_Nd1 + ζ⁺_Ṅd1/γ)/ε, where it matters: the same double as
  /// beta_required() of operator()'s values wherever that exceeds `relevant_above`; elsewhere a
  /// value no larger than it, hence at most `relevant_above`.  A running maximum over points is
  /// therefore the same with it, while the scan of ζ_Ṅd1 skips every range whose bound shows
  /// that the point cannot exceed the level.  `exact` says whether the value is that double
  /// (when false it is a lower bound of it); `visited` gets the time samples scanned (max over
  /// the signals).  No allocation.
  double beta_required_above(const Eigen::MatrixXd& S_inv, double gamma, double epsilon, double relevant_above,
                             long& visited, bool& exact);

  /// The same values with the full report (allocates: per-component vectors, one pass over
  /// every sample for the per-component sups and the max before the last refinement).
  ZetaBounds report(const Eigen::MatrixXd& S_inv);

  const ZetaBlocks& blocks() const { return *blocks_; }

 private:
  struct Scan {
    double max_squared = 0.0;  ///< max ‖M v_k‖² over the samples (exact when it exceeds the floor)
    Eigen::Index arg = -1;     ///< its sample index (tracked only for the report)
    long visited = 0;
  };
  enum class Track { ValueOnly, Argmax };  ///< what a scan keeps: the max only, or also where
  static constexpr std::array<std::pair<Track, std::string_view>, 2> kTrackNames{
      {{Track::ValueOnly, "value_only"}, {Track::Argmax, "argmax"}}};
  friend constexpr const auto& enum_names(Track) { return kTrackNames; }
  void prepare(const Eigen::MatrixXd& M);
  /// ζ⁺ and ζ⁻ of one signal for the prepared M, scanning only where a sample may exceed
  /// `floor` as well as the tail (operator()'s value whenever the sampled max exceeds `floor`).
  /// max_k ‖M v_k‖ ≤ this (the largest of the groups' bounds; no sample is scanned).
  double sampled_bound(const ZetaSignal& signal, const Eigen::MatrixXd& M);
  /// `above_floor`: whether the scan's max exceeds `floor` (then the value is operator()'s).
  double zeta_plus(const ZetaSignal& signal, const Eigen::MatrixXd& M, double floor, double& lower, long& visited,
                   bool* above_floor = nullptr);
  Scan scan(const ZetaSignal& signal, const Eigen::MatrixXd& M, double floor, Track track);
  template <int N>
  void block_squared_norms(const ZetaSignal& signal, const Eigen::MatrixXd& M, Eigen::Index k0, Eigen::Index len);
  void centre_products(const Eigen::MatrixXd& M, const Eigen::MatrixXd& centres, Eigen::Index c0, Eigen::Index count,
                       Eigen::MatrixXd& out) const;
  /// σ_max(M P), with M P left in MP_.
  double periodic_amplitude(const ZetaSignal& signal, const Eigen::MatrixXd& M);
  ZetaBound report_one(const ZetaSignal& signal, const Eigen::MatrixXd& M);

  const ZetaBlocks* blocks_;
  double sigma_ = 0.0, norm_F_ = 0.0;  // of the current M
  Eigen::Matrix3d M3_;                 // M when n = 3 (fixed-size products)
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig_;
  Eigen::MatrixXd MP_, MB_, MC_, MG_;
  Eigen::RowVectorXd q_;
  Eigen::VectorXd block_bound_, group_bound_;
};

/// ζ_Nd1 and ζ_Ṅd1 for one S with the full report (ZetaEvaluator::report).
ZetaBounds zeta_bounds(const ZetaBlocks& blocks, const Eigen::MatrixXd& S_inv);
/// The same from the samples directly (builds the blocks: for one-off use).
ZetaBounds zeta_bounds(const DisturbanceSamples& samples, const Eigen::MatrixXd& S_inv);

/// The formula of the β bound (33), (ζ_Nd1 + ζ_Ṅd1/γ)/ε, once for every arithmetic (doubles at a
/// point, outward-rounded intervals over a box: analysis/box/rigorous_bounders.cpp).
template <class T>
T beta_required_formula(const T& zeta_Nd1, const T& zeta_Nd1_dot, const T& gamma, const T& epsilon) {
  return (zeta_Nd1 + zeta_Nd1_dot / gamma) / epsilon;
}

/// β bound (33): (ζ_Nd1 + ζ_Ṅd1/γ)/ε; +∞ when ε ≤ 0 or a ζ is infinite.
double beta_required(double zeta_Nd1, double zeta_Nd1_dot, double gamma, double epsilon);

}  // namespace sjacert
