#pragma once
/// Rigorous branch and bound for the minimum of a function over a box, given a rigorous box
/// bounder.  Generic: it knows nothing of LDU or of the paper.
///
/// The caller's `bound` callback must return, for a box, a lower bound of f valid on the
/// whole box and a rigorous upper bound of f at one point of the box (it also reports the
/// point).  Optionally it reports monotonicity: `monotone[j] = +1` when f is nondecreasing in
/// x_j on the box (then the minimum over the box is attained on the face x_j = lo_j, and the
/// box is replaced by that face), −1 when nonincreasing.  With those guarantees the result is
/// rigorous: the true minimum lies in [lower, upper], and `point` is a point with
/// f(point) ≤ upper.
///
/// Two modes.  Minimisation (threshold = −∞): refine until upper − lower ≤ abs_tolerance +
/// rel_tolerance·|upper|.  Decision (finite threshold): stop as soon as either every box has a
/// lower bound > threshold (Proved: f > threshold on the whole box) or a point has
/// upper ≤ threshold (Counterexample: f(point) ≤ threshold, proven).  Best-first order in
/// rounds (the round_size boxes with the smallest lower bounds are split next, each at the
/// midpoint of its side of largest influence, BoxBound::influence, or else of its widest side
/// relative to the root box; their children are bounded side by side and taken in order), so
/// the work is deterministic: it depends on the box count budget and the round size, never on
/// time or threads.  A decision whose budget runs out can hand its undecided boxes to a later
/// decision over a sub-box (OpenBoxes), which then starts from them.

#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace sjacert {

inline constexpr int kMaxBranchDimension = 32;

struct BoxBound {
  /// Input: only whether f ≤ `relevant_below` somewhere in the box matters (the decision
  /// threshold, or in minimisation the best upper bound so far).  A bounder of f = min_i f_i
  /// may therefore judge monotonicity from the components f_i not proven > relevant_below on
  /// the box: f > relevant_below on the box exactly when the minimum of those is, and where f
  /// is at most relevant_below it equals that minimum.
  double relevant_below = std::numeric_limits<double>::infinity();
  double lower = -std::numeric_limits<double>::infinity();  ///< f ≥ lower on the box
  double upper = std::numeric_limits<double>::infinity();   ///< f(point) ≤ upper
  std::array<double, kMaxBranchDimension> point{};          ///< a point of the box
  std::array<signed char, kMaxBranchDimension> monotone{};  ///< +1 / −1 / 0 per coordinate
  /// Optional: how much of the enclosure's width coordinate j accounts for (for example its
  /// width times the magnitude of the gradient enclosure, the "maximal smear").  When any is
  /// positive the box is split in the coordinate with the largest value, otherwise in its
  /// widest side relative to the root box.  It steers the work only, never the result's validity.
  std::array<double, kMaxBranchDimension> influence{};
  /// Optional, decision mode only: f > threshold is proven on the whole box by a test other than
  /// `lower` (for example: a matrix is positive definite because its leading minors are proven
  /// positive, although the eigenvalue bound `lower` is not above 0).  The box is then settled;
  /// `lower` stays a valid bound and enters the result's bracket.
  bool proved = false;
};

/// bound(lo, hi, out): fill `out` for the box lo ≤ x ≤ hi (arrays of the dimension).  `out`
/// arrives with monotone = 0, influence = 0, proved = false, point = the box centre and
/// relevant_below set.
using BoxBounder = std::function<void(const double* lo, const double* hi, BoxBound& out)>;

/// What a decision left undecided when its budget ran out: the live boxes as full extents (a box
/// that monotonicity reduced to a face is given as the box it was reduced from, with the sides
/// its ancestors' splits cut).  Together with the boxes the decision proved, they cover its root
/// box, and f > threshold on each proved one.  So a later decision of the same f over a sub-box
/// of that root, with a threshold no larger, may start from these boxes clipped to its root: the
/// rest of its root is proven already.
///
/// Why the full extents are sound: a box reduced to the face x_j = lo_j by monotonicity in x_j
/// has, for every point x of the box it came from, a point of the face with the other coordinates
/// unchanged and f no larger (with respect to the decision).  Splits never cut a reduced side, so
/// the same holds for every child and the part of the full extent its cut keeps.
struct OpenBoxes {
  Eigen::VectorXd root_lo, root_hi;
  double threshold = 0.0;
  /// The smallest lower bound of the boxes the decision proved (≥ threshold): a later decision
  /// reports its lower bound no larger.
  double proven_lower = std::numeric_limits<double>::infinity();
  /// 2·d doubles per box: lo, then hi.
  std::vector<double> boxes;
  long count() const {
    const auto d = static_cast<std::size_t>(root_lo.size());
    return d > 0 ? static_cast<long>(boxes.size() / (2 * d)) : 0;
  }
};

