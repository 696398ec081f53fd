#include "analysis/envelope.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <tuple>

#include <fmt/format.h>

#include "analysis/monte_carlo.hpp"
#include "analysis/point_evaluator.hpp"
#include "model/allocation.hpp"
#include "model/input_error.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/interval.hpp"
#include "solvers/interval_ldu.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Value given to the optimizer where the quantity is undefined (no S·T factorization, ε ≤ 0
/// for β): NLopt needs finite values; ε ≤ 1 always and the optimizer only has to recognise the
/// point as worse than any defined one, which this does for any practical problem (the result
/// is then reported as a counterexample, never as a number).
constexpr double kUndefinedPenalty = 1e10;

/// Relative allowance for the floating-point evaluation of ζ at the centre matrix (a max of
/// Euclidean norms of n-term products: relative error ≤ (n + 3)·2⁻⁵³ ≈ 1e-15 for n ≤ 6); three
/// orders of magnitude of headroom.
constexpr double kZetaRoundingAllowance = 1e-12;

// --- splitmix64: a counter-based generator, so sample i is a pure function of (seed, i).
std::uint64_t splitmix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double uniform01(std::uint64_t& state) { return static_cast<double>(splitmix(state) >> 11) * 0x1.0p-53; }
std::uint64_t stream_state(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t s = seed ^ 0xD1B54A32D192ED03ull;
  splitmix(s);
  return s ^ (index * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull);
}

int resolve_threads(int requested) {
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return requested > 0 ? requested : hw;
}

