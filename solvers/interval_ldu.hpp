#pragma once
/// Rigorous enclosures, over a box of actuator effectiveness ratios λ, of the quantities the
/// certification computes from X(λ) = B·diag(λ)·K (docs/paper-notes.md §1, §3): the unpivoted LDU
/// pivots D, the leading principal minors, T = L⁻ᵀU (Lemma 1, (20)), the dominance margins
/// m_i = |T_ii| − Σ_{k>i}|T_ik| of (21), their minimum ε, and S⁻¹ = L⁻ᵀD⁻¹L⁻¹.
///
/// Method.  Every intermediate quantity q(λ) of the Doolittle recurrence (solvers/ldu_recurrence.hpp,
/// the formulas of the point factorization) is carried as a "centred form" node: an interval
/// enclosure of q over the box, an interval enclosure of q at
/// the box centre c, and interval enclosures of ∂q/∂λ_j over the box (forward-mode
/// differentiation in interval arithmetic).  After each operation the box enclosure is
/// intersected with the mean-value form q(c) + Σ_j ∂q/∂λ_j(Λ) (Λ_j − c_j), which is valid by
/// the mean-value theorem (and for |·| by Lebourg's mean-value theorem with the Clarke
/// gradient, enclosed by [−1, 1]·∂q when q's enclosure contains 0).  Intersections of valid
/// enclosures are valid, so every reported interval contains the exact value at every λ in the
/// box; arithmetic is outward rounded (solvers/interval.hpp).  Enclosures shrink
/// quadratically with the box width, which is what makes branch and bound practical.
///
/// When an enclosure of a pivot D_k contains 0 the recurrence stops (nothing after it is
/// defined on the whole box); `pivots` says whether the pivots are proven positive, proven
/// to fail (D_0..D_{k−1} > 0 and D_k ≤ 0 on the whole box, i.e. minor k ≤ 0 there), or unknown.
///
/// Also: the exact lower bound of the leading minors over a box by Cauchy–Binet (every
/// leading minor of B·diag(λ)·K is multilinear in λ, so its minimum over a box is attained at
/// a vertex), evaluated in interval arithmetic.

#include <array>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "solvers/interval.hpp"
#include "solvers/ldu_recurrence.hpp"

namespace sjacert {

/// Capacity of the fixed-size (allocation-free) workspaces.
inline constexpr int kMaxIntervalStates = 6;       ///< n
inline constexpr int kMaxIntervalParameters = 32;  ///< m (number of λ's)

/// Enclosures over one box; entries beyond the valid pivots are left unset.
struct LduBoxEnclosure {
  int n = 0, m = 0;
  PivotStatus pivots = PivotStatus::Unknown;
  int first_bad_pivot = -1;
  std::array<Interval, kMaxIntervalStates> D{};       ///< pivots of X = L D U
  std::array<Interval, kMaxIntervalStates> minors{};  ///< det X_{1:k,1:k}, k = 1..n
  /// T(i, k), row-major, i ≤ k (only when pivots == Positive).
  std::array<Interval, kMaxIntervalStates * kMaxIntervalStates> T{};
  /// m_i of (21), i = 0..n−2 (only when pivots == Positive).
  std::array<Interval, kMaxIntervalStates> margins{};
  /// ε = min(1, m_0, …, m_{n−2}) of (21) (only when pivots == Positive; n = 1: [1, 1]);
  /// the definition of solvers/ldu_recurrence.hpp (dominance_recurrence).
  Interval epsilon;
  /// S⁻¹(a, b), row-major (only when pivots == Positive and SInverse::Enclose).
  std::array<Interval, kMaxIntervalStates * kMaxIntervalStates> S_inv{};
  /// How much of the width of the S⁻¹ enclosure λ_j accounts for: (hi_j − lo_j) times the largest
  /// magnitude of ∂S⁻¹_ab/∂λ_j over the box (only when pivots == Positive, SInverse::Enclose and
  /// the box is not a point; 0 otherwise).  A branching guide for bounds formed from the S⁻¹
  /// enclosure's radius (ζ and β_required), not a bound.
  std::array<double, kMaxIntervalParameters> S_inv_smear{};

  const Interval& T_at(int i, int k) const { return T[static_cast<std::size_t>(i * kMaxIntervalStates + k)]; }
  const Interval& S_inv_at(int a, int b) const {
    return S_inv[static_cast<std::size_t>(a * kMaxIntervalStates + b)];
  }
};

/// One smooth piece of ε: for row i of T and signs s_k = ±1 of its entries to the right of the
/// diagonal, f_{i,s}(λ) = 1 − Σ_{k>i} s_k T_ik(λ).  Since |t| = max(t, −t),
///     m_i = 1 − Σ_k |T_ik| = min_s f_{i,s}   and   ε = min(1, min_{i,s} f_{i,s}),
/// and unlike m_i each piece has no kink where a T_ik vanishes, so its gradient enclosure can
/// have one sign on a box around the nominal point (where T = 0 and every m_i has a kink).
/// A sign s_k is left out where T_ik has the other sign on the whole box (that piece is never
/// the smaller one there).
struct DominancePiece {
  int row = 0;
  std::uint32_t negative = 0;  ///< bit t set: s = −1 for T(row, row + 1 + t)
  Interval value;              ///< enclosure of f_{i,s} over the box (centred form)
  std::array<Interval, kMaxIntervalParameters> gradient{};  ///< ∂f_{i,s}/∂λ_j over the box
};

struct CentredArithmetic;  // the arithmetic of the recurrence's nodes (interval_ldu.cpp)

/// A quantity q(λ) over the box of the last IntervalLdu::enclose() in centred form, like every
/// node of the recurrence: an enclosure over the box, an enclosure at the box centre and
/// enclosures of ∂q/∂λ_j over the box; +, − and × keep the form (the mean-value intersection
/// after each operation).  Quantities built from T and S⁻¹ by these operations (the matrices M
/// and W of the Lyapunov tests) so keep the second-order accuracy of the enclosures.  Valid
/// until the next enclose() of the IntervalLdu that made it.
class CentredScalar {
 public:
  const Interval& value() const { return v_; }
  const Interval& gradient(int j) const { return g_[static_cast<std::size_t>(j)]; }
  friend CentredScalar operator+(const CentredScalar& a, const CentredScalar& b);
  friend CentredScalar operator-(const CentredScalar& a, const CentredScalar& b);
  friend CentredScalar operator*(const CentredScalar& a, const CentredScalar& b);

