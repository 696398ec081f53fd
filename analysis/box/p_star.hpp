#pragma once
/// p*, the largest deviation p at which a condition is proven on the whole box Θ(p)
/// (analysis/box/parameter_box.hpp), by bisection on p with the rigorous test of
/// analysis/box/box_verification.hpp at every step.

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

#include "analysis/box/box_verification.hpp"
#include "analysis/box/parameter_box.hpp"

namespace sjacert {

struct PStarOptions {
  double max_deviation = 0.95;  ///< search p in [0, max]; p·w⁻ must stay < 1
  /// Bisection stops when the bracket [verified p, failing p] is this narrow (absolute in p).
  double tolerance = 1e-4;
  long max_boxes = 400'000;     ///< per rigorous test
  BoxShape shape;
  /// Called after each bisection step with (step, expected steps).
  std::function<void(int, int)> progress;

  /// Throws InputError naming the field: max_deviation >= 0, tolerance > 0 (both finite),
  /// max_boxes >= 1.
  void validate() const;
};

enum class PStarStatus {
  Bracketed,         ///< Θ(p_star) verified, Θ(p_fail) not (counterexample or undecided)
  BeyondMaximum,     ///< Θ(max_deviation) is verified: p* ≥ max_deviation
  FailsAtNominal,    ///< the condition fails already at p = 0 (e.g. β = 0)
};
inline constexpr std::array<std::pair<PStarStatus, std::string_view>, 3> kPStarStatusNames{
    {{PStarStatus::Bracketed, "bracketed"},
     {PStarStatus::BeyondMaximum, "beyond_maximum"},
     {PStarStatus::FailsAtNominal, "fails_at_nominal"}}};
constexpr const auto& enum_names(PStarStatus) { return kPStarStatusNames; }

struct PStarResult {
  PStarStatus status = PStarStatus::FailsAtNominal;
  std::string message;
  BoxCondition condition = BoxCondition::Dominance;
  double p_star = 0.0;  ///< the largest p at which the rigorous test proved the condition
  /// The smallest p at which it did not (the true p* lies in [p_star, p_fail] when p_fail was
  /// refuted by a counterexample; if it was only undecided, the true p* may exceed it).
  double p_fail = 0.0;
  bool p_fail_refuted = false;     ///< p_fail has a proven counterexample
  /// p_fail is undecided because the test's box budget (PStarOptions::max_boxes) ran out: the
  /// true p* may lie well above p_star, which the messages say.
  bool p_fail_budget_exhausted = false;
  Eigen::VectorXd counterexample;  ///< λ at p_fail
  BoxCheck failing = BoxCheck::None;  ///< the failing condition at p_fail
  double tolerance = 0.0;
  int tests = 0;
  long boxes = 0;
};

/// The last proven counterexample to minors or dominance of a bisection, at deviation p: a
/// start for the search of a counterexample in a smaller box (verify_dominance's hint).
struct PStarHint {
  Eigen::VectorXd counterexample;  ///< λ in Θ(p); empty before the first one
  double p = 0.0;
  /// What the latest test whose budget ran out left undecided (VerifyResult::open), for a warm
  /// start of the tests below it; null before the first such test.
  std::shared_ptr<const OpenBoxes> open;
  explicit operator bool() const { return counterexample.size() > 0; }
  /// The point at the same relative place in [lo, hi] as the counterexample in [lo_last, hi_last].
  Eigen::VectorXd mapped(const Eigen::VectorXd& lo_last, const Eigen::VectorXd& hi_last, const Eigen::VectorXd& lo,
                         const Eigen::VectorXd& hi) const;
};

/// p* by bisection with `test(p, last)`, the rigorous test of Θ(p) (see PStarResult); `last` is
/// the bisection's latest counterexample to minors or dominance, which the test may use as a
/// start to refute Θ(p) quickly (a hint changes the cost, never the verdict of a test that
/// proves).  Throws InputError when the tolerance is not positive.
PStarResult bisect_p_star(BoxCondition condition, const PStarOptions& options,
                          const std::function<VerifyResult(double p, const PStarHint& last)>& test);

/// p* for minors and dominance of X(λ) = B·diag(λ)·K (m = B.cols() arrays), by bisection with
/// verify_dominance.
PStarResult p_star_dominance(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const PStarOptions& options = {});

}  // namespace sjacert
