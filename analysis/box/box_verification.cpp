#include "analysis/box/box_verification.hpp"

#include <algorithm>
#include <functional>
#include <limits>

#include <fmt/format.h>

#include "analysis/box/envelope.hpp"
#include "analysis/box/rigorous_bounders.hpp"
#include "analysis/box/vertex_descent.hpp"
#include "model/enum_names.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/global_minimize.hpp"
#include "solvers/interval_ldu.hpp"

namespace sjacert {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Point values of ε for the local search near a hint (Nelder–Mead copes with the kinks of the
/// minimum in (21)); the evaluations are few, so the search costs far less than one box level.
constexpr int kHintSearchEvaluations = 60;

/// The vertex minimum of the minors runs before the branch and bound up to this many arrays
/// (m = 12: 12·4096 operations per minor), and only to explain an undecided one up to
/// kMaxMinorVertexArrays.
constexpr Eigen::Index kMinorVerticesFirst = 12;

/// The point value of ε for the searches: the midpoint of the thin enclosure; far below
/// anything else where a pivot is proven non-positive, far above where the factorization
/// cannot be decided.
double epsilon_value(DominanceBounder& f, const double* x) {
  const LduBoxEnclosure& e = f.at_point(x);
  if (e.pivots == PivotStatus::NotPositive) return -1e300;
  if (e.pivots != PivotStatus::Positive) return 1e300;
  return e.epsilon.mid();
}

/// A branch and bound that neither proved nor refuted: the budget's or the rounding limit's.
void set_undecided(VerifyResult& r, const BranchAndBoundResult& b, BoxCheck check, std::string_view what) {
  r.status = VerifyStatus::Undecided;
  r.budget_exhausted = b.status == BranchAndBoundStatus::BudgetExhausted;
  r.failing = check;
  r.counterexample = b.point;
  r.message = fmt::format("{} undecided: {}", what, b.message);
}

/// Fills r and returns true when ε ≤ 0 (or a pivot ≤ 0) is proven at a point found by a local
/// search of ε from `hint` (clamped into the box); `from` names where the hint came from.
bool refute_near(DominanceBounder& f, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const Eigen::VectorXd& hint,
                 std::string_view from, VerifyResult& r) {
  const Eigen::Index m = lo.size();
  if (hint.size() != m) return false;
  Eigen::VectorXd x = hint.cwiseMax(lo).cwiseMin(hi);
  Objective epsilon = [&](const Eigen::Ref<const Eigen::VectorXd>& z) {
    const Eigen::VectorXd point = z;
    return epsilon_value(f, point.data());
  };
  GlobalMinimizeOptions go;
  go.global = GlobalAlgorithm::None;
  go.local = LocalAlgorithm::NelderMead;
  go.local_max_evaluations = kHintSearchEvaluations + static_cast<int>(4 * m);
  go.initial_points = {x};
  go.local_initial_step = 0.05;
  Eigen::VectorXd best = x;
  if (epsilon(x) > 0.0) {
    const GlobalMinimizeResult g = global_minimize(epsilon, lo, hi, go);
    best = g.x;
  }
  const LduBoxEnclosure& e = f.at_point(best);
  const bool minors = e.pivots == PivotStatus::NotPositive;
  if (!minors && !(e.pivots == PivotStatus::Positive && e.epsilon.hi <= 0.0)) return false;
  r.status = VerifyStatus::Counterexample;
  r.failing = minors ? BoxCheck::Minors : BoxCheck::Dominance;
  r.counterexample = best;
  r.message = fmt::format("{} fails at a point (proven in interval arithmetic), found by a local search from {}",
                          to_string(r.failing), from);
  return true;
}

}  // namespace

std::string_view describe(BoxCondition c) {
  switch (c) {
    case BoxCondition::Dominance: return "minors and dominance (21)";
    case BoxCondition::Beta: return "beta bound (33)";
    case BoxCondition::Certificate: return "every condition ((20), (21), (33), (46))";
  }
  return "?";
}

VerifyResult verify_dominance(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const Eigen::VectorXd& lo,
                              const Eigen::VectorXd& hi, long max_boxes, const Eigen::VectorXd* hint,
                              const OpenBoxes* warm) {
  VerifyResult r;
  const Eigen::Index m = lo.size();
  // Minors: the exact vertex minimum (Cauchy–Binet) in interval arithmetic, m·2^m operations
  // per minor.  Up to kMinorVerticesFirst arrays it is cheap and runs first; above, the branch
  // and bound (whose LDU enclosure proves the pivots, hence the minors, on every box) runs
  // first, and the vertices only explain an undecided result, up to kMaxMinorVertexArrays arrays.
  auto minors_at_vertices = [&]() {
    const MinorBoxMinimum mm = leading_minor_box_minimum(B, K, lo, hi);
    double upper = kInf;
    int worst_k = 0;
    for (std::size_t k = 0; k < mm.minimum.size(); ++k) {
      if (mm.minimum[k].hi < upper) worst_k = static_cast<int>(k);
      upper = std::min(upper, mm.minimum[k].hi);
    }
    if (upper > 0.0) return false;
    r.status = VerifyStatus::Counterexample;
    r.failing = BoxCheck::Minors;
    r.counterexample = mm.argmin[static_cast<std::size_t>(worst_k)];
    r.message = fmt::format("leading minor {} is <= {:.3g} at a vertex (proven)", worst_k + 1, upper);
    return true;
  };
  if (m <= kMinorVerticesFirst && minors_at_vertices()) return r;
  DominanceBounder f(B, K);
  // A counterexample near the hint, else near the vertex the descent ends on: a local search of
  // the point value of ε, then ε ≤ 0 (or a pivot ≤ 0) proven by the interval evaluation at the
  // point it ends on.
  if (hint && refute_near(f, lo, hi, *hint, "the last counterexample", r)) return r;
  if (refute_near(f, lo, hi, descend_vertices([&](const double* x) { return epsilon_value(f, x); }, lo, hi),
                  "the vertex of least epsilon", r)) return r;
  // Dominance (also proves the minors inside the LDU enclosure).
  BranchAndBoundOptions o;
  o.threshold = 0.0;
  o.max_boxes = max_boxes;
  o.keep_open = true;
  o.warm_start = warm;
  BounderPool<DominanceBounder> pool(f, o.threads);
  const BranchAndBoundResult b = branch_and_bound_minimize(pool.workers, lo, hi, o);
  r.boxes += b.boxes;
  if (b.status == BranchAndBoundStatus::Counterexample) {
    r.status = VerifyStatus::Counterexample;
    r.counterexample = b.point;
    const LduBoxEnclosure& e = f.at_point(b.point);
    r.failing = e.pivots == PivotStatus::Positive ? BoxCheck::Dominance : BoxCheck::Minors;
    r.message = fmt::format("{} fails at a point (proven in interval arithmetic), {} boxes", to_string(r.failing), b.boxes);
    return r;
  }
  if (b.status != BranchAndBoundStatus::Proved) {
    const long boxes = r.boxes;
    if (m > kMinorVerticesFirst && m <= kMaxMinorVertexArrays && minors_at_vertices()) {
      r.boxes = boxes;
      return r;
    }
    set_undecided(r, b, BoxCheck::Dominance, "dominance");
    r.open = b.open;
    return r;
  }
  r.status = VerifyStatus::Proved;
  r.message = fmt::format("minors > 0 and epsilon > 0 proven on the whole box ({} boxes)", r.boxes);
  if (b.warm_started)
    r.message += fmt::format("; the branch and bound started from the {} boxes a test over a larger box left undecided "
                             "that meet this one, that test having proven the rest",
                             b.seeds);
  return r;
}

VerifyResult EnvelopeAnalyzer::verify(const ParameterBox& box, BoxCondition condition, long max_boxes,
                                      const Eigen::VectorXd* dominance_hint, const OpenBoxes* dominance_warm) const {
  VerifyResult r =
      verify_dominance(scenario_.B, K_, box.lambda_lo, box.lambda_hi, max_boxes, dominance_hint, dominance_warm);
  if (r.status != VerifyStatus::Proved) return r;
  if (condition == BoxCondition::Dominance) return r;
  BranchAndBoundOptions o;
  o.max_boxes = max_boxes;
  // 3. β: prove −β_required > −β_min.
  {
    BetaBounder g(scenario_.B, K_, zeta_blocks_, scenario_.gains.gamma);
    g.probe(descend_vertices([&](const double* x) { return g.point_value(x); }, box.lambda_lo, box.lambda_hi));
    o.threshold = -beta_min_;
    BounderPool<BetaBounder> pool(g, o.threads);
    const BranchAndBoundResult b = branch_and_bound_minimize(pool.workers, box.lambda_lo, box.lambda_hi, o);
    r.boxes += b.boxes;
    if (b.status == BranchAndBoundStatus::Proved) {
      r.status = VerifyStatus::Proved;
      r.message = fmt::format("beta_min = {:.6g} > beta_required on the whole box ({} boxes; zeta: proven bounds in time)",
                              beta_min_, r.boxes);
    } else if (b.status == BranchAndBoundStatus::Counterexample) {
      r.status = VerifyStatus::Counterexample;
      r.failing = BoxCheck::Beta;
      r.counterexample = b.point;
      r.message = fmt::format("beta_required >= beta_min = {:.6g} at a point (beta_required >= {:.6g})", beta_min_,
                              -b.upper);
    } else {
      set_undecided(r, b, BoxCheck::Beta, "beta");
    }
  }
  if (condition == BoxCondition::Beta || r.status != VerifyStatus::Proved) return r;
  // 4. (46) at the configured k_s: prove λ0 − ρ2²/(4λ_min(k_s)) > 0.
  {
    LyapunovBounder h(scenario_.B, K_, scenario_.A, scenario_.gains.gamma, scenario_.gains.k_s, LyapunovMargin::Paper);
    h.probe(descend_vertices([&](const double* x) { return h.point_value(x); }, box.lambda_lo, box.lambda_hi));
    o.threshold = 0.0;
    BounderPool<LyapunovBounder> pool(h, o.threads);
    const BranchAndBoundResult b = branch_and_bound_minimize(pool.workers, box.lambda_lo, box.lambda_hi, o);
    r.boxes += b.boxes;
    if (b.status == BranchAndBoundStatus::Proved) {
      r.status = VerifyStatus::Proved;
      r.message = fmt::format("every condition proven on the whole box: minors, epsilon > 0, beta (33) and (46) at the "
                              "configured k_s ({} boxes)",
                              r.boxes);
    } else if (b.status == BranchAndBoundStatus::Counterexample) {
      r.status = VerifyStatus::Counterexample;
      r.failing = BoxCheck::Ks;
      r.counterexample = b.point;
      r.message = fmt::format("(46) fails at a point (proven): lambda0 - rho2^2/(4 lambda_min(k_s)) <= {:.6g}", b.upper);
    } else {
      set_undecided(r, b, BoxCheck::Ks, "(46)");
    }
  }
  return r;
}

}  // namespace sjacert