/// Runs fn(task) for task = 0..count−1 on `threads` threads (the caller is one of them).
template <class Fn>
void parallel_tasks(int count, int threads, Fn&& fn) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int k; (k = next.fetch_add(1)) < count;) {
      try {
        fn(k);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < std::min(threads, count); ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

double min_valid_minor(const PointEvaluator& ev) {
  const auto& st = ev.st();
  const int valid = st.status() == StStatus::Exists ? static_cast<int>(st.size()) : st.failed_minor() + 1;
  double v = kInf;
  for (int k = 0; k < valid; ++k) v = std::min(v, st.minors()(k));
  return v;
}

// ---------------------------------------------------------------------------------------------
// Rigorous bounders.

/// F(λ) = ε(λ) where all leading minors are positive, −∞ elsewhere.
struct DominanceBounder {
  IntervalLdu ldu;
  int m;
  void operator()(const double* lo, const double* hi, BoxBound& out) {
    const LduBoxEnclosure& e = ldu.enclose(lo, hi, false);
    if (e.pivots == PivotStatus::Positive) {
      out.lower = e.epsilon.lo;
      for (int j = 0; j < m; ++j) {
        bool up = true, down = true;
        for (int i = 0; i + 1 < e.n; ++i) {
          const Interval& g = e.margin_gradient[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
          up = up && g.lo >= 0.0;
          down = down && g.hi <= 0.0;
        }
        out.monotone[static_cast<std::size_t>(j)] = (up && e.n > 1) ? 1 : (down && e.n > 1) ? -1 : 0;
      }
    } else {
      out.lower = -kInf;
    }
    const LduBoxEnclosure& p = ldu.enclose(out.point.data(), out.point.data(), false);
    out.upper = p.pivots == PivotStatus::Positive ? p.epsilon.hi
                : p.pivots == PivotStatus::NotPositive ? -kInf : kInf;
  }
};

/// G(λ) = −β_required(λ) (so that its minimum is the worst β), −∞ where ε ≤ 0 or no S·T.
/// ζ over the box: for M = S⁻¹ in the interval matrix [M] = M_c ± R,
///   ζ(M) ≤ ζ(M_c) + Lip·‖R‖_F,  Lip = max(max_k ‖v_k‖, ‖P‖₂ + τ),
/// because ζ(M) = max(max_k ‖M v_k‖, σ_max(M P) + ‖M‖_F τ) (analysis/disturbance_bounds) and
/// each term is Lipschitz in M with that constant (‖E‖₂ ≤ ‖E‖_F).  Rigorous over the parameter
/// box; the time samples v_k are what they are (sampled in time).
struct BetaBounder {
  IntervalLdu ldu;
  FastZeta zeta;
  Interval gamma;
  double lip_Nd, lip_Nd_dot;
  Eigen::MatrixXd Mc;

  /// [lower, upper] of β_required given the S⁻¹ and ε enclosures (requires ε.lo > 0).
  Interval beta_range(const LduBoxEnclosure& e) {
    const int n = e.n;
    Interval rf2(0.0);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const Interval& s = e.S_inv_at(a, b);
        const double c = s.mid();
        Mc(a, b) = c;
        const double r = next_up(std::max(s.hi - c, c - s.lo));
        rf2 += sqr(Interval(r));
      }
    const Interval rf = sqrt(rf2);
    // ‖M_c‖_F ≥ ‖M_c‖₂: a valid σ for the pruning of FastZeta.
    const FastZeta::Values z = zeta(Mc, Mc.norm() * (1.0 + 1e-12));
    const Interval rel(1.0 - kZetaRoundingAllowance, 1.0 + kZetaRoundingAllowance);
    const Interval z1 = Interval(z.zeta_Nd1) * rel + Interval(-1.0, 1.0) * (rf * Interval(lip_Nd));
    const Interval z2 = Interval(z.zeta_Nd1_dot) * rel + Interval(-1.0, 1.0) * (rf * Interval(lip_Nd_dot));
    const Interval zz1{std::max(0.0, z1.lo), z1.hi}, zz2{std::max(0.0, z2.lo), z2.hi};
    return (zz1 + zz2 / gamma) / e.epsilon;
  }

  void operator()(const double* lo, const double* hi, BoxBound& out) {
    const LduBoxEnclosure& e = ldu.enclose(lo, hi, true);
    out.lower = (e.pivots == PivotStatus::Positive && e.epsilon.lo > 0.0) ? -beta_range(e).hi : -kInf;
    const LduBoxEnclosure& p = ldu.enclose(out.point.data(), out.point.data(), true);
    if (p.pivots == PivotStatus::NotPositive) out.upper = -kInf;
    else if (p.pivots == PivotStatus::Unknown) out.upper = kInf;
    else if (p.epsilon.hi <= 0.0) out.upper = -kInf;  // ε ≤ 0 proven: β_required undefined
    else if (p.epsilon.lo <= 0.0) out.upper = kInf;
    else out.upper = -beta_range(p).lo;
  }
};

}  // namespace

namespace {

/// An upper bound of λ_max of a symmetric matrix: the closed-form 3×3 solver when n = 3 (its
/// relative error is far below the 1e-9 headroom added), the iterative one otherwise; capped
/// by the Frobenius norm, which is always an upper bound.
double spectral_bound(const Eigen::MatrixXd& M, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig) {
  double lmax = 0.0;
  if (M.rows() == 3) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> e3;
    e3.computeDirect(Eigen::Matrix3d(M), Eigen::EigenvaluesOnly);
    lmax = e3.eigenvalues()(2);
  } else {
    eig.compute(M, Eigen::EigenvaluesOnly);
    lmax = eig.eigenvalues().maxCoeff();
  }
  return std::min(lmax * (1.0 + 1e-9) + 1e-300, M.norm() * (1.0 + 1e-12));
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

/// [1 − p w⁻, 1 + p w⁺] for m arrays.
std::pair<Eigen::VectorXd, Eigen::VectorXd> lambda_box(Eigen::Index m, double p, const BoxShape& shape) {
  if (!(p >= 0.0) || !std::isfinite(p)) throw InputError("deviation", fmt::format("{} must be a finite number >= 0", p));
  const Eigen::VectorXd wm = shape.minus.size() ? shape.minus : Eigen::VectorXd::Ones(m);
  const Eigen::VectorXd wp = shape.plus.size() ? shape.plus : Eigen::VectorXd::Ones(m);
  if (wm.size() != m || wp.size() != m)
    throw InputError("box shape", fmt::format("expected {} weights (one per SJA array)", m));
  if ((wm.array() < 0.0).any() || (wp.array() < 0.0).any()) throw InputError("box shape", "weights must be >= 0");
  std::pair<Eigen::VectorXd, Eigen::VectorXd> b{Eigen::VectorXd::Ones(m) - p * wm, Eigen::VectorXd::Ones(m) + p * wp};
  if ((b.first.array() <= 0.0).any())
    throw InputError("deviation", fmt::format("{} makes theta1* <= 0 (p * weight must stay below 1)", p));
  return b;
}

/// Bisection for p* with a rigorous test (see PStarResult).
template <class Test>
PStarResult bisect_p_star(BoxCondition condition, const PStarOptions& options, Test&& test_box) {
  PStarResult r;
  r.condition = condition;
  r.tolerance = options.tolerance;
  if (!(options.tolerance > 0.0)) throw InputError("p_star tolerance", "must be > 0");
  const int expected =
      2 + static_cast<int>(std::ceil(std::log2(std::max(1.0, options.max_deviation / options.tolerance))));
  auto test = [&](double p) {
    const VerifyResult v = test_box(p);
    ++r.tests;
    r.boxes += v.boxes;
    if (options.progress) options.progress(std::min(r.tests, expected), expected);
    return v;
  };
  auto record_fail = [&](double p, const VerifyResult& v) {
    r.p_fail = p;
    r.p_fail_refuted = v.status == VerifyStatus::Counterexample;
    r.counterexample = v.counterexample;
    r.failing = v.failing;
  };
  const VerifyResult v0 = test(0.0);
  if (v0.status != VerifyStatus::Proved) {
    r.status = PStarStatus::FailsAtNominal;
    record_fail(0.0, v0);
    r.message = fmt::format("{} fails already at the nominal point (p = 0): {}", to_string(condition), v0.message);
    return r;
  }
  const VerifyResult vmax = test(options.max_deviation);
  if (vmax.status == VerifyStatus::Proved) {
    r.status = PStarStatus::BeyondMaximum;
    r.p_star = options.max_deviation;
    r.message = fmt::format("{} proven on the whole box up to p = {} (the search limit)", to_string(condition),
                            options.max_deviation);
    return r;
  }
  record_fail(options.max_deviation, vmax);
  double lo = 0.0, hi = options.max_deviation;
  while (hi - lo > options.tolerance) {
    const double mid = 0.5 * (lo + hi);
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
                          to_string(condition), lo, r.p_fail_refuted ? "refuted" : "undecided", hi, r.failing,
                          options.tolerance);
  return r;
}

std::string boxes_label(long boxes) { return fmt::format("verified (interval branch and bound, {} boxes)", boxes); }

}  // namespace

// -------------------------------------------------------------------------------------------------

const char* to_string(BoxMethod method) {
  switch (method) {
    case BoxMethod::Corners: return "corners";
    case BoxMethod::Optimized: return "optimized";
    case BoxMethod::Verified: return "verified";
  }
  return "?";
}
const char* to_string(BoxQuantity q) {
  switch (q) {
    case BoxQuantity::MinLeadingMinor: return "min_leading_minor";
    case BoxQuantity::Epsilon: return "epsilon";
    case BoxQuantity::BetaRequired: return "beta_required";
  }
  return "?";
}
const char* condition_name(BoxQuantity q) {
  switch (q) {
    case BoxQuantity::MinLeadingMinor: return "minors";
    case BoxQuantity::Epsilon: return "dominance";
    case BoxQuantity::BetaRequired: return "beta";
  }
  return "?";
}
const char* to_string(VerifyStatus s) {
  switch (s) {
    case VerifyStatus::Proved: return "proved";
    case VerifyStatus::Counterexample: return "counterexample";
    case VerifyStatus::Undecided: return "undecided";
  }
  return "?";
}
const char* to_string(PStarStatus s) {
  switch (s) {
    case PStarStatus::Bracketed: return "bracketed";
    case PStarStatus::BeyondMaximum: return "beyond_maximum";
    case PStarStatus::FailsAtNominal: return "fails_at_nominal";
  }
  return "?";
}
const char* to_string(BoxCondition c) {
  switch (c) {
    case BoxCondition::Dominance: return "minors and dominance (21)";
    case BoxCondition::Beta: return "beta bound (33)";
  }
  return "?";
}

ParameterBox deviation_box(const Scenario& s, double p, const BoxShape& shape) {
  ParameterBox b;
  b.p = p;
  std::tie(b.lambda_lo, b.lambda_hi) = lambda_box(s.m(), p, shape);
  b.theta2_deviation = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), std::min(p, 0.999)));
  return b;
}

