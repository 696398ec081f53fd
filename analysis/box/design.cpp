#include "analysis/box/design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "analysis/box/rigorous_bounders.hpp"
#include "analysis/box/vertex_descent.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "model/allocation.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "model/state_order.hpp"
#include "model/validation.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {

/// Vertex bounds of the orderings up to this many arrays (2^12 vertices per test).
constexpr int kMaxBoundArrays = 12;

/// The vertex test at deviation p: every leading minor > 0 and ε > 0 at all 2^m vertices, by
/// the point evaluator of the corners method (the same factorization and pivot rule, so the
/// two cannot disagree at a vertex).  Floating point; nothing allocates per vertex.  Beyond
/// kMaxBoundArrays arrays, at the vertex a descent over them ends on (about 5m point values,
/// analysis/box/vertex_descent.hpp) instead: the search's estimate grows linearly in m, not as
/// 2^m.
bool vertex_test(PointEvaluator& ev, int m, double p, Eigen::VectorXd& x) {
  if (m > kMaxBoundArrays) {
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(m, 1.0 - p), hi = Eigen::VectorXd::Constant(m, 1.0 + p);
    auto value = [&](const double* z) {
      const PointAnalysis& r = ev.evaluate(Eigen::Map<const Eigen::VectorXd>(z, m));
      return r.dominance_passed() ? r.epsilon : -1e300;
    };
    x = descend_vertices(value, lo, hi);
    return ev.evaluate(x).dominance_passed();
  }
  const std::uint64_t count = 1ull << m;
  for (std::uint64_t v = 0; v < count; ++v) {
    for (int j = 0; j < m; ++j) x(j) = (v >> j) & 1u ? 1.0 + p : 1.0 - p;
    const PointAnalysis& r = ev.evaluate(x);
    if (!r.dominance_passed()) return false;
  }
  return true;
}

}  // namespace

std::string_view describe(DesignKind kind) {
  switch (kind) {
    case DesignKind::AsGiven: return "as given";
    case DesignKind::Ordering: return "ordering";
    case DesignKind::Allocation: return "allocation";
  }
  return "?";
}

Eigen::MatrixXd null_space_basis(const Eigen::MatrixXd& B_hat) {
  const Eigen::Index m = B_hat.cols();
  const int r = numerical_rank(B_hat);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(B_hat, Eigen::ComputeFullV);
  return svd.matrixV().rightCols(m - r);
}

double vertex_p_star(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, double max_deviation, double tolerance) {
  PointEvaluator ev(B, K);
  const int m = static_cast<int>(B.cols());
  Eigen::VectorXd x(m);
  if (!vertex_test(ev, m, 0.0, x)) return 0.0;
  if (vertex_test(ev, m, max_deviation, x)) return max_deviation;
  double lo = 0.0, hi = max_deviation;
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;  // adjacent doubles: no tolerance below their spacing
    (vertex_test(ev, m, mid, x) ? lo : hi) = mid;
  }
  return lo;
}

double vertex_p_star_bound(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const PStarOptions& po) {
  PointEvaluator ev(B, K);
  DominanceBounder rigorous(B, K);
  const int m = static_cast<int>(B.cols());
  Eigen::VectorXd x(m);
  double bound = std::numeric_limits<double>::infinity();
  // The vertex test at p; a failing vertex refuted in interval arithmetic lowers the bound.
  auto refuted = [&](double p) {
    const LduBoxEnclosure& e = rigorous.at_point(x);
    if (e.pivots == PivotStatus::NotPositive || (e.pivots == PivotStatus::Positive && e.epsilon.hi <= 0.0))
      bound = std::min(bound, p);
  };
  auto passes = [&](double p) {
    const LambdaBounds box = lambda_bounds(m, p, po.shape);
    if (m > kMaxBoundArrays) {  // the vertex a descent ends on (vertex_test)
      auto value = [&](const double* z) {
        const PointAnalysis& r = ev.evaluate(Eigen::Map<const Eigen::VectorXd>(z, m));
        return r.dominance_passed() ? r.epsilon : -1e300;
      };
      x = descend_vertices(value, box.lo, box.hi);
      if (ev.evaluate(x).dominance_passed()) return true;
      refuted(p);
      return false;
    }
    const std::uint64_t count = 1ull << m;
    for (std::uint64_t v = 0; v < count; ++v) {
      for (int j = 0; j < m; ++j) x(j) = (v >> j) & 1u ? box.hi(j) : box.lo(j);
      if (ev.evaluate(x).dominance_passed()) continue;
      refuted(p);
      return false;
    }
    return true;
  };
  if (!passes(0.0) || passes(po.max_deviation)) return bound;
  double lo = 0.0, hi = po.max_deviation;
  while (hi - lo > po.tolerance) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;
    (passes(mid) ? lo : hi) = mid;
  }
  return bound;
}

