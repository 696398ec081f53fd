#include "analysis/box/box_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "analysis/certificate/certification.hpp"
#include "analysis/box/envelope.hpp"
#include "analysis/certificate/gain_conditions.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "analysis/box/rigorous_bounders.hpp"
#include "analysis/box/vertex_descent.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/interval_ldu.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The corners method runs up to this many arrays (2^16 vertices, each a full point
/// certificate); beyond, it is skipped and the analysis's message says so.
constexpr Eigen::Index kMaxCornerArrays = 16;

/// Value given to the optimizer where the quantity is undefined (no S·T factorization, ε ≤ 0
/// for β): NLopt needs finite values; ε ≤ 1 always and the optimizer only has to recognise the
/// point as worse than any defined one, which this does for any practical problem (the result
/// is then reported as a counterexample, never as a number).
constexpr double kUndefinedPenalty = 1e10;

double min_valid_minor(const PointEvaluator& ev) {
  const auto& st = ev.st();
  const int valid = st.status() == StStatus::Exists ? static_cast<int>(st.size()) : st.failed_minor() + 1;
  double v = kInf;
  for (int k = 0; k < valid; ++k) v = std::min(v, st.minors()(k));
  return v;
}

Eigen::VectorXd vertex(const ParameterBox& box, std::uint64_t v) {
  const Eigen::Index m = box.lambda_lo.size();
  Eigen::VectorXd x(m);
  for (Eigen::Index j = 0; j < m; ++j) x(j) = (v >> j) & 1u ? box.lambda_hi(j) : box.lambda_lo(j);
  return x;
}

BoxWorstCase make_worst(BoxQuantity q, BoxMethod method) {
  BoxWorstCase w;
  w.quantity = q;
  w.method = method;
  return w;
}

std::string boxes_label(long boxes) { return fmt::format("verified (interval branch and bound, {} boxes)", boxes); }

/// What the three methods read of the analyzer.
struct MethodInputs {
  const Scenario& scenario;
  const Eigen::MatrixXd& K;
  const ZetaBlocks& blocks;
  double beta_min;
};

/// The worst cases of one method (beta only when options.beta, ks and W only when options.ks).
struct MethodResult {
  BoxWorstCase minors, epsilon, beta, ks, W;
};

/// The two Lyapunov margins at the evaluator's last point, at the configured k_s (the point
/// formulas of analysis/certificate/gain_conditions.hpp); −∞ where no S·T exists.
struct LyapunovMargins {
  double paper = -kInf;  ///< λ0 − ρ2²/(4λ_min(k_s)), (46)
  double W = -kInf;      ///< λ_min(W)
};
LyapunovMargins lyapunov_margins(const MethodInputs& in, const PointEvaluator& ev) {
  LyapunovMargins r;
  if (!ev.last().exists()) return r;
  KsConditionOptions o;
  o.compute_scalings = false;
  const Scenario& s = in.scenario;
  const KsConditionResult k = ks_condition(s.A, s.gains.gamma, s.gains.k_s, ev.st().S_inv(), ev.st().T(), o);
  r.paper = k.margin;
  r.W = k.W_min_eig;
  return r;
}

