#pragma once
/// The rigorous decision over a parameter box: a condition holds for every λ in the box, or a
/// point where it fails, proven in interval arithmetic (or, rarely, the box budget runs out:
/// undecided).
///   minors:     min_k det X_{1:k,1:k}(λ) > 0, by the Cauchy–Binet vertex minimum in interval
///               arithmetic (every leading minor of B·diag(λ)·K is multilinear in λ);
///   dominance:  ε(λ) > 0, (21), by interval branch and bound (DominanceBounder);
///   beta:       β_min > β_required(λ), (33), by interval branch and bound (BetaBounder; ζ by its
///               proven bounds in time);
///   ks:         λ0 > ρ2(λ)²/(4λ_min(k_s)), (46), at the configured k_s, by interval branch and
///               bound (LyapunovBounder).  EnvelopeAnalyzer::verify (analysis/box/envelope.hpp) adds
///               the last two.

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

namespace sjacert {

struct OpenBoxes;  // solvers/branch_and_bound.hpp

/// The condition tested by p* and by verify().
enum class BoxCondition {
  Dominance,   ///< minors > 0 and ε > 0
  Beta,        ///< minors > 0, ε > 0 and β_min > β_required
  Certificate  ///< every condition of Theorem 1: minors, ε > 0, (33) and (46) at the configured k_s
};
inline constexpr std::array<std::pair<BoxCondition, std::string_view>, 3> kBoxConditionNames{
    {{BoxCondition::Dominance, "dominance"}, {BoxCondition::Beta, "beta"}, {BoxCondition::Certificate, "certificate"}}};
constexpr const auto& enum_names(BoxCondition) { return kBoxConditionNames; }
/// The condition in words, with its equation: "minors and dominance (21)", "beta bound (33)",
/// "every condition ((20), (21), (33), (46))".
std::string_view describe(BoxCondition condition);

/// One of the three conditions over a box (the file comment); None: nothing failed.
enum class BoxCheck { None, Minors, Dominance, Beta, Ks, W };
inline constexpr std::array<std::pair<BoxCheck, std::string_view>, 6> kBoxCheckNames{
    {{BoxCheck::None, "none"},
     {BoxCheck::Minors, "minors"},
     {BoxCheck::Dominance, "dominance"},
     {BoxCheck::Beta, "beta"},
     {BoxCheck::Ks, "ks"},
     {BoxCheck::W, "w"}}};
constexpr const auto& enum_names(BoxCheck) { return kBoxCheckNames; }

enum class VerifyStatus { Proved, Counterexample, Undecided };
inline constexpr std::array<std::pair<VerifyStatus, std::string_view>, 3> kVerifyStatusNames{
    {{VerifyStatus::Proved, "proved"}, {VerifyStatus::Counterexample, "counterexample"}, {VerifyStatus::Undecided, "undecided"}}};
constexpr const auto& enum_names(VerifyStatus) { return kVerifyStatusNames; }

/// The exact Cauchy–Binet vertex minimum of the minors (leading_minor_box_minimum) is used up to
/// this many arrays: m·2^m interval operations per minor and 2^m intervals of memory (m = 20:
/// about 2·10⁷ and 16 MB).  Beyond, the minors are decided by branch and bound only.
inline constexpr Eigen::Index kMaxMinorVertexArrays = 20;

struct VerifyResult {
  VerifyStatus status = VerifyStatus::Undecided;
  std::string message;
  Eigen::VectorXd counterexample;  ///< λ where the condition fails (proven), when Counterexample
  BoxCheck failing = BoxCheck::None;  ///< the failing (or undecided) condition
  long boxes = 0;
  /// Undecided because the branch and bound used up its box budget (max_boxes), not because
  /// the boxes reached the rounding limit: a larger budget may still decide it.
  bool budget_exhausted = false;
  /// When the budget ran out in the branch and bound of dominance: the boxes it left undecided
  /// (OpenBoxes), from which a test over a smaller box may start.
  std::shared_ptr<const OpenBoxes> open;
};

/// The rigorous test of minors and dominance for X(λ) = B·diag(λ)·K over lo ≤ λ ≤ hi (what
/// EnvelopeAnalyzer::verify does for BoxCondition::Dominance; it needs only B and K).
///
/// `hint`, when given, is a point of the box near which ε ≤ 0 is expected (a p* bisection passes
/// its last counterexample, mapped into this box).  A local search of ε from it (point values
/// only) and an interval evaluation at the point where it ends refute the box without the
/// branch and bound when ε ≤ 0 is proven there; otherwise the branch and bound runs as without
/// a hint.  A hint never turns a box that would be proven into a failure: a counterexample is a
/// proof either way.
///
/// `warm`, when given, is what the test of a larger box (containing this one) left undecided
/// when its budget ran out (VerifyResult::open): the branch and bound then starts from those
/// boxes, clipped to this one, since that test proved the rest.  The same B and K are the
/// caller's guarantee.  A box it does not contain is tested from scratch.
VerifyResult verify_dominance(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const Eigen::VectorXd& lo,
                              const Eigen::VectorXd& hi, long max_boxes = 400'000,
                              const Eigen::VectorXd* hint = nullptr, const OpenBoxes* warm = nullptr);

}  // namespace sjacert
