#pragma once
/// The k_s condition (46) for the linear plant with a time-only disturbance (docs/paper-notes.md §3).
///
/// With z = [e; r], (12), (23) and (27)–(31) give Ñ2 = M z exactly, with
///     M = [ I − γS⁻¹(A + γI) ,  S⁻¹(A + γI) − T̄(k_s + I) ] = [M_e, M_r],   T̄ = T − I,
/// so ρ2 = ‖M‖₂ is a constant that depends on k_s (Remark 8).  Two sufficient tests of
/// V̇ = −γ‖e‖² − ‖r‖² + rᵀÑ2 − rᵀk_s r < 0 for z ≠ 0:
///  * the paper's (46):  λ0 > ρ2²/(4 λ_min(k_s)),  λ0 = min(γ, 1);
///  * the exact quadratic-form test W ≻ 0 with
///        W = [[γI, −½M_eᵀ], [−½M_e, I + k_s − ½(M_r + M_rᵀ)]]   (V̇ = −zᵀWz).
///    (46) implies W ≻ 0 (it bounds the same form from below), so W accepts wherever (46) does.
///
/// Uniform scaling c·k_s.  Both tests have a concave margin in c:
///  * (46): φ(c) = 2√(c λ_min(k_s) λ0) − ρ2(c), where ρ2(c) = ‖[M_e, M_r0 − c T̄k_s]‖₂ is convex
///    (a norm of an affine function of c) and √c is concave;
///  * W: ψ(c) = λ_min(W0 + c·G), G = blockdiag(0, ½(T k_s + k_s Tᵀ)) — W is affine in c and
///    λ_min is concave.
/// Hence the passing scalings form ONE interval (c_lower, c_upper).  It is found by a log scan
/// (locating the max of the concave margin), golden-section refinement of the max and bisection
/// of both ends; the ends are exact to the bisection tolerance.  Since ρ2(c) ≥ c‖T̄k_s‖ − const
/// grows linearly while √c grows slower, (46) has a bounded window (or none) whenever T̄k_s ≠ 0;
/// W is unbounded above iff ½(Tk_s + k_sTᵀ) ≻ 0.

#include <array>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

namespace sjacert {

struct KsConditionOptions {
  double scan_min = 1e-6;   ///< smallest scaling c examined by the scan
  double scan_max = 1e6;    ///< largest scaling c examined by the scan (extended when needed)
  int scan_points = 241;    ///< log-spaced scan points (20 per decade for the default range)
  double relative_tolerance = 1e-10;  ///< bisection / golden-section stop, relative in c
  /// Whether to search the scaling windows (a few hundred evaluations); the tests at k_s itself
  /// are always computed.
  bool compute_scalings = true;

