#pragma once
/// Diagonal dominance of the unit upper triangular T of Assumption 3, eq. (21):
///     m_i = |T_ii| − Σ_{k>i} |T_ik|,   i = 1..n−1,
/// the condition holds when ε = min m_i > 0; Q = max m_i.  Since T_ii = 1 every m_i ≤ 1, with
/// equality at T = I, so the paper's ε ∈ (0, 1) is any constant at or below this margin; the
/// analysis uses the margin itself (the largest admissible ε, the smallest β bound (33)).
/// For n = 1 there are no margins and ε = Q = 1 (the margin of the last row, |T_nn| = 1).

#include <string>

#include <Eigen/Dense>

namespace sjacert {

enum class DominanceStatus { Dominant, NotDominant };

struct DominanceResult {
  DominanceStatus status = DominanceStatus::NotDominant;
  bool passed = false;
  std::string message;
  Eigen::VectorXd margins;  ///< m_1..m_{n−1}, eq. (21)
  double epsilon = 0.0;     ///< ε = min m_i (the dominance ε of (21), not the guard ε_sat of (6))
  double Q = 0.0;           ///< Q = max m_i
  int weakest_row = -1;     ///< 0-based row of the smallest margin (−1 when n = 1)
};

/// Margins, ε and Q of eq. (21) for a square T.
DominanceResult diagonal_dominance(const Eigen::MatrixXd& T);

/// Allocation-free form for hot loops: writes m_1..m_{n−1} into `margins` (size n−1) and
/// returns ε (1 when n = 1).  `Q` receives max m_i.
double dominance_margins(const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::Ref<Eigen::VectorXd> margins,
                         double& Q);

}  // namespace sjacert