ParameterBox scenario_box(const Scenario& s) {
  const RelativeBounds& d = s.uncertainty.theta1;
  ParameterBox b;
  b.p = d.max_deviation();
  b.lambda_lo = Eigen::VectorXd::Ones(s.m()) - d.minus;
  b.lambda_hi = Eigen::VectorXd::Ones(s.m()) + d.plus;
  b.theta2_deviation = s.uncertainty.theta2;
  return b;
}

EnvelopeAnalyzer::EnvelopeAnalyzer(const Scenario& scenario, const DisturbanceSamplingOptions& sampling)
    : scenario_(scenario),
      K_(allocation_matrix(scenario)),
      samples_(sample_disturbances(scenario, sampling)),
      sorted_(samples_) {
  if (scenario.n() > kMaxIntervalStates || scenario.m() > kMaxIntervalParameters ||
      scenario.m() > kMaxBranchDimension)
    throw InputError(scenario.source, fmt::format("the box analysis supports n <= {} states and m <= {} arrays",
                                                  kMaxIntervalStates, kMaxIntervalParameters));
  beta_min_ = scenario.gains.beta.size() ? scenario.gains.beta.minCoeff() : 0.0;
  // Lipschitz constants of ζ(M) in ‖M‖_F (see BetaBounder), rounded up.
  auto lip = [](const Eigen::MatrixXd& V, const Eigen::MatrixXd& P, double tau) {
    double vmax = 0.0;
    for (Eigen::Index k = 0; k < V.cols(); ++k) vmax = std::max(vmax, V.col(k).norm());
    const double p2 = P.size() ? Eigen::JacobiSVD<Eigen::MatrixXd>(P).singularValues()(0) : 0.0;
    // 1e-12 relative headroom for the rounding of these norms.
    return std::max(vmax, p2 + tau) * (1.0 + 1e-12) + std::numeric_limits<double>::min();
  };
  lipschitz_Nd_ = lip(samples_.Nd, samples_.Nd_periodic, samples_.tail_bound_Nd);
  lipschitz_Nd_dot_ = lip(samples_.Nd_dot, samples_.Nd_dot_periodic, samples_.tail_bound_Nd_dot);
}

