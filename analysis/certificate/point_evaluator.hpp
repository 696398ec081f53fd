#pragma once
/// The fast point path for the box analysis: at a parameter point, the algebraic part of the
/// certificate — X = Ω·K, its S·T factorization (Lemma 1, (20)), the dominance margins (21),
/// ε and Q — without the ζ bounds, and without allocating.
///
/// Usage (one evaluator per thread; the Scenario and the ZetaBlocks must outlive it):
///     PointEvaluator ev(scenario);                     // allocates once
///     const PointAnalysis& p = ev.evaluate(lambda);    // λ_j = θ1*_j/θ̂1_j; no allocation
///     if (p.dominance_passed()) {
///       double beta = ev.beta_required(blocks);        // ζ of analysis/certificate/zeta.hpp, no allocation
///     }
/// The numbers are the same as those of certify() at the same point (same code paths).

#include <Eigen/Dense>

#include <optional>

#include "analysis/certificate/zeta.hpp"
#include "model/scenario.hpp"
#include "solvers/st_decomposition.hpp"

namespace sjacert {

/// The result of one evaluation; references into the evaluator's workspace, valid until the
/// next evaluate().
struct PointAnalysis {
  StStatus status = StStatus::NonPositiveMinor;
  int failed_minor = -1;    ///< 0-based index of the first non-positive pivot
  double epsilon = 0.0;     ///< min dominance margin (21); −∞ when !exists()
  double Q = 0.0;           ///< max dominance margin

  bool exists() const { return status == StStatus::Exists; }  ///< all leading minors of X positive
  bool dominance_passed() const { return exists() && epsilon > 0.0; }
};

class PointEvaluator {
 public:
  /// Precomputes B and K in the scenario's state order (ordered_B, ordered_allocation of
  /// model/state_order.hpp; throws InputError for a rank-deficient B̂).
  explicit PointEvaluator(const Scenario& scenario, const StDecompositionOptions& options = {});
  /// The algebraic part only, for X(λ) = B·diag(λ)·K with any B (n×m) and K (m×n): evaluate()
  /// but not evaluate_theta1() or the β bound (no scenario: no θ̂1, no γ).
  PointEvaluator(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const StDecompositionOptions& options = {});

  /// Analysis at λ = θ1*/θ̂1 (size m).  No allocation.
  const PointAnalysis& evaluate(const Eigen::Ref<const Eigen::VectorXd>& lambda);
  /// The same with θ1* given directly (size m).
  const PointAnalysis& evaluate_theta1(const Eigen::Ref<const Eigen::VectorXd>& theta1_star);

  /// β bound (33) at the last evaluated point, from precomputed samples: (ζ_Nd1 + ζ_Ṅd1/γ)/ε,
  /// +∞ when the factorization does not exist or ε ≤ 0.  No allocation after the first call
  /// with a given `blocks` (its ZetaEvaluator workspace is kept).
  double beta_required(const ZetaBlocks& blocks);
  /// ζ_Nd1, ζ_Ṅd1 at the last evaluated point (requires exists).
  ZetaEvaluator::Values zeta(const ZetaBlocks& blocks);
  /// β_required of the last evaluate() where it may exceed `relevant_above`
  /// (ZetaEvaluator::beta_required_above: exact there, and where `exact` says so; a lower bound
  /// of it elsewhere); the point's dominance must have passed.
  double beta_required_above(const ZetaBlocks& blocks, double relevant_above, long& visited, bool& exact);

  const PointAnalysis& last() const { return result_; }
  const Eigen::MatrixXd& X() const { return X_; }
  const Eigen::MatrixXd& K() const { return K_; }
  const StWorkspace& st() const { return st_; }   ///< L, D, U, S, T, S⁻¹, minors
  const Eigen::VectorXd& margins() const { return margins_; }

 private:
  double gamma_;
  StDecompositionOptions options_;
  Eigen::MatrixXd B_, K_, B_scaled_, X_;
  Eigen::VectorXd theta1_hat_inv_, lambda_, margins_;
  StWorkspace st_;
  PointAnalysis result_;
  std::optional<ZetaEvaluator> zeta_;  // for the last ZetaBlocks used
};

}  // namespace sjacert
