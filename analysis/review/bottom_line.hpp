#pragma once
/// The bottom line of a design review: one verdict for the design, the condition that decides
/// it, and the smallest change that would make that condition hold where the analysis knows one
/// (README "review").
///
/// CERTIFIED means every condition of Theorem 1 is proven for every parameter point of the
/// configured box: the minors and dominance (p* ≥ the box), the β bound (p*_β ≥ the box) and
/// (46) at the configured gains (p*_cert ≥ the box), with the convergent sign of μ̇1.  Those are
/// the box rows of the review (verified); the rows at θ̂ are the same conditions at one point of
/// the box and decide nothing more, but they name the change more plainly (a β_ii to raise, a
/// k_s scaling), so the binding condition is taken from them when one fails there.  Sampled rows
/// (Monte Carlo, the guard) and the optimization never make a design certified or not: they are
/// counted apart.

#include <string>
#include <vector>

#include "analysis/review/review.hpp"

namespace sjacert {

/// How many rows of each kind hold, fail or are not covered: proofs (exact or verified),
/// sampled evidence, an optimizer's result.
struct VerdictCounts {
  int proofs_hold = 0, proofs_fail = 0;
  int sampled_hold = 0, sampled_fail = 0;
  int optimized_hold = 0, optimized_fail = 0;
  int not_covered = 0;
};

struct BottomLine {
  bool certified = false;
  /// The review condition that decides the verdict: the first failing proof (in the order of
  /// ReviewCondition, point rows first), or the first box row that is not covered.
  ReviewCondition binding = ReviewCondition::BoxKs;
  bool decided = false;  ///< certified, or some proof fails (false: a box row is not covered)
  /// One line: "CERTIFIED: ..." or "NOT CERTIFIED: <binding condition>: <its value>".
  std::string line;
  /// The smallest changes the analysis knows of, one line each ("beta_22 must exceed 754.25
  /// (it is 0.3)", "scale k_s by at least 1.46e4 for W > 0", "p* = 0.253 < box 0.357: ...").
  std::vector<std::string> changes;
  VerdictCounts counts;
};

/// The bottom line of a review (its verdicts must be filled: run_review does).
BottomLine bottom_line(const ReviewResult& review);

}  // namespace sjacert