MethodResult corners(const MethodInputs& in, const ParameterBox& box, const BoxAnalysisOptions& options,
                     PointEvaluator& ev) {
  const Eigen::Index m = box.lambda_lo.size();
  BoxWorstCase cm = make_worst(BoxQuantity::MinLeadingMinor, BoxMethod::Corners),
               ce = make_worst(BoxQuantity::Epsilon, BoxMethod::Corners),
               cb = make_worst(BoxQuantity::BetaRequired, BoxMethod::Corners),
               ck = make_worst(BoxQuantity::KsMargin, BoxMethod::Corners),
               cw = make_worst(BoxQuantity::WMinEig, BoxMethod::Corners);
  cm.worst = ce.worst = ck.worst = cw.worst = kInf;
  cb.worst = -kInf;
  const std::uint64_t count = 1ull << m;
  Eigen::VectorXd x(m);
  for (std::uint64_t v = 0; v < count; ++v) {
    x = vertex(box, v);
    const PointAnalysis& p = ev.evaluate(x);
    const double minor = min_valid_minor(ev);
    if (minor < cm.worst) { cm.worst = minor; cm.at = x; }
    if (p.epsilon < ce.worst || ce.at.size() == 0) { ce.worst = p.epsilon; ce.at = x; }
    if (options.beta) {
      const double b = ev.beta_required(in.blocks);
      if (b > cb.worst || cb.at.size() == 0) { cb.worst = b; cb.at = x; }
    }
    if (options.ks) {
      const LyapunovMargins l = lyapunov_margins(in, ev);
      if (l.paper < ck.worst || ck.at.size() == 0) { ck.worst = l.paper; ck.at = x; }
      if (l.W < cw.worst || cw.at.size() == 0) { cw.worst = l.W; cw.at = x; }
    }
  }
  for (BoxWorstCase* w : {&cm, &ce, &cb, &ck, &cw}) {
    w->attained = w->worst;
    w->evaluations = static_cast<long>(count);
  }
  cm.holds = cm.worst > 0.0;
  ce.holds = ce.worst > 0.0;
  cb.holds = cb.worst < in.beta_min;
  ck.holds = ck.worst > 0.0;
  cw.holds = cw.worst > 0.0;
  cm.counterexample = !cm.holds;
  ce.counterexample = !ce.holds;
  cb.counterexample = !cb.holds;
  ck.counterexample = !ck.holds;
  cw.counterexample = !cw.holds;
  cm.guarantee = fmt::format("corners ({} vertices; exact for the minors: multilinear in lambda)", count);
  ce.guarantee = fmt::format("corners ({} vertices; an estimate: epsilon is rational in lambda)", count);
  cb.guarantee = fmt::format("corners ({} vertices; an estimate; zeta: proven bounds in time from {} samples)", count,
                             in.blocks.samples());
  ck.guarantee = fmt::format("corners ({} vertices; an estimate: rho2 depends on lambda through S and T)", count);
  cw.guarantee = fmt::format("corners ({} vertices; an estimate: W depends on lambda through S and T)", count);
  return {cm, ce, cb, ck, cw};
}

MethodResult optimized(const MethodInputs& in, const ParameterBox& box, const BoxAnalysisOptions& options,
                       PointEvaluator& ev, const MethodResult* corners) {
  const Eigen::Index m = box.lambda_lo.size();
  auto run = [&](BoxQuantity q) {
    BoxWorstCase w = make_worst(q, BoxMethod::Optimized);
    Objective f = [&](const Eigen::Ref<const Eigen::VectorXd>& x) -> double {
      const PointAnalysis& p = ev.evaluate(x);
      switch (q) {
        case BoxQuantity::MinLeadingMinor: return min_valid_minor(ev);
        case BoxQuantity::Epsilon: return p.exists() ? p.epsilon : -kUndefinedPenalty;
        case BoxQuantity::BetaRequired: {
          const double b = ev.beta_required(in.blocks);
          return std::isfinite(b) ? -b : -kUndefinedPenalty;
        }
        case BoxQuantity::KsMargin: {
          const double v = lyapunov_margins(in, ev).paper;
          return std::isfinite(v) ? v : -kUndefinedPenalty;
        }
        case BoxQuantity::WMinEig: {
          const double v = lyapunov_margins(in, ev).W;
          return std::isfinite(v) ? v : -kUndefinedPenalty;
        }
      }
      return 0.0;
    };
    GlobalMinimizeOptions go = options.optimizer;
    // Start the polish also from the worst corner when available.
    if (corners) {
      const BoxWorstCase& prior = q == BoxQuantity::MinLeadingMinor ? corners->minors
                                  : q == BoxQuantity::Epsilon       ? corners->epsilon
                                  : q == BoxQuantity::BetaRequired  ? corners->beta
                                  : q == BoxQuantity::KsMargin      ? corners->ks
                                                                    : corners->W;
      if (prior.at.size() == m) go.extra_starts.push_back(prior.at);
    }
    const GlobalMinimizeResult r = global_minimize(f, box.lambda_lo, box.lambda_hi, go);
    w.at = r.x;
    ev.evaluate(r.x);
    const PointAnalysis p = ev.last();
    switch (q) {
      case BoxQuantity::MinLeadingMinor: w.worst = min_valid_minor(ev); w.holds = w.worst > 0.0; break;
      case BoxQuantity::Epsilon: w.worst = p.epsilon; w.holds = w.worst > 0.0; break;
      case BoxQuantity::BetaRequired: w.worst = ev.beta_required(in.blocks); w.holds = w.worst < in.beta_min; break;
      case BoxQuantity::KsMargin: w.worst = lyapunov_margins(in, ev).paper; w.holds = w.worst > 0.0; break;
      case BoxQuantity::WMinEig: w.worst = lyapunov_margins(in, ev).W; w.holds = w.worst > 0.0; break;
    }
    w.attained = w.worst;
    w.counterexample = !w.holds;
    w.evaluations = r.evaluations;
    w.guarantee = fmt::format("optimized (global DIRECT-L + local polish, {} evaluations; {})", r.evaluations,
                              to_string(r.status));
    w.message = r.message;
    return w;
  };
  MethodResult r;
  r.minors = run(BoxQuantity::MinLeadingMinor);
  r.epsilon = run(BoxQuantity::Epsilon);
  if (options.beta) r.beta = run(BoxQuantity::BetaRequired);
  if (options.ks) {
    r.ks = run(BoxQuantity::KsMargin);
    r.W = run(BoxQuantity::WMinEig);
  }
  return r;
}

