#pragma once
/// Diagonal dominance of the unit upper triangular T of Assumption 3, eq. (21):
///     m_i = |T_ii| − Σ_{k>i} |T_ik|,   i = 1..n−1,
/// the condition holds when ε = min m_i > 0; Q = max m_i.  Since T_ii = 1 every m_i ≤ 1, with
/// equality at T = I, so the paper's ε ∈ (0, 1) is any constant at or below this margin; the
/// analysis uses the margin itself (the largest admissible ε, the smallest β bound (33)).
/// For n = 1 there are no margins and ε = Q = 1 (the margin of the last row, |T_nn| = 1).
/// The formulas are those of dominance_recurrence (solvers/ldu_recurrence.hpp), which the
/// interval enclosures of the box analysis use too: one definition of m_i, ε and Q.

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

namespace sjacert {

enum class DominanceStatus { Dominant, NotDominant };
inline constexpr std::array<std::pair<DominanceStatus, std::string_view>, 2> kDominanceStatusNames{
    {{DominanceStatus::Dominant, "dominant"}, {DominanceStatus::NotDominant, "not_dominant"}}};
constexpr const auto& enum_names(DominanceStatus) { return kDominanceStatusNames; }

struct DominanceResult {
  DominanceStatus status = DominanceStatus::NotDominant;
  std::string message;
  Eigen::VectorXd margins;  ///< m_1..m_{n−1}, eq. (21)
  double epsilon = 0.0;     ///< ε = min m_i (the dominance ε of (21), not the guard ε_sat of (6))
  double Q = 0.0;           ///< Q = max m_i
  int weakest_row = -1;     ///< 0-based row of the smallest margin (−1 when n = 1)

  bool passed() const { return status == DominanceStatus::Dominant; }  ///< ε > 0
};

/// Margins, ε and Q of eq. (21) for a square unit upper triangular T.
DominanceResult diagonal_dominance(const Eigen::MatrixXd& T);

struct DominanceMargins {
  double epsilon = 1.0;  ///< min m_i (1 when n = 1)
  double Q = 1.0;        ///< max m_i (1 when n = 1)
};

/// Allocation-free form for hot loops: m_1..m_{n−1} into the caller's buffer `margins`
/// (size n−1), ε and Q returned.
DominanceMargins dominance_margins(const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::Ref<Eigen::VectorXd> margins);

}  // namespace sjacert
