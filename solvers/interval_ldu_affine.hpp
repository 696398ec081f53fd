#pragma once
/// Enclosures of the pieces of ε (solvers/interval_ldu.hpp, DominancePiece) over a box of λ in
/// affine arithmetic, a second bound beside the centred forms of IntervalLdu.
///
/// Why.  Around the nominal point X(λ) = B·diag(λ)·K varies mostly symmetrically (for a
/// pseudo-inverse allocation X = BΛBᵀ(BBᵀ)⁻¹), so T = L⁻ᵀU stays near I while the factors L and U
/// vary: T_01 = U_01 + W_10 = (X_01 − X_10)/X_00, and X_01, X_10 nearly cancel.  Interval
/// arithmetic, even in centred form, adds the enclosures of U_01 and W_10 (and of their
/// gradients) as if they were independent: on wide boxes it overestimates T and the pieces by an
/// order of magnitude, and no gradient enclosure has a sign.  Affine arithmetic keeps the
/// cancellation: each quantity is q(λ) = q_0 + Σ_j q_j ε_j + e·[−1, 1] with λ_j = c_j + r_j ε_j,
/// ε_j ∈ [−1, 1], so the linear parts of U_01 and W_10 cancel exactly and only the second-order
/// remainders add.
///
/// Rigour.  The coefficients q_0, q_j are intervals that contain the coefficients of one exact
/// affine form, and e bounds the remainder for every λ in the box (outward rounding throughout,
/// solvers/interval.hpp):
///   * x ± y: coefficientwise, e = e_x + e_y;
///   * x·y: z_0 = x_0 y_0, z_j = x_0 y_j + y_0 x_j, e = |x_0| e_y + |y_0| e_x + R_x R_y with
///     R = Σ_j |q_j| + e the form's radius;
///   * 1/y on [a, b] ∋ y(λ), a > 0: the Chebyshev line α = −1/(ab): 1/y − αy lies between
///     2√|α| (its minimum over y > 0, by the AM–GM inequality) and max(1/a − αa, 1/b − αb)
///     (the ends: it is convex), so 1/y = αy + ζ ± δ with ζ, δ their midpoint and radius; this
///     holds for whatever double α is.
/// The pivots are accepted where the form's range (intersected with any enclosure the caller
/// passes) is positive, as in IntervalLdu.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "solvers/interval.hpp"
#include "solvers/interval_ldu.hpp"
#include "solvers/ldu_recurrence.hpp"

namespace sjacert {

/// One piece f_{i,s} = 1 − Σ_{k>i} s_k T_ik of ε over the box, in affine form.
struct AffinePiece {
  int row = 0;
  std::uint32_t negative = 0;  ///< bit t set: s = −1 for T(row, row + 1 + t), as DominancePiece
  Interval value;              ///< enclosure over the box: f_0 ± R
  /// The linear coefficient per unit of λ_j (f_j / r_j, its midpoint; 0 for sides of zero
  /// width): the slope of the piece's affine form, a guide to where its minimum lies and to
  /// which side to split, not a bound.
  std::array<double, kMaxIntervalParameters> slope{};
  /// The remainder e of the form (the part no λ_j accounts for).
  double remainder = 0.0;
};

/// Evaluator for one X(λ) = B·diag(λ)·K (the capacities of IntervalLdu).  Holds a workspace,
/// so use one instance per thread; enclose() does not allocate.
class AffineLdu {
 public:
  /// Throws std::invalid_argument when the sizes exceed the capacities or disagree.
  AffineLdu(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K);
  ~AffineLdu();
  AffineLdu(const AffineLdu&);
  AffineLdu& operator=(const AffineLdu&) = delete;

  /// The pivots over the box lo ≤ hi (arrays of m), and when they are all proven positive the
  /// pieces of ε (those whose signs T's enclosure does not rule out).  `pivots`, when given, are
  /// valid enclosures over the box of the first `known` pivots D_k (IntervalLdu's): each is
  /// intersected with the affine form's range, which decides more pivots and narrows the range
  /// the reciprocal's Chebyshev line is fitted on.
  PivotStatus enclose(const double* lo, const double* hi, const Interval* pivots = nullptr, int known = 0);
  const std::vector<AffinePiece>& pieces() const { return pieces_; }
  /// After an enclose() with positive pivots: the enclosure of T(i, k), i < k.
  Interval T(int i, int k) const;

  int n() const { return n_; }
  int m() const { return m_; }

 private:
  /// T again, from the skew part of X (see the header), keeping the narrower form per entry.
  void skew_solve();
  struct Workspace;
  int n_ = 0, m_ = 0;
  std::vector<Interval> coef_;  ///< B(a,j)·K(j,b) enclosed, index (a*n + b)*m + j
  std::unique_ptr<Workspace> work_;
  std::vector<AffinePiece> pieces_;
};

}  // namespace sjacert