struct BranchAndBoundOptions {
  /// Decision mode when finite; see the header comment.
  double threshold = -std::numeric_limits<double>::infinity();
  double abs_tolerance = 1e-6;  ///< minimisation mode
  double rel_tolerance = 1e-6;  ///< minimisation mode
  /// Budget of bounded boxes.  Deterministic, unlike a time limit.
  long max_boxes = 2'000'000;
  /// A box whose every side is below this fraction of the root side is not split (its lower
  /// bound then stays in the result); 2⁻⁴⁰ is far below any tolerance of interest and far
  /// above the ulp of the coordinates.
  double min_relative_width = 0x1.0p-40;
  bool use_monotonicity = true;
  /// Boxes split per round: the round_size live boxes of smallest lower bound are split
  /// together and their children bounded side by side, then offered in order.  The result
  /// depends on round_size, never on the thread count.
  int round_size = 8;
  /// Workers bounding a round's children (0: every hardware thread), at most one per bounder
  /// given (the overload with a bounder per worker).
  int threads = 0;
  /// (boxes bounded so far, budget); called every `progress_interval` boxes.
  std::function<void(long, long)> progress;
  long progress_interval = 10'000;
  /// Decision mode: keep the live boxes when the budget runs out (BranchAndBoundResult::open).
  bool keep_open = false;
  /// Decision mode: start from the boxes an earlier decision of the same f left open (clipped to
  /// this root) instead of from the root.  Used only when its root contains this one and its
  /// threshold is at least this one (BranchAndBoundResult::warm_started says whether it was);
  /// the caller guarantees that f is the same function.  Not owned: it must outlive the call.
  const OpenBoxes* warm_start = nullptr;

  /// Throws std::invalid_argument naming the first field out of its range.
  void validate() const;
};

enum class BranchAndBoundStatus {
  Converged,       ///< minimisation: upper − lower within tolerance
  Proved,          ///< decision: f > threshold on the whole box
  Counterexample,  ///< decision: f(point) ≤ threshold (upper is rigorous)
  BudgetExhausted, ///< max_boxes reached; [lower, upper] is still a valid bracket
  Unresolved       ///< boxes too small to split remain undecided (rounding limit)
};
inline constexpr std::array<std::pair<BranchAndBoundStatus, std::string_view>, 5> kBranchAndBoundStatusNames{
    {{BranchAndBoundStatus::Converged, "converged"},
     {BranchAndBoundStatus::Proved, "proved"},
     {BranchAndBoundStatus::Counterexample, "counterexample"},
     {BranchAndBoundStatus::BudgetExhausted, "budget_exhausted"},
     {BranchAndBoundStatus::Unresolved, "unresolved"}}};
constexpr const auto& enum_names(BranchAndBoundStatus) { return kBranchAndBoundStatusNames; }

struct BranchAndBoundResult {
  BranchAndBoundStatus status = BranchAndBoundStatus::BudgetExhausted;
  std::string message;
  double lower = -std::numeric_limits<double>::infinity();  ///< min f ≥ lower (rigorous)
  double upper = std::numeric_limits<double>::infinity();   ///< min f ≤ f(point) ≤ upper
  Eigen::VectorXd point;  ///< where the best upper bound was found
  long boxes = 0;         ///< boxes bounded
  long max_queue = 0;     ///< peak number of live boxes
  /// With keep_open, when the budget ran out (and no box reached the rounding limit): the live
  /// boxes, for a later decision's warm start.
  std::shared_ptr<const OpenBoxes> open;
  /// Whether the decision started from options.warm_start, and from how many boxes of it (those
  /// that meet this root).
  bool warm_started = false;
  long seeds = 0;
};

/// Throws std::invalid_argument for a bad box (dimension 0 or > kMaxBranchDimension,
/// lo > hi, non-finite bounds).
BranchAndBoundResult branch_and_bound_minimize(const BoxBounder& bound, const Eigen::VectorXd& lo,
                                               const Eigen::VectorXd& hi,
                                               const BranchAndBoundOptions& options = {});
/// The same with one bounder per worker (bounders hold workspaces): worker w calls only
/// workers[w], and the result is the one of the single-bounder overload.
BranchAndBoundResult branch_and_bound_minimize(const std::vector<BoxBounder>& workers, const Eigen::VectorXd& lo,
                                               const Eigen::VectorXd& hi,
                                               const BranchAndBoundOptions& options = {});

}  // namespace sjacert