VerifyResult verify_dominance(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const Eigen::VectorXd& lo,
                              const Eigen::VectorXd& hi, long max_boxes) {
  VerifyResult r;
  // 1. Minors: exact vertex minimum (Cauchy–Binet) in interval arithmetic.
  const MinorBoxMinimum mm = leading_minor_box_minimum(B, K, lo, hi);
  double lower = kInf, upper = kInf;
  int worst_k = 0;
  for (std::size_t k = 0; k < mm.minimum.size(); ++k) {
    if (mm.minimum[k].hi < upper) worst_k = static_cast<int>(k);
    lower = std::min(lower, mm.minimum[k].lo);
    upper = std::min(upper, mm.minimum[k].hi);
  }
  if (upper <= 0.0) {
    r.status = VerifyStatus::Counterexample;
    r.failing = "minors";
    r.counterexample = mm.argmin[static_cast<std::size_t>(worst_k)];
    r.message = fmt::format("leading minor {} is <= {:.3g} at a vertex (proven)", worst_k + 1, upper);
    return r;
  }
  // 2. Dominance (also re-proves the minors inside the LDU enclosure).
  const Eigen::Index m = lo.size();
  BranchAndBoundOptions o;
  o.threshold = 0.0;
  o.max_boxes = max_boxes;
  {
    DominanceBounder f{IntervalLdu(B, K), static_cast<int>(m)};
    const BranchAndBoundResult b = branch_and_bound_minimize(std::ref(f), lo, hi, o);
    r.boxes += b.boxes;
    if (b.status == BranchAndBoundStatus::Counterexample) {
      r.status = VerifyStatus::Counterexample;
      r.counterexample = b.point;
      const LduBoxEnclosure& e = f.ldu.enclose(b.point.data(), b.point.data(), false);
      r.failing = e.pivots == PivotStatus::Positive ? "dominance" : "minors";
      r.message = fmt::format("{} fails at a point (proven in interval arithmetic), {} boxes", r.failing, b.boxes);
      return r;
    }
    if (b.status != BranchAndBoundStatus::Proved) {
      r.status = VerifyStatus::Undecided;
      r.failing = "dominance";
      r.counterexample = b.point;
      r.message = fmt::format("dominance undecided: {}", b.message);
      return r;
    }
  }
  r.status = VerifyStatus::Proved;
  r.message = fmt::format("minors > 0 and epsilon > 0 proven on the whole box ({} boxes)", r.boxes);
  return r;
}

PStarResult p_star_dominance(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const PStarOptions& options) {
  return bisect_p_star(BoxCondition::Dominance, options, [&](double p) {
    const auto [lo, hi] = lambda_box(B.cols(), p, options.shape);
    return verify_dominance(B, K, lo, hi, options.max_boxes);
  });
}

VerifyResult EnvelopeAnalyzer::verify(const ParameterBox& box, BoxCondition condition, long max_boxes) const {
  VerifyResult r = verify_dominance(scenario_.B, K_, box.lambda_lo, box.lambda_hi, max_boxes);
  if (r.status != VerifyStatus::Proved) return r;
  if (condition == BoxCondition::Dominance) return r;
  BranchAndBoundOptions o;
  o.max_boxes = max_boxes;
  // 3. β: prove −β_required > −β_min.
  {
    BetaBounder g{IntervalLdu(scenario_.B, K_), FastZeta(sorted_), Interval(scenario_.gains.gamma),
                  lipschitz_Nd_, lipschitz_Nd_dot_, Eigen::MatrixXd(scenario_.n(), scenario_.n())};
    o.threshold = -beta_min_;
    const BranchAndBoundResult b = branch_and_bound_minimize(std::ref(g), box.lambda_lo, box.lambda_hi, o);
    r.boxes += b.boxes;
    if (b.status == BranchAndBoundStatus::Proved) {
      r.status = VerifyStatus::Proved;
      r.message = fmt::format("beta_min = {:.6g} > beta_required on the whole box ({} boxes; zeta sampled in time)",
                              beta_min_, r.boxes);
    } else if (b.status == BranchAndBoundStatus::Counterexample) {
      r.status = VerifyStatus::Counterexample;
      r.failing = "beta";
      r.counterexample = b.point;
      r.message = fmt::format("beta_required >= beta_min = {:.6g} at a point (beta_required >= {:.6g})", beta_min_,
                              -b.upper);
    } else {
      r.status = VerifyStatus::Undecided;
      r.failing = "beta";
      r.counterexample = b.point;
      r.message = fmt::format("beta undecided: {}", b.message);
    }
  }
  return r;
}