 private:
  friend class IntervalLdu;
  friend struct CentredArithmetic;
  const CentredArithmetic* ar_ = nullptr;
  Interval v_, c_;
  std::array<Interval, kMaxIntervalParameters> g_{};
};

/// The capacity of IntervalLdu::minors_of: matrices up to 2·kMaxIntervalStates (W is 2n×2n).
inline constexpr int kMaxCentredMatrix = 2 * kMaxIntervalStates;

/// Whether an enclosure includes S⁻¹ (which costs about as much as the factorization).
enum class SInverse { Skip, Enclose };
inline constexpr std::array<std::pair<SInverse, std::string_view>, 2> kSInverseNames{
    {{SInverse::Skip, "skip"}, {SInverse::Enclose, "enclose"}}};
constexpr const auto& enum_names(SInverse) { return kSInverseNames; }

/// Evaluator for one parametric product X(λ) = B·diag(λ)·K, B n×m, K m×n.  Holds a workspace,
/// so use one instance per thread; enclose() does not allocate.  (Point values at one λ come
/// from the point factorization StWorkspace, solvers/st_decomposition.hpp: the same recurrence
/// in double arithmetic with its pivot threshold.)
class IntervalLdu {
 public:
  /// Throws std::invalid_argument when the sizes exceed the capacities above or disagree.
  IntervalLdu(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K);
  ~IntervalLdu();
  IntervalLdu(const IntervalLdu&);
  IntervalLdu& operator=(const IntervalLdu&) = delete;

  int n() const { return n_; }
  int m() const { return m_; }

  /// Rigorous enclosures over the box lo ≤ λ ≤ hi (arrays of m; lo == hi is a point and
  /// gives a thin rigorous enclosure of the point values); S⁻¹ only with SInverse::Enclose.
  const LduBoxEnclosure& enclose(const double* lo, const double* hi, SInverse s_inverse);
  /// After an enclose() with positive pivots: T(i, k) (1 on the diagonal, 0 below it), S⁻¹(a, b)
  /// (only after SInverse::Enclose) and constants, as centred scalars over that box.
  CentredScalar T_scalar(int i, int k) const;
  CentredScalar S_inv_scalar(int a, int b) const;
  CentredScalar constant(const Interval& x) const;
  /// The leading principal minors of the r×r matrix Y (row-major, r ≤ kMaxCentredMatrix) by
  /// the same recurrence (solvers/ldu_recurrence.hpp) in the same centred arithmetic.  Returns
  /// whether every pivot is proven positive (then Y ≻ 0 when Y is symmetric: Sylvester), proven
  /// to fail, or undecided; `minors` receives the minors up to and including the first pivot
  /// not accepted.
  PivotStatus minors_of(const std::vector<CentredScalar>& Y, int r, std::vector<CentredScalar>& minors) const;

  /// Whether enclose() also forms the pieces of ε (off by default: only the dominance bounder
  /// uses them).
  void enclose_dominance_pieces(bool on) { want_pieces_ = on; }
  /// The pieces of ε over the box of the last enclose() (empty when they are off, its pivots
  /// were not all positive or the box was a point); at most Σ_i 2^{n−1−i} ≤ 62 of them.
  const std::vector<DominancePiece>& dominance_pieces() const { return pieces_; }

 private:
  struct Workspace;
  int n_ = 0, m_ = 0;
  std::vector<Interval> coef_;  ///< B(a,j)·K(j,b) enclosed, index (a*n + b)*m + j
  Workspace* work_ = nullptr;
  LduBoxEnclosure box_;
  std::vector<DominancePiece> pieces_;
  bool want_pieces_ = false;
};

/// Rigorous bounds on min over the box of each leading principal minor of B·diag(λ)·K.
struct MinorBoxMinimum {
  /// k = 1..n: an interval containing min_{λ ∈ box} det X_{1:k,1:k}(λ) (exact up to rounding).
  std::vector<Interval> minimum;
  /// k = 1..n: the vertex where the floating-point value is smallest.
  std::vector<Eigen::VectorXd> argmin;
};

/// Cauchy–Binet: det X_{1:k,1:k} = Σ_{|J|=k} det B_{1:k,J} det K_{J,1:k} Π_{j∈J} λ_j, a
/// multilinear polynomial in λ, whose minimum over a box is attained at one of its 2^m
/// vertices; the coefficients and all vertex values are evaluated in interval arithmetic, the
/// values by a subset transform in m·2^m operations per minor (m = 16: about a million).
/// Throws std::invalid_argument for m > 20 (2^m vertices) or mismatched sizes.
MinorBoxMinimum leading_minor_box_minimum(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K,
                                          const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);

/// Enclosure of det A by the Leibniz expansion (k ≤ 8) in interval arithmetic.
Interval interval_determinant(const std::vector<Interval>& A, int k);

}  // namespace sjacert
