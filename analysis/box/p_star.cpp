#include "analysis/box/p_star.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "analysis/box/envelope.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert {

void PStarOptions::validate() const {
  require_non_negative("", "max_deviation", max_deviation);
  require_positive("", "tolerance", tolerance);
  if (max_boxes < 1) fail_constraint("", "max_boxes", std::to_string(max_boxes), "must be >= 1");
}

PStarResult bisect_p_star(BoxCondition condition, const PStarOptions& options,
                          const std::function<VerifyResult(double p, const PStarHint& last)>& test_box) {
  PStarResult r;
  r.condition = condition;
  r.tolerance = options.tolerance;
  options.validate();
  // Bisection halves [0, max] until the bracket is below the tolerance or no double lies strictly
  // inside it: at most about 1100 halvings for any tolerance, however small.
  constexpr double kMaxBisections = 1100.0;
  const int expected =
      2 + static_cast<int>(std::min(kMaxBisections, std::ceil(std::log2(std::max(1.0, options.max_deviation /
                                                                                        options.tolerance)))));
  // The last proven counterexample to minors or dominance, for the next test below it.
  PStarHint last;
  auto test = [&](double p) {
    const VerifyResult v = test_box(p, last);
    ++r.tests;
    r.boxes += v.boxes;
    if (options.progress) options.progress(std::min(r.tests, expected), expected);
    return v;
  };
  auto record_fail = [&](double p, const VerifyResult& v) {
    r.p_fail = p;
    r.p_fail_refuted = v.status == VerifyStatus::Counterexample;
    r.p_fail_budget_exhausted = v.status == VerifyStatus::Undecided && v.budget_exhausted;
    r.counterexample = v.counterexample;
    r.failing = v.failing;
    const bool dominance = v.failing == BoxCheck::Dominance || v.failing == BoxCheck::Minors;
    if (v.status == VerifyStatus::Counterexample && dominance && v.counterexample.size() > 0) {
      last.counterexample = r.counterexample;
      last.p = p;
    }
    if (v.open) last.open = v.open;
  };
  const VerifyResult v0 = test(0.0);
  if (v0.status != VerifyStatus::Proved) {
    r.status = PStarStatus::FailsAtNominal;
    record_fail(0.0, v0);
    r.message = fmt::format("{} fails already at the nominal point (p = 0): {}", describe(condition), v0.message);
    return r;
  }
  const VerifyResult vmax = test(options.max_deviation);
  if (vmax.status == VerifyStatus::Proved) {
    r.status = PStarStatus::BeyondMaximum;
    r.p_star = options.max_deviation;
    r.message = fmt::format("{} proven on the whole box up to p = {} (the search limit)", describe(condition),
                            options.max_deviation);
    return r;
  }
  record_fail(options.max_deviation, vmax);
  double lo = 0.0, hi = options.max_deviation;
  while (hi - lo > options.tolerance) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;  // the bracket is two adjacent doubles
    const VerifyResult v = test(mid);
    if (v.status == VerifyStatus::Proved) {
      lo = mid;
    } else {
      hi = mid;
      record_fail(mid, v);
    }
  }
  r.status = PStarStatus::Bracketed;
  r.p_star = lo;
  r.message = fmt::format("{}: proven for p = {:.6f}, {} at p = {:.6f} ({}); bisection tolerance {}",
                          describe(condition), lo, r.p_fail_refuted ? "refuted" : "undecided", hi, to_string(r.failing),
                          options.tolerance);
  if (r.p_fail_budget_exhausted)
    r.message += fmt::format("; the box budget of {} boxes per test ran out at p = {:.6f}, so p* is a lower bound that "
                             "a larger budget may raise",
                             options.max_boxes, hi);
  return r;
}

Eigen::VectorXd PStarHint::mapped(const Eigen::VectorXd& lo_last, const Eigen::VectorXd& hi_last,
                                   const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const {
  Eigen::VectorXd x(lo.size());
  for (Eigen::Index j = 0; j < lo.size(); ++j) {
    const double w = hi_last(j) - lo_last(j);
    const double t = w > 0.0 ? (counterexample(j) - lo_last(j)) / w : 0.5;
    x(j) = std::clamp(lo(j) + t * (hi(j) - lo(j)), lo(j), hi(j));
  }
  return x;
}

PStarResult p_star_dominance(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const PStarOptions& options) {
  return bisect_p_star(BoxCondition::Dominance, options, [&](double p, const PStarHint& last) {
    const LambdaBounds box = lambda_bounds(B.cols(), p, options.shape);
    if (!last) return verify_dominance(B, K, box.lo, box.hi, options.max_boxes, nullptr, last.open.get());
    const LambdaBounds was = lambda_bounds(B.cols(), last.p, options.shape);
    const Eigen::VectorXd hint = last.mapped(was.lo, was.hi, box.lo, box.hi);
    return verify_dominance(B, K, box.lo, box.hi, options.max_boxes, &hint, last.open.get());
  });
}

PStarResult EnvelopeAnalyzer::p_star(BoxCondition condition, const PStarOptions& options) const {
  PStarResult r = bisect_p_star(condition, options, [&](double p, const PStarHint& last) {
    const ParameterBox box = deviation_box(scenario_, p, options.shape);
    if (!last) return verify(box, condition, options.max_boxes, nullptr, last.open.get());
    const ParameterBox was = deviation_box(scenario_, last.p, options.shape);
    const Eigen::VectorXd hint = last.mapped(was.lambda_lo, was.lambda_hi, box.lambda_lo, box.lambda_hi);
    return verify(box, condition, options.max_boxes, &hint, last.open.get());
  });
  if (r.status == PStarStatus::FailsAtNominal && condition != BoxCondition::Dominance && beta_min_ <= 0.0)
    r.message += " (the configured beta is zero)";
  return r;
}

}  // namespace sjacert