BoxAnalysis EnvelopeAnalyzer::analyze(const ParameterBox& box, const BoxAnalysisOptions& options) const {
  BoxAnalysis a;
  a.box = box;
  a.beta_given = beta_min_;
  const Eigen::Index m = box.lambda_lo.size();
  PointEvaluator ev(scenario_);

  // --- corners
  if (options.corners) {
    if (m > 24) throw InputError("corners", "more than 2^24 vertices");
    BoxWorstCase cm = make_worst(BoxQuantity::MinLeadingMinor, BoxMethod::Corners),
                 ce = make_worst(BoxQuantity::Epsilon, BoxMethod::Corners),
                 cb = make_worst(BoxQuantity::BetaRequired, BoxMethod::Corners);
    cm.worst = ce.worst = kInf;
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
        const double b = ev.beta_required(samples_);
        if (b > cb.worst || cb.at.size() == 0) { cb.worst = b; cb.at = x; }
      }
    }
    for (BoxWorstCase* w : {&cm, &ce, &cb}) {
      w->attained = w->worst;
      w->evaluations = static_cast<long>(count);
    }
    cm.holds = cm.worst > 0.0;
    ce.holds = ce.worst > 0.0;
    cb.holds = cb.worst < beta_min_;
    cm.counterexample = !cm.holds;
    ce.counterexample = !ce.holds;
    cb.counterexample = !cb.holds;
    cm.guarantee = fmt::format("corners ({} vertices; exact for the minors: multilinear in lambda)", count);
    ce.guarantee = fmt::format("corners ({} vertices; an estimate: epsilon is rational in lambda)", count);
    cb.guarantee = fmt::format("corners ({} vertices; an estimate; zeta sampled in time, {} samples)", count,
                               samples_.samples());
    a.minors.push_back(cm);
    a.epsilon.push_back(ce);
    if (options.beta) a.beta.push_back(cb);
  }

  // --- optimized
  if (options.optimized) {
    auto run = [&](BoxQuantity q) {
      BoxWorstCase w = make_worst(q, BoxMethod::Optimized);
      Objective f = [&](const Eigen::Ref<const Eigen::VectorXd>& x) -> double {
        const PointAnalysis& p = ev.evaluate(x);
        switch (q) {
          case BoxQuantity::MinLeadingMinor: return min_valid_minor(ev);
          case BoxQuantity::Epsilon: return p.exists ? p.epsilon : -kUndefinedPenalty;
          case BoxQuantity::BetaRequired: {
            const double b = ev.beta_required(samples_);
            return std::isfinite(b) ? -b : -kUndefinedPenalty;
          }
        }
        return 0.0;
      };
      GlobalMinimizeOptions go = options.optimizer;
      // Start the polish also from the worst corner when available.
      const std::vector<BoxWorstCase>& prior =
          q == BoxQuantity::MinLeadingMinor ? a.minors : q == BoxQuantity::Epsilon ? a.epsilon : a.beta;
      if (!prior.empty() && prior.front().at.size() == m) go.extra_starts.push_back(prior.front().at);
      const GlobalMinimizeResult r = global_minimize(f, box.lambda_lo, box.lambda_hi, go);
      w.at = r.x;
      ev.evaluate(r.x);
      const PointAnalysis p = ev.last();
      switch (q) {
        case BoxQuantity::MinLeadingMinor: w.worst = min_valid_minor(ev); w.holds = w.worst > 0.0; break;
        case BoxQuantity::Epsilon: w.worst = p.epsilon; w.holds = w.worst > 0.0; break;
        case BoxQuantity::BetaRequired: w.worst = ev.beta_required(samples_); w.holds = w.worst < beta_min_; break;
      }
      w.attained = w.worst;
      w.counterexample = !w.holds;
      w.evaluations = r.evaluations;
      w.guarantee = fmt::format("optimized (global DIRECT-L + local polish, {} evaluations; {})", r.evaluations,
                                to_string(r.status));
      w.message = r.message;
      return w;
    };
    a.minors.push_back(run(BoxQuantity::MinLeadingMinor));
    a.epsilon.push_back(run(BoxQuantity::Epsilon));
    if (options.beta) a.beta.push_back(run(BoxQuantity::BetaRequired));
  }

  // --- verified
  if (options.verified) {
    BoxWorstCase vm = make_worst(BoxQuantity::MinLeadingMinor, BoxMethod::Verified);
    const MinorBoxMinimum mm = leading_minor_box_minimum(scenario_.B, K_, box.lambda_lo, box.lambda_hi);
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
    a.minors.push_back(vm);
    a.verified_minors = vm.holds;

    // ε: minimisation of F (−∞ where the minors fail).
    BoxWorstCase ve = make_worst(BoxQuantity::Epsilon, BoxMethod::Verified);
    BranchAndBoundOptions o;
    o.abs_tolerance = options.epsilon_tolerance;
    o.rel_tolerance = 0.0;
    o.max_boxes = options.max_boxes;
    DominanceBounder f{IntervalLdu(scenario_.B, K_), static_cast<int>(m)};
    if (vm.counterexample) {
      ve.worst = ve.attained = -kInf;
      ve.at = vm.at;
      ve.counterexample = true;
      ve.message = "undefined where a leading minor is <= 0 (no S*T factorization)";
    } else {
      BranchAndBoundResult b = branch_and_bound_minimize(std::ref(f), box.lambda_lo, box.lambda_hi, o);
      ve.worst = b.lower;
      ve.attained = b.upper;
      ve.at = b.point;
      ve.evaluations = b.boxes;
      if (ve.worst <= 0.0 && ve.attained > 0.0) {  // bracket straddles 0: decide it
        BranchAndBoundOptions od = o;
        od.threshold = 0.0;
        const BranchAndBoundResult d = branch_and_bound_minimize(std::ref(f), box.lambda_lo, box.lambda_hi, od);
        ve.evaluations += d.boxes;
        if (d.status == BranchAndBoundStatus::Proved) ve.worst = std::max(ve.worst, d.lower);
        if (d.status == BranchAndBoundStatus::Counterexample) {
          ve.attained = d.upper;
          ve.at = d.point;
        }
      }
      ve.holds = ve.worst > 0.0;
      ve.counterexample = ve.attained <= 0.0;
      ve.undecided = !ve.holds && !ve.counterexample;
      ve.message = fmt::format("min epsilon in [{:.9g}, {:.9g}] ({})", ve.worst, ve.attained, b.message);
    }
    ve.guarantee = boxes_label(ve.evaluations);
    a.epsilon.push_back(ve);
    a.verified_dominance = vm.holds && ve.holds;

    if (options.beta) {
      BoxWorstCase vb = make_worst(BoxQuantity::BetaRequired, BoxMethod::Verified);
      if (!ve.holds && ve.counterexample) {
        vb.worst = vb.attained = kInf;
        vb.at = ve.at;
        vb.counterexample = true;
        vb.message = "undefined where epsilon <= 0 or no S*T factorization exists";
      } else {
        BetaBounder g{IntervalLdu(scenario_.B, K_), FastZeta(sorted_), Interval(scenario_.gains.gamma),
                      lipschitz_Nd_, lipschitz_Nd_dot_, Eigen::MatrixXd(scenario_.n(), scenario_.n())};
        BranchAndBoundOptions ob = o;
        ob.abs_tolerance = 0.0;
        ob.rel_tolerance = options.beta_relative_tolerance;
        const BranchAndBoundResult b = branch_and_bound_minimize(std::ref(g), box.lambda_lo, box.lambda_hi, ob);
        vb.worst = -b.lower;
        vb.attained = -b.upper;
        vb.at = b.point;
        vb.evaluations = b.boxes;
        if (vb.worst >= beta_min_ && vb.attained < beta_min_) {
          BranchAndBoundOptions od = ob;
          od.threshold = -beta_min_;
          const BranchAndBoundResult d = branch_and_bound_minimize(std::ref(g), box.lambda_lo, box.lambda_hi, od);
          vb.evaluations += d.boxes;
          if (d.status == BranchAndBoundStatus::Proved) vb.worst = std::min(vb.worst, -d.lower);
          if (d.status == BranchAndBoundStatus::Counterexample) {
            vb.attained = -d.upper;
            vb.at = d.point;
          }
        }
        vb.holds = vb.worst < beta_min_;
        vb.counterexample = vb.attained >= beta_min_;
        vb.undecided = !vb.holds && !vb.counterexample;
        vb.message = fmt::format("max beta_required in [{:.9g}, {:.9g}] ({})", vb.attained, vb.worst, b.message);
      }
      vb.guarantee = fmt::format("verified over the parameter box (interval branch and bound, {} boxes); "
                                 "zeta sampled in time ({} samples)",
                                 vb.evaluations, samples_.samples());
      a.beta.push_back(vb);
      a.verified_beta = a.verified_dominance && vb.holds;
    }
    a.certified = a.verified_dominance && (!options.beta || a.verified_beta);
  }
  a.message = options.verified
                  ? (a.certified ? "every analysed condition is proven on the whole box"
                                 : "not every condition is proven on the box")
                  : "no verified method run: nothing is proven";
  return a;
}