  /// Throws InputError naming the field: 0 < scan_min < scan_max (finite), scan_points >= 2,
  /// relative_tolerance > 0.
  void validate() const;
};

enum class ScalingStatus {
  Window,     ///< c·k_s passes for c in (c_lower, c_upper), c_upper finite
  Unbounded,  ///< c·k_s passes for every c > c_lower
  None,       ///< no c > 0 passes (the max of the concave margin is ≤ 0)
};
inline constexpr std::array<std::pair<ScalingStatus, std::string_view>, 3> kScalingStatusNames{
    {{ScalingStatus::Window, "window"}, {ScalingStatus::Unbounded, "unbounded"}, {ScalingStatus::None, "none"}}};
constexpr const auto& enum_names(ScalingStatus) { return kScalingStatusNames; }

struct ScalingWindow {
  ScalingStatus status = ScalingStatus::None;
  std::string message;
  double c_lower = std::numeric_limits<double>::quiet_NaN();  ///< smallest passing scaling (0: every small c)
  double c_upper = std::numeric_limits<double>::quiet_NaN();  ///< largest (+∞ when Unbounded)
  double best_c = 0.0;       ///< scaling of the largest margin
  double best_margin = 0.0;  ///< the largest margin (φ or ψ)
};

struct KsConditionResult {
  Eigen::MatrixXd M;       ///< n×2n, Ñ2 = M z
  double rho2 = 0.0;       ///< ‖M‖₂
  double lambda0 = 0.0;    ///< min(γ, 1)
  double lambda_min_ks = 0.0;
  double required = 0.0;   ///< ρ2²/(4 λ_min(k_s)): λ0 must exceed it
  double margin = 0.0;     ///< λ0 − required
  bool passed = false;     ///< (46)
  Eigen::MatrixXd W;       ///< 2n×2n
  double W_min_eig = 0.0;
  bool W_passed = false;
  ScalingWindow scaling;    ///< for (46)
  ScalingWindow W_scaling;  ///< for W ≻ 0
};

/// The formulas of M and W, entry by entry, once for every arithmetic (doubles at a point,
/// outward-rounded intervals over a box of λ: analysis/box/rigorous_bounders.cpp).  `A(i, j)`,
/// `S_inv(i, j)`, `T(i, j)` (unit upper triangular: only i < j is read) return Scalar; `ks1[j]`
/// = k_s,j + 1; `one`, `half` and `gamma` are the constants in the arithmetic; the results go to
/// `M(i, j)` (n×2n) and `W(i, j)` (2n×2n), called once per entry.
///     SA = S⁻¹(A + γI),   M = [ I − γ SA ,  SA − T̄ diag(k_s + 1) ],   T̄ = T − I,
///     W = [[γI, −½M_eᵀ], [−½M_e, I + k_s − ½(M_r + M_rᵀ)]].
template <class Scalar, class AEntry, class SEntry, class TEntry, class MOut>
void ntilde2_entries(int n, const Scalar& gamma, const Scalar& one, AEntry A, SEntry S_inv, TEntry T,
                     const Scalar* ks1, MOut M) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Scalar sa = S_inv(i, 0) * (j == 0 ? A(0, j) + gamma : A(0, j));
      for (int p = 1; p < n; ++p) sa = sa + S_inv(i, p) * (p == j ? A(p, j) + gamma : A(p, j));
      const Scalar me = (i == j ? one : one - one) - gamma * sa;
      const Scalar mr = i < j ? sa - T(i, j) * ks1[j] : sa;
      M(i, j, me);
      M(i, n + j, mr);
    }
}
template <class Scalar, class MEntry, class WOut>
void lyapunov_derivative_entries(int n, const Scalar& gamma, const Scalar& one, const Scalar& half, MEntry M,
                                 const Scalar* ks, WOut W) {
  const Scalar zero = one - one;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      W(i, j, i == j ? gamma : zero);
      const Scalar me = zero - half * M(i, j);  // −½ M_e(i, j)
      W(n + i, j, me);
      W(j, n + i, me);
      Scalar r = zero - half * (M(i, n + j) + M(j, n + i));
      if (i == j) r = r + one + ks[i];
      W(n + i, n + j, r);
    }
}

/// M of Ñ2 = M z (docs/paper-notes.md §3).  k_s is the diagonal of the gain matrix.
Eigen::MatrixXd ntilde2_matrix(const Eigen::MatrixXd& A, double gamma, const Eigen::VectorXd& k_s,
                               const Eigen::MatrixXd& S_inv, const Eigen::MatrixXd& T);

/// W of V̇ = −zᵀWz for the given M.
Eigen::MatrixXd lyapunov_derivative_matrix(const Eigen::MatrixXd& M, double gamma, const Eigen::VectorXd& k_s);

/// Both tests at k_s and their scaling windows.
KsConditionResult ks_condition(const Eigen::MatrixXd& A, double gamma, const Eigen::VectorXd& k_s,
                               const Eigen::MatrixXd& S_inv, const Eigen::MatrixXd& T,
                               const KsConditionOptions& options = {});

}  // namespace sjacert