/// A bracket [w.worst, w.attained] of a quantity that passes above 0, refined on a share of the
/// budget, that straddles 0 is decided at 0 with the whole budget: a proof raises the bound, a
/// counterexample lowers the attained value.
void decide_at_zero(const std::vector<BoxBounder>& workers, const ParameterBox& box, BranchAndBoundOptions o,
                    long max_boxes, BoxWorstCase& w) {
  if (!(w.worst <= 0.0 && w.attained > 0.0)) return;
  o.threshold = 0.0;
  o.max_boxes = max_boxes;
  const BranchAndBoundResult d = branch_and_bound_minimize(workers, box.lambda_lo, box.lambda_hi, o);
  w.evaluations += d.boxes;
  if (d.status == BranchAndBoundStatus::Proved) w.worst = std::max(w.worst, d.lower);
  if (d.status == BranchAndBoundStatus::Counterexample) {
    w.attained = d.upper;
    w.at = d.point;
  }
}

/// The verified minimum of the leading minors: exact (Cauchy–Binet, the vertex minimum of a
/// multilinear function, in interval arithmetic) up to kMaxMinorVertexArrays arrays; beyond,
/// a branch and bound of their centred-form enclosures (MinorBounder), which decides positivity
/// and brackets the minimum on a share of the budget.
BoxWorstCase verified_minors(const MethodInputs& in, const ParameterBox& box, const BoxAnalysisOptions& options) {
  const Eigen::Index m = box.lambda_lo.size();
  BoxWorstCase vm = make_worst(BoxQuantity::MinLeadingMinor, BoxMethod::Verified);
  if (m <= kMaxMinorVertexArrays) {
    const MinorBoxMinimum mm = leading_minor_box_minimum(in.scenario.B, in.K, box.lambda_lo, box.lambda_hi);
    vm.worst = vm.attained = kInf;
    for (std::size_t k = 0; k < mm.minimum.size(); ++k) {
      if (mm.minimum[k].lo < vm.worst) {
        vm.worst = mm.minimum[k].lo;
        vm.attained = mm.minimum[k].hi;
        vm.at = mm.argmin[k];
      }
    }
    vm.holds = vm.worst > 0.0;
    vm.counterexample = vm.attained <= 0.0;
    vm.undecided = !vm.holds && !vm.counterexample;
    vm.evaluations = 1L << m;
    vm.guarantee = "verified (Cauchy-Binet: multilinear minors, vertex minimum in interval arithmetic)";
    return vm;
  }
  MinorBounder f(in.scenario.B, in.K);
  BranchAndBoundOptions o;
  o.abs_tolerance = options.epsilon_tolerance;
  o.rel_tolerance = 0.0;
  o.max_boxes = std::max(1L, options.max_boxes / kBracketBudgetShare);
  BounderPool<MinorBounder> pool(f, o.threads);
  const BranchAndBoundResult b = branch_and_bound_minimize(pool.workers, box.lambda_lo, box.lambda_hi, o);
  vm.worst = b.lower;
  vm.attained = b.upper;
  vm.at = b.point;
  vm.evaluations = b.boxes;
  // The minimum of a multilinear function is at a vertex: a descent over them may find a smaller
  // attained value (evaluated rigorously) than the bracket's refinement did.
  const Eigen::VectorXd v = descend_vertices([&](const double* x) { return f.upper_at(x); }, box.lambda_lo, box.lambda_hi);
  if (const double at_v = f.upper_at(v.data()); at_v < vm.attained) {
    vm.attained = at_v;
    vm.at = v;
  }
  decide_at_zero(pool.workers, box, o, options.max_boxes, vm);
  vm.holds = vm.worst > 0.0;
  vm.counterexample = vm.attained <= 0.0;
  vm.undecided = !vm.holds && !vm.counterexample;
  vm.guarantee = fmt::format("verified (interval branch and bound of the minors, {} boxes; the Cauchy-Binet vertex "
                             "minimum is skipped: 2^{} vertices)",
                             vm.evaluations, m);
  vm.message = fmt::format("min leading minor in [{:.9g}, {:.9g}] ({})", vm.worst, vm.attained, b.message);
  return vm;
}

