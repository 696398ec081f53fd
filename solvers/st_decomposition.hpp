#pragma once
/// The S·T factorization of Lemma 1 / Assumption 3, eqs. (19)–(20): X = S·T with S symmetric
/// positive definite and T unit upper triangular.
///
/// It exists exactly when every leading principal minor of X is positive.  It is built from the
/// unpivoted LDU factorization X = L·D·U (L unit lower, U unit upper, D diagonal; the
/// recurrence of solvers/ldu_recurrence.hpp, which the interval enclosures share):
///     S = L·D·Lᵀ,   T = L⁻ᵀ·U,
/// since S·T = L·D·Lᵀ·L⁻ᵀ·U = L·D·U = X, and it is unique (docs/paper-notes.md §3).  Pivoting would
/// change which minors are tested, so Eigen's LU (partial/full pivoting) cannot be used.
///
/// Pivot test.  The k-th pivot d_k = Δ_k/Δ_{k−1} (Δ_k the k-th leading minor) counts as
/// positive only when
///     d_k > τ,   τ = pivot_tolerance_factor · n · ε_mach · ‖X‖_∞ ,
/// because unpivoted elimination computes the pivots with a backward error of about n·ε_mach
/// times the size of the entries (Higham, Accuracy and Stability, Thm 9.3, growth aside): a
/// pivot below τ is indistinguishable from zero at working precision, and a factorization
/// built on it would have an S that is numerically singular.  A non-positive pivot is a
/// mathematical outcome (status NonPositiveMinor), never an exception.

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

namespace sjacert {

enum class StStatus {
  Exists,            ///< all leading minors positive: S and T are valid
  NonPositiveMinor,  ///< pivot `failed_minor` ≤ τ: no S·T factorization (not certified)
};
inline constexpr std::array<std::pair<StStatus, std::string_view>, 2> kStStatusNames{
    {{StStatus::Exists, "exists"}, {StStatus::NonPositiveMinor, "non_positive_minor"}}};
constexpr const auto& enum_names(StStatus) { return kStStatusNames; }

struct StDecompositionOptions {
  /// Multiplies τ = n·ε_mach·‖X‖_∞ (see the file comment).  1 is the rounding-error level;
  /// raise it to demand a safety margin above roundoff.
  double pivot_tolerance_factor = 1.0;

  /// Throws std::invalid_argument naming the first field out of its range.
  void validate() const;
};

/// Pivot threshold τ of the file comment for a square X.
double st_pivot_threshold(const Eigen::Ref<const Eigen::MatrixXd>& X,
                          const StDecompositionOptions& options = {});

/// Full result for one matrix (allocates; use StWorkspace in hot loops).
struct StDecomposition {
  StStatus status = StStatus::NonPositiveMinor;
  std::string message;      ///< one line: why it does not exist, or the residual when it does
  int failed_minor = -1;    ///< 0-based index k of the first pivot ≤ τ (−1 when it exists)
  double pivot_threshold = 0.0;  ///< τ

  /// Leading principal minors Δ_1..Δ_n as determinants of the leading blocks (computed for
  /// every k, also past a failure, independently of the elimination).
  Eigen::VectorXd minors;
  Eigen::VectorXd D;        ///< pivots d_1..d_n (valid up to failed_minor)
  Eigen::MatrixXd L, U;     ///< unit lower / unit upper factors of X = L·D·U
  Eigen::MatrixXd S, T;     ///< eq. (20); only when exists
  Eigen::MatrixXd S_inv;    ///< S⁻¹ = L⁻ᵀ·D⁻¹·L⁻¹; only when exists
  Eigen::VectorXd S_eigenvalues;  ///< ascending; only when exists
  double residual = 0.0;          ///< ‖X − S·T‖_F (only when exists)
  double relative_residual = 0.0; ///< ‖X − S·T‖_F / ‖X‖_F

  bool exists() const { return status == StStatus::Exists; }
};

/// S·T factorization of a square matrix, eqs. (19)–(20).  Asserts that X is square.
StDecomposition st_decompose(const Eigen::MatrixXd& X, const StDecompositionOptions& options = {});

/// The point LDU of sjacert: the allocation-free S·T factorization for repeated use at one size
/// (st_decompose, the point evaluator of the box analysis and the design vertex test, millions
/// of times).  All storage is allocated by the constructor; factor() never allocates.
class StWorkspace {
 public:
  explicit StWorkspace(Eigen::Index n);

  /// Factors X (n×n).  On Exists, L, D, U, S, T, S_inv are valid; otherwise failed_minor()
  /// names the first pivot ≤ τ and only the pivots before it are valid.
  StStatus factor(const Eigen::Ref<const Eigen::MatrixXd>& X,
                  const StDecompositionOptions& options = {});

  Eigen::Index size() const { return n_; }
  StStatus status() const { return status_; }
  int failed_minor() const { return failed_; }
  double pivot_threshold() const { return tau_; }
  /// Leading minors as products of pivots, Δ_k = d_1···d_k (valid up to and including the
  /// failed one).
  const Eigen::VectorXd& minors() const { return minors_; }
  const Eigen::VectorXd& D() const { return d_; }
  const Eigen::MatrixXd& L() const { return L_; }
  const Eigen::MatrixXd& U() const { return U_; }
  const Eigen::MatrixXd& S() const { return S_; }
  const Eigen::MatrixXd& T() const { return T_; }
  const Eigen::MatrixXd& S_inv() const { return S_inv_; }

 private:
  Eigen::Index n_;
  StStatus status_ = StStatus::NonPositiveMinor;
  int failed_ = -1;
  double tau_ = 0.0;
  Eigen::MatrixXd work_, L_, U_, L_inv_, S_, T_, S_inv_, tmp_;
  Eigen::VectorXd d_, minors_;
};

/// One line describing a failed factorization ("leading principal minor 2 ... ≤ 0 ...").
std::string st_failure_message(int failed_minor, double pivot, double minor, double threshold);

}  // namespace sjacert