DesignResult design(const Scenario& s, const DesignOptions& options) {
  require_box_analysis_size(s);
  // The options, each named by its field (DesignOptions has a field `validate`, hence no member).
  options.p_star.validate();
  require_positive("", "z_bound", options.z_bound);
  require_positive("", "search_tolerance", options.search_tolerance);
  if (options.orderings && options.max_ordering_proofs < 1)
    fail_constraint("", "max_ordering_proofs", std::to_string(options.max_ordering_proofs), "must be at least 1");
  if (options.validate && options.validation_cases < 1)
    fail_constraint("", "validation_cases", std::to_string(options.validation_cases), "must be at least 1");
  if (options.threads < 0) fail_constraint("", "threads", std::to_string(options.threads), "must be >= 0");
  DesignResult res;
  const int n = s.n();
  const int threads = resolve_threads(options.threads);
  const Eigen::MatrixXd K0 = allocation_matrix(s);
  PStarOptions po = options.p_star;
  po.progress = nullptr;
  // Steps for progress: orderings, allocation search + verification, validation.
  int factorial = 1;
  for (int i = 2; i <= n; ++i) factorial *= i;
  const int steps = 1 + (options.orderings ? factorial : 0) + (options.allocation ? 2 : 0) + (options.validate ? 1 : 0);
  int done = 0;
  auto tick = [&] {
    ++done;
    if (options.progress) options.progress(done, steps);
  };

  // B' = P B and K' = K Pᵀ of an ordering, by moving entries: exactly the matrices the
  // certification of a scenario with that controller.state_order analyses (in_state_order).
  auto p_star_in = [&](const std::vector<int>& order, const Eigen::MatrixXd& K) {
    return p_star_dominance(permute_rows(s.B, order), permute_columns(K, order), po);
  };

  // As given: in the scenario's own state order (the identity when it sets none).
  res.best_order = analysis_order(s);
  const PStarResult nominal = p_star_in(res.best_order, K0);
  res.nominal_p_star = nominal.status == PStarStatus::FailsAtNominal ? 0.0 : nominal.p_star;
  res.best_p_star = res.nominal_p_star;
  res.best_kind = DesignKind::AsGiven;
  res.best_K = K0;
  tick();

  // --- orderings: X' = P X Pᵀ, i.e. B' = P B, K' = K Pᵀ.  Branch and bound over the n!
  // orderings: each gets a proven upper bound of its p* from the vertex test (cheap); they are
  // proven in decreasing order of that bound, one first and then kRound at a time (fixed rounds,
  // so that the work does not depend on the thread count), until no bound left exceeds the best
  // proven p*: an ordering skipped then has p* < bound ≤ best, so it can neither win nor tie,
  // and the best ordering is that of proving all n!.
  if (options.orderings) {
    std::vector<std::vector<int>> orders;
    std::vector<int> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    do orders.push_back(order);
    while (std::next_permutation(order.begin(), order.end()));
    const auto count = static_cast<std::int64_t>(orders.size());
    res.orderings.resize(orders.size());
    parallel_for(
        count,
        [&](std::int64_t k, int) {
          OrderingResult& o = res.orderings[static_cast<std::size_t>(k)];
          o.order = orders[static_cast<std::size_t>(k)];
          o.p_star_bound = vertex_p_star_bound(permute_rows(s.B, o.order), permute_columns(K0, o.order), po);
        },
        {threads, {}});
    std::vector<std::int64_t> rank(orders.size());
    std::iota(rank.begin(), rank.end(), 0);
    std::stable_sort(rank.begin(), rank.end(), [&](std::int64_t a, std::int64_t b) {
      return res.orderings[static_cast<std::size_t>(a)].p_star_bound > res.orderings[static_cast<std::size_t>(b)].p_star_bound;
    });
    constexpr std::int64_t kRound = 4;
    auto value = [](const PStarResult& p) { return p.status == PStarStatus::FailsAtNominal ? 0.0 : p.p_star; };
    double best = -1.0;
    std::int64_t next = 0;
    while (next < count) {
      if (best >= 0.0 && res.orderings[static_cast<std::size_t>(rank[static_cast<std::size_t>(next)])].p_star_bound <= best)
        break;
      if (res.orderings_proven >= options.max_ordering_proofs) {
        res.orderings_budget_exhausted = true;
        break;
      }
      // The first round is one ordering: its bound is often tight enough to settle all others.
      const std::int64_t round = std::min({next == 0 ? std::int64_t{1} : kRound, count - next,
                                           static_cast<std::int64_t>(options.max_ordering_proofs - res.orderings_proven)});
      parallel_for(
          round,
          [&](std::int64_t i, int) {
            OrderingResult& o = res.orderings[static_cast<std::size_t>(rank[static_cast<std::size_t>(next + i)])];
            o.p_star = p_star_in(o.order, K0);
            o.proven = true;
          },
          {threads, {}});
      for (std::int64_t i = 0; i < round; ++i) {
        best = std::max(best, value(res.orderings[static_cast<std::size_t>(rank[static_cast<std::size_t>(next + i)])].p_star));
        tick();
      }
      res.orderings_proven += static_cast<int>(round);
      next += round;
    }
    for (std::int64_t k = next; k < count; ++k) tick();
    best = -1.0;
    for (std::size_t k = 0; k < res.orderings.size(); ++k) {
      const OrderingResult& o = res.orderings[k];
      if (!o.proven) continue;
      if (value(o.p_star) > best) {  // first best in lexicographic order wins ties
        best = value(o.p_star);
        res.best_ordering = static_cast<int>(k);
      }
    }
    const int skipped = static_cast<int>(count) - res.orderings_proven;
    res.orderings_budget = options.max_ordering_proofs;
    const std::string bounds =
        s.m() <= kMaxBoundArrays
            ? fmt::format("a vertex bound for each ({} vertices)", std::uint64_t{1} << s.m())
            : fmt::format("a vertex bound for each (at the vertex a descent finds, {} arrays being 2^{} vertices per "
                          "test)",
                          s.m(), s.m());
    res.orderings_message =
        res.orderings_budget_exhausted
            ? fmt::format("{} orderings: {}; {} proven, then the budget of {} proofs ran out with orderings whose "
                          "bound exceeds the best proven p* unproven: the best ordering is the best proven one, not "
                          "necessarily the best of all",
                          count, bounds, res.orderings_proven, options.max_ordering_proofs)
            : fmt::format("{} orderings: {}; {} proven in decreasing order of the bound; the other {} have p* < bound "
                          "<= the best proven p*, so the best ordering is the best of all",
                          count, bounds, res.orderings_proven, skipped);
    if (best > res.best_p_star) {
      res.best_p_star = best;
      res.best_kind = DesignKind::Ordering;
      res.best_order = res.orderings[static_cast<std::size_t>(res.best_ordering)].order;
    }
  }

  // --- allocation: K' = B̂'⁺ + N Z in the best ordering so far.
  if (options.allocation) {
    AllocationResult a;
    a.order = res.best_order;
    const Eigen::MatrixXd Bp = permute_rows(s.B, a.order), Bhp = permute_rows(s.B_hat, a.order);
    const Eigen::MatrixXd Kp0 = permute_columns(K0, a.order);
    const Eigen::MatrixXd N = null_space_basis(Bhp);
    const Eigen::Index dz = N.cols() * n;
    a.nominal_p_star = p_star_dominance(Bp, Kp0, po).p_star;
    if (dz == 0) {
      a.K = K0;
      a.Z = Eigen::MatrixXd::Zero(0, n);
      a.p_star = p_star_dominance(Bp, Kp0, po);
      a.p_star_estimate = vertex_p_star(Bp, Kp0, po.max_deviation, options.search_tolerance);
      tick();
    } else {
      const double scale = options.z_bound * std::max(1e-300, K0.cwiseAbs().maxCoeff());
      auto K_of = [&](const Eigen::Ref<const Eigen::VectorXd>& z) {
        const Eigen::Map<const Eigen::MatrixXd> Z(z.data(), N.cols(), n);
        return Eigen::MatrixXd(Kp0 + N * Z);
      };
      Objective f = [&](const Eigen::Ref<const Eigen::VectorXd>& z) {
        return -vertex_p_star(Bp, K_of(z), po.max_deviation, options.search_tolerance);
      };
      GlobalMinimizeOptions go = options.optimizer;
      go.seed = options.seed;
      go.extra_starts.push_back(Eigen::VectorXd::Zero(dz));  // the pseudoinverse
      a.search = global_minimize(f, Eigen::VectorXd::Constant(dz, -scale), Eigen::VectorXd::Constant(dz, scale), go);
      tick();
      const Eigen::MatrixXd Kp = K_of(a.search.x);
      a.Z = Eigen::Map<const Eigen::MatrixXd>(a.search.x.data(), N.cols(), n);
      a.p_star_estimate = -a.search.f;
      a.p_star = p_star_dominance(Bp, Kp, po);
      a.K = permute_columns(Kp, inverse_order(a.order));  // back to the original state order: K = K' P
    }
    tick();
    const double v = a.p_star.status == PStarStatus::FailsAtNominal ? 0.0 : a.p_star.p_star;
    if (v > res.best_p_star) {
      res.best_p_star = v;
      res.best_kind = DesignKind::Allocation;
      res.best_K = a.K;
    }
    res.allocation = a;
  }

  // --- validation of the best design by simulation at its p*.
  if (options.validate && res.best_p_star > 0.0) {
    Scenario sim = s;  // the ordering does not change the controller: simulate in the original order
    sim.controller.allocation = res.best_K;
    sim.controller.state_order = res.best_order;
    MonteCarloOptions mo = monte_carlo_options(options.run);
    mo.settings.cases = options.validation_cases;
    mo.settings.seed = options.seed;
    mo.threads = options.threads;
    const double d = std::min(res.best_p_star, 0.999);
    const RelativeBounds bounds = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), d));
    mo.box = DeviationBox{bounds, bounds};
    const MonteCarloResult mc = run_monte_carlo(sim, mo);
    DesignValidation v;
    v.deviation = d;
    v.cases = mc.total;
    v.converged = mc.converged;
    v.diverged = mc.diverged;
    v.seed = mc.seed;
    if (mc.worst_index >= 0) v.worst_tail_error = mc.cases[static_cast<std::size_t>(mc.worst_index)].simulation.summary.tail_max_error;
    v.message = fmt::format("{}/{} simulations converged at deviation {:.4f} (seed {})", v.converged, v.cases, d, v.seed);
    res.validation = v;
    tick();
  }
  if (res.best_p_star <= 0.0) {
    res.status = DesignStatus::NotCertifiable;
    res.message = "no design is certified even at the nominal point";
  } else if (res.best_p_star > res.nominal_p_star) {
    res.status = DesignStatus::Improved;
    res.message = fmt::format("best p* = {:.5f} ({}) vs {:.5f} as given", res.best_p_star, describe(res.best_kind),
                              res.nominal_p_star);
  } else {
    res.status = DesignStatus::NoImprovement;
    res.message = fmt::format("no design beats the scenario as given (p* = {:.5f})", res.nominal_p_star);
  }
  return res;
}

Configuration design_configuration(const Configuration& configuration, const DesignResult& r) {
  Configuration c = configuration;
  Scenario& s = c.scenario;
  s.controller.state_order = r.best_order;
  s.controller.allocation = r.best_K;
  c.comments["controller.allocation"] =
      fmt::format("# Found by `sjacert design`: the best design ({}), verified p* = {} (minors and dominance (21)).\n"
                  "# Its allocation K, in the original state order, at full precision:\n",
                  describe(r.best_kind), r.best_p_star);
  c.comments["controller.state_order"] =
      "# and the state order in which it is certified (analysis state i is state state_order[i]; the controller\n"
      "# is the same in every order, the S*T factorization (20) and the margins (21) are not):\n";
  validate_scenario(s);
  return c;
}

}  // namespace sjacert