MethodResult verified(const MethodInputs& in, const ParameterBox& box, const BoxAnalysisOptions& options) {
  BoxWorstCase vm = verified_minors(in, box, options);

  // ε: minimisation of F (−∞ where the minors fail).
  BoxWorstCase ve = make_worst(BoxQuantity::Epsilon, BoxMethod::Verified);
  BranchAndBoundOptions o;
  o.abs_tolerance = options.epsilon_tolerance;
  o.rel_tolerance = 0.0;
  // The bracket's refinement on a share of the budget; the decisions below on all of it.
  o.max_boxes = std::max(1L, options.max_boxes / kBracketBudgetShare);
  DominanceBounder f(in.scenario.B, in.K);
  if (vm.counterexample) {
    ve.worst = ve.attained = -kInf;
    ve.at = vm.at;
    ve.counterexample = true;
    ve.message = "undefined where a leading minor is <= 0 (no S*T factorization)";
  } else {
    BounderPool<DominanceBounder> pool(f, o.threads);
    BranchAndBoundResult b = branch_and_bound_minimize(pool.workers, box.lambda_lo, box.lambda_hi, o);
    ve.worst = b.lower;
    ve.attained = b.upper;
    ve.at = b.point;
    ve.evaluations = b.boxes;
    decide_at_zero(pool.workers, box, o, options.max_boxes, ve);
    ve.holds = ve.worst > 0.0;
    ve.counterexample = ve.attained <= 0.0;
    ve.undecided = !ve.holds && !ve.counterexample;
    ve.message = fmt::format("min epsilon in [{:.9g}, {:.9g}] ({})", ve.worst, ve.attained, b.message);
  }
  ve.guarantee = boxes_label(ve.evaluations);

  MethodResult r;
  if (options.beta) {
    BoxWorstCase vb = make_worst(BoxQuantity::BetaRequired, BoxMethod::Verified);
    if (!ve.holds && ve.counterexample) {
      vb.worst = vb.attained = kInf;
      vb.at = ve.at;
      vb.counterexample = true;
      vb.message = "undefined where epsilon <= 0 or no S*T factorization exists";
    } else {
      BetaBounder g(in.scenario.B, in.K, in.blocks, in.scenario.gains.gamma);
      g.probe(descend_vertices([&](const double* x) { return g.point_value(x); }, box.lambda_lo, box.lambda_hi));
      BranchAndBoundOptions ob = o;
      ob.abs_tolerance = 0.0;
      ob.rel_tolerance = options.beta_relative_tolerance;
      BounderPool<BetaBounder> pool(g, ob.threads);
      const BranchAndBoundResult b = branch_and_bound_minimize(pool.workers, box.lambda_lo, box.lambda_hi, ob);
      vb.worst = -b.lower;
      vb.attained = -b.upper;
      vb.at = b.point;
      vb.evaluations = b.boxes;
      if (vb.worst >= in.beta_min && vb.attained < in.beta_min) {
        BranchAndBoundOptions od = ob;
        od.threshold = -in.beta_min;
        od.max_boxes = options.max_boxes;
        const BranchAndBoundResult d = branch_and_bound_minimize(pool.workers, box.lambda_lo, box.lambda_hi, od);
        vb.evaluations += d.boxes;
        if (d.status == BranchAndBoundStatus::Proved) vb.worst = std::min(vb.worst, -d.lower);
        if (d.status == BranchAndBoundStatus::Counterexample) {
          vb.attained = -d.upper;
          vb.at = d.point;
        }
      }
      vb.holds = vb.worst < in.beta_min;
      vb.counterexample = vb.attained >= in.beta_min;
      vb.undecided = !vb.holds && !vb.counterexample;
      vb.message = fmt::format("max beta_required in [{:.9g}, {:.9g}] ({})", vb.attained, vb.worst, b.message);
    }
    vb.guarantee = fmt::format("verified over the parameter box and in time (interval branch and bound, {} boxes; "
                               "zeta: proven bounds from {} samples)",
                               vb.evaluations, in.blocks.samples());
    r.beta = vb;
  }
  if (options.ks) {
    // The Lyapunov margins: minimisation, then the decision at 0 when the bracket straddles it.
    auto lyapunov = [&](BoxQuantity q, LyapunovMargin which) {
      BoxWorstCase w = make_worst(q, BoxMethod::Verified);
      if (vm.counterexample) {  // the margins need S and T, not ε > 0
        w.worst = w.attained = -kInf;
        w.at = vm.at;
        w.counterexample = true;
        w.message = "undefined where no S*T factorization exists";
        w.guarantee = boxes_label(0);
        return w;
      }
      // The decision at 0 only (a proof of margin > 0 or a proven counterexample): the verdict
      // needs no more, and the interval M and W widen with k_s, which would make a tight
      // bracket of the minimum costly.
      LyapunovBounder h(in.scenario.B, in.K, in.scenario.A, in.scenario.gains.gamma, in.scenario.gains.k_s, which);
      h.probe(descend_vertices([&](const double* x) { return h.point_value(x); }, box.lambda_lo, box.lambda_hi));
      BranchAndBoundOptions od = o;
      od.threshold = 0.0;
      od.max_boxes = options.max_boxes;
      BounderPool<LyapunovBounder> pool(h, od.threads);
      const BranchAndBoundResult b = branch_and_bound_minimize(pool.workers, box.lambda_lo, box.lambda_hi, od);
      // A proof by the leading minors (BoxBound::proved) shows margin > 0 without lifting the
      // eigenvalue bound above 0; 0 is then the lower bound.
      w.worst = b.status == BranchAndBoundStatus::Proved ? std::max(b.lower, 0.0) : b.lower;
      w.attained = b.upper;
      w.at = b.point;
      w.evaluations = b.boxes;
      w.holds = b.status == BranchAndBoundStatus::Proved || w.worst > 0.0;
      w.counterexample = w.attained <= 0.0;
      w.undecided = !w.holds && !w.counterexample;
      w.message = fmt::format("min {} in [{:.9g}, {:.9g}] (decision at 0: {})", to_string(q), w.worst, w.attained,
                              b.message);
      w.guarantee = boxes_label(w.evaluations);
      if (b.status == BranchAndBoundStatus::Proved && !(b.lower > 0.0))
        w.guarantee.insert(w.guarantee.size() - 1,
                           q == BoxQuantity::WMinEig
                               ? "; W > 0 where the eigenvalue bound is not above 0 by its leading minors, so the "
                                 "proven lower bound is 0"
                               : "; rho2^2 < 4 lambda0 lambda_min(k_s) where the norm bound does not show it by the "
                                 "leading minors of 4 lambda0 lambda_min(k_s) I - M M^T, so the proven lower bound is 0");
      return w;
    };
    r.ks = lyapunov(BoxQuantity::KsMargin, LyapunovMargin::Paper);
    r.W = lyapunov(BoxQuantity::WMinEig, LyapunovMargin::W);
  }
  r.minors = vm;
  r.epsilon = ve;
  return r;
}

}  // namespace