PStarResult EnvelopeAnalyzer::p_star(BoxCondition condition, const PStarOptions& options) const {
  PStarResult r = bisect_p_star(condition, options, [&](double p) {
    return verify(deviation_box(scenario_, p, options.shape), condition, options.max_boxes);
  });
  if (r.status == PStarStatus::FailsAtNominal && condition == BoxCondition::Beta && beta_min_ <= 0.0)
    r.message += " (the configured beta is zero)";
  return r;
}

EnvelopeResult EnvelopeAnalyzer::sweep(const EnvelopeOptions& options) const {
  if (options.steps < 1) throw InputError("--steps", "must be at least 1");
  if (options.samples < 0) throw InputError("--samples", "must be >= 0");
  if (!(options.max_deviation >= 0.0)) throw InputError("--max-deviation", "must be >= 0");
  EnvelopeResult res;
  res.seed = options.seed;
  res.threads_used = resolve_threads(options.threads);
  res.beta_given = beta_min_;
  res.preset_deviation = scenario_.uncertainty.theta1.max_deviation();
  res.disturbance_samples = samples_.samples();
  res.sampling_message = samples_.message;
  const int L = options.steps + 1;
  const int threads = res.threads_used;
  res.levels.resize(static_cast<std::size_t>(L));
  std::vector<ParameterBox> boxes;
  for (int k = 0; k < L; ++k) boxes.push_back(deviation_box(scenario_, options.max_deviation * k / options.steps, options.shape));
  const int mc_levels = options.simulate ? L : 0;
  const int total = L /*sampling*/ + L /*box analysis*/ + mc_levels + (options.verified ? 2 : 0);
  int done = 0;
  auto tick = [&] {
    ++done;
    if (options.progress) options.progress(done, total);
  };
  const Eigen::Index m = scenario_.m();

  // --- sampling: chunks of samples in parallel; chunk results merged in chunk order.
  constexpr long kChunk = 4096;
  for (int k = 0; k < L; ++k) {
    const ParameterBox& box = boxes[static_cast<std::size_t>(k)];
    const long N = options.samples;
    const int chunks = static_cast<int>((N + kChunk - 1) / kChunk);
    auto draw = [&](long i, Eigen::VectorXd& x) {
      std::uint64_t st = stream_state(options.seed, static_cast<std::uint64_t>(i));
      for (Eigen::Index j = 0; j < m; ++j) x(j) = box.lambda_lo(j) + uniform01(st) * (box.lambda_hi(j) - box.lambda_lo(j));
    };
    struct Partial {
      long minors = 0, dominance = 0, beta = 0, time_samples_used = 0;
      double min_eps = kInf, max_beta = -kInf;
    };
    std::vector<Partial> partial(static_cast<std::size_t>(chunks));
    parallel_tasks(chunks, threads, [&](int c) {
      PointEvaluator ev(scenario_);
      FastZeta zeta(sorted_);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scenario_.n());
      Eigen::VectorXd x(m);
      Partial& part = partial[static_cast<std::size_t>(c)];
      const long begin = c * kChunk, end = std::min(N, begin + kChunk);
      for (long i = begin; i < end; ++i) {
        draw(i, x);
        const PointAnalysis& p = ev.evaluate(x);
        part.min_eps = std::min(part.min_eps, p.epsilon);
        if (!p.exists) {
          part.max_beta = kInf;
          continue;
        }
        ++part.minors;
        if (!(p.epsilon > 0.0)) {
          part.max_beta = kInf;
          continue;
        }
        ++part.dominance;
        if (options.beta) {
          const double sigma = spectral_bound(ev.st().S_inv(), eig);
          const FastZeta::Values z = zeta(ev.st().S_inv(), sigma);
          part.time_samples_used = std::max(part.time_samples_used, z.visited);
          const double b = beta_required(z.zeta_Nd1, z.zeta_Nd1_dot, scenario_.gains.gamma, p.epsilon);
          part.max_beta = std::max(part.max_beta, b);
          if (b < beta_min_) ++part.beta;
        }
      }
    });
    EnvelopeLevel& lv = res.levels[static_cast<std::size_t>(k)];
    lv.p = box.p;
    lv.samples = N;
    Partial sum;
    for (const Partial& q : partial) {
      sum.minors += q.minors;
      sum.dominance += q.dominance;
      sum.beta += q.beta;
      sum.time_samples_used = std::max(sum.time_samples_used, q.time_samples_used);
      sum.min_eps = std::min(sum.min_eps, q.min_eps);
      sum.max_beta = std::max(sum.max_beta, q.max_beta);
    }
    const double dn = N > 0 ? static_cast<double>(N) : 1.0;
    lv.fraction_minors = sum.minors / dn;
    lv.fraction_dominance = sum.dominance / dn;
    lv.fraction_beta = options.beta ? sum.beta / dn : 0.0;
    lv.sampled_min_epsilon = sum.min_eps;
    lv.sampled_max_beta = sum.max_beta;
    lv.time_samples_used = sum.time_samples_used;
    tick();
  }

  // --- per-level corners and verified worst cases, levels in parallel.
  BoxAnalysisOptions bo = options.box;
  bo.corners = options.corners;
  bo.optimized = false;
  bo.verified = options.verified;
  bo.beta = options.beta;
  std::mutex tick_mutex;
  std::vector<BoxAnalysis> analyses(static_cast<std::size_t>(L));
  parallel_tasks(L, threads, [&](int k) { analyses[static_cast<std::size_t>(k)] = analyze(boxes[static_cast<std::size_t>(k)], bo); });
  for (int k = 0; k < L; ++k) {
    EnvelopeLevel& lv = res.levels[static_cast<std::size_t>(k)];
    const BoxAnalysis& a = analyses[static_cast<std::size_t>(k)];
    for (const BoxWorstCase& w : a.minors) {
      if (w.method == BoxMethod::Corners) lv.minors_corners = w;
      if (w.method == BoxMethod::Verified) {
        lv.minors_verified = w.holds;
        lv.minors_verified_bound = w.worst;
      }
    }
    for (const BoxWorstCase& w : a.epsilon) {
      if (w.method == BoxMethod::Corners) lv.epsilon_corners = w;
      if (w.method == BoxMethod::Verified) lv.epsilon_verified = w;
    }
    for (const BoxWorstCase& w : a.beta) {
      if (w.method == BoxMethod::Corners) lv.beta_corners = w;
      if (w.method == BoxMethod::Verified) lv.beta_verified = w;
    }
    tick();
  }

  // --- Monte Carlo simulation per level.
  for (int k = 0; k < mc_levels; ++k) {
    EnvelopeLevel& lv = res.levels[static_cast<std::size_t>(k)];
    const ParameterBox& box = boxes[static_cast<std::size_t>(k)];
    MonteCarloOptions mo = monte_carlo_options(options.run);
    mo.settings.cases = options.simulation_cases;
    mo.settings.seed = options.seed;
    mo.threads = options.threads;
    // The box in deviations; a symmetric box (its two sides equal up to the rounding of
    // 1 ± p) is drawn symmetrically with the larger side.
    Eigen::VectorXd minus(m), plus(m);
    for (Eigen::Index j = 0; j < m; ++j) {
      minus(j) = std::min(0.999, 1.0 - box.lambda_lo(j));
      plus(j) = box.lambda_hi(j) - 1.0;
      if (std::abs(plus(j) - minus(j)) <= 1e-12) minus(j) = plus(j) = std::min(0.999, std::max(minus(j), plus(j)));
    }
    mo.box = DeviationBox{{minus, plus}, box.theta2_deviation};
    const MonteCarloResult mc = run_monte_carlo(scenario_, mo);
    lv.simulated = mc.total;
    lv.simulated_converged = mc.converged;
    lv.fraction_converged = mc.total ? static_cast<double>(mc.converged) / mc.total : 0.0;
    tick();
  }

  // --- p* and p*_β, in parallel with each other.
  if (options.verified) {
    PStarOptions po = options.p_star;
    po.shape = options.shape;
    po.progress = nullptr;
    std::vector<PStarResult> ps(options.beta ? 2 : 1);
    parallel_tasks(static_cast<int>(ps.size()), threads, [&](int i) {
      ps[static_cast<std::size_t>(i)] = p_star(i == 0 ? BoxCondition::Dominance : BoxCondition::Beta, po);
    });
    res.p_star = ps[0];
    tick();
    if (options.beta) res.p_star_beta = ps[1];
    tick();
  }
  res.message = fmt::format("{} levels, {} samples per level (seed {}), {} threads", L, options.samples, options.seed,
                            threads);
  return res;
}

}  // namespace sjacert