BoxCheck condition_of(BoxQuantity q) {
  switch (q) {
    case BoxQuantity::MinLeadingMinor: return BoxCheck::Minors;
    case BoxQuantity::Epsilon: return BoxCheck::Dominance;
    case BoxQuantity::BetaRequired: return BoxCheck::Beta;
    case BoxQuantity::KsMargin: return BoxCheck::Ks;
    case BoxQuantity::WMinEig: return BoxCheck::W;
  }
  return BoxCheck::None;
}

std::string_view condition_name(BoxQuantity q) { return to_string(condition_of(q)); }

void BoxAnalysisOptions::validate() const {
  require_positive("", "epsilon_tolerance", epsilon_tolerance);
  require_positive("", "beta_relative_tolerance", beta_relative_tolerance);
  if (max_boxes < 1) fail_constraint("", "max_boxes", std::to_string(max_boxes), "must be >= 1");
}

BoxAnalysis EnvelopeAnalyzer::analyze(const ParameterBox& box, const BoxAnalysisOptions& options) const {
  options.validate();
  BoxAnalysis a;
  a.box = box;
  a.beta_given = beta_min_;
  const MethodInputs in{scenario_, K_, zeta_blocks_, beta_min_};
  PointEvaluator ev(scenario_);
  std::optional<MethodResult> c;
  auto add = [&](const MethodResult& r) {
    a.minors.push_back(r.minors);
    a.epsilon.push_back(r.epsilon);
    if (options.beta) a.beta.push_back(r.beta);
    if (options.ks) {
      a.ks.push_back(r.ks);
      a.W.push_back(r.W);
    }
  };
  const bool corners_skipped = options.corners && box.lambda_lo.size() > kMaxCornerArrays;
  if (options.corners && !corners_skipped) {
    c = corners(in, box, options, ev);
    add(*c);
  }
  if (options.optimized) add(optimized(in, box, options, ev, c ? &*c : nullptr));
  if (options.verified) {
    const MethodResult v = verified(in, box, options);
    add(v);
    a.verified_minors = v.minors.holds;
    a.verified_dominance = v.minors.holds && v.epsilon.holds;
    a.verified_beta = options.beta && a.verified_dominance && v.beta.holds;
    a.verified_ks = options.ks && a.verified_dominance && v.ks.holds;
    a.verified_W = options.ks && a.verified_dominance && v.W.holds;
    a.certified = a.verified_beta && a.verified_ks;
    a.certified_with_W = a.verified_beta && a.verified_W;
  }
  a.message = !options.verified ? "no verified method run: nothing is proven"
              : a.certified     ? "every condition of Theorem 1 is proven on the whole box"
              : a.certified_with_W
                  ? "every condition is proven on the whole box with W > 0 in place of (46); (46) itself is not"
              : !options.beta || !options.ks ? "not certified: not every condition was analysed"
                                             : "not every condition is proven on the box";
  if (corners_skipped) {
    a.corners_skipped = fmt::format("the corners method is skipped: 2^{} vertices are too many (it runs up to {} arrays)",
                                    box.lambda_lo.size(), kMaxCornerArrays);
    a.message += "; " + a.corners_skipped;
  }
  // The conditions are properties of the matrices; the proof that they imply convergence holds
  // for the convergent sign of mu1' only.
  if (scenario_.controller.mu1_sign != Mu1Sign::Convergent) {
    a.certified = false;
    a.certified_with_W = false;
    a.controller_sign_ok = false;
    a.message += "; not certified: " + std::string(kPaperSignMessage);
  }
  return a;
}

}  // namespace sjacert
