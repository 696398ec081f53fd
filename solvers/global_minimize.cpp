#include "solvers/global_minimize.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include <fmt/format.h>
#include <nlopt.hpp>

#include "solvers/option_check.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Share of the polish budget that one augmented-Lagrangian subproblem may use.  AUGLAG hands
/// its subproblem the whole remaining budget, and a local subsidiary stopped only by its
/// tolerances could spend it all with the first penalty parameter; a quarter allows at least
/// about four multiplier updates.  A global subsidiary gets the whole phase instead: on a
/// fraction of the budget it solves no subproblem (CRS2 would not fill its population; DIRECT
/// restarted would revisit its first points), so the global phase is one penalized search whose
/// feasible points compete for the best point, and the polish enforces the constraints.
constexpr double kAuglagLocalSubproblemShare = 0.25;

struct Entry {
  double f = 0.0;
  Eigen::VectorXd c;
};

struct Context {
  const Objective* f = nullptr;             // unconstrained objective, or
  const ConstrainedObjective* g = nullptr;  // objective with constraints
  int constraints = 0;
  double tolerance = 0.0;
  bool memoize = false;
  const std::function<void(const MinimizeProgress&)>* progress = nullptr;
  int budget = 0;
  MinimizePhase phase = MinimizePhase::Initial;
  /// A hard cap on the evaluations of the running phase (0: none): the phase is stopped when
  /// `evaluations` reaches `cap_at`, and `capped` records that the cap stopped it.
  int cap_at = 0;
  bool capped = false;

  std::vector<int> free_index;  // reduced coordinate -> full coordinate
  Eigen::VectorXd full;         // workspace: the full point
  Eigen::VectorXd best_x;
  double best_f = kInf;
  Eigen::VectorXd best_c;
  double best_violation = kInf;
  int evaluations = 0;
  std::exception_ptr error;
  nlopt_opt active = nullptr;

  // Constrained runs only: NLopt asks for f and c at the same x in separate callbacks.
  std::vector<double> last_x;
  Entry last;
  std::map<std::vector<double>, Entry> memory;

  /// max(0, max_j c_j); +∞ when some c_j is NaN.
  static double violation(const Eigen::VectorXd& c) {
    double v = 0.0;
    for (Eigen::Index j = 0; j < c.size(); ++j) v = std::isnan(c(j)) ? kInf : std::max(v, c(j));
    return v;
  }
  bool feasible(double v) const { return v <= std::max(0.0, tolerance); }

  /// The value at reduced point x: from the cache of a constrained run, or by calling the
  /// objective (counted; the best point updated).
  const Entry& evaluate(const double* x, unsigned dim) {
    const bool cached = constraints > 0 || memoize;
    std::vector<double> key;
    if (cached) {
      key.assign(x, x + dim);
      if (!last_x.empty() && key == last_x) return last;
      if (memoize) {
        const auto it = memory.find(key);
        if (it != memory.end()) {
          last_x = key;
          last = it->second;
          return last;
        }
      }
    }
    for (unsigned i = 0; i < dim; ++i) full(free_index[i]) = x[i];
    Entry e;
    if (f) {
      e.f = (*f)(full);
    } else {
      ConstrainedValue v = (*g)(full);
      if (v.c.size() != constraints)
        throw std::invalid_argument("constrained_minimize: the objective returned " + std::to_string(v.c.size()) +
                                    " constraint values, expected " + std::to_string(constraints));
      e.f = v.f;
      e.c = std::move(v.c);
    }
    ++evaluations;
    if (cap_at > 0 && evaluations >= cap_at) {
      capped = true;
      nlopt_force_stop(active);
    }
    // NaN would derail the algorithms; treat it as +∞ (never the minimum).
    if (std::isnan(e.f)) e.f = kInf;
    for (Eigen::Index j = 0; j < e.c.size(); ++j)
      if (std::isnan(e.c(j))) e.c(j) = kInf;
    if (constraints == 0) {
      if (e.f < best_f) {
        best_f = e.f;
        best_x = full;
      }
    } else {
      const double v = violation(e.c);
      const bool better = feasible(v) ? (!feasible(best_violation) || e.f < best_f)
                                      : (!feasible(best_violation) &&
                                         (v < best_violation || (v == best_violation && e.f < best_f)));
      if (better) {
        best_f = e.f;
        best_x = full;
        best_c = e.c;
        best_violation = v;
      }
    }
    if (progress && *progress) {
      MinimizeProgress p;
      p.phase = phase;
      p.evaluations = evaluations;
      p.budget = budget;
      p.best_f = best_f;
      p.best_violation = constraints == 0 ? 0.0 : best_violation;
      (*progress)(p);
    }
    if (!cached) {
      last = std::move(e);
      return last;
    }
    last_x = key;
    last = e;
    if (memoize) memory.emplace(std::move(key), std::move(e));
    return last;
  }
};

double trampoline(unsigned dim, const double* x, double* grad, void* data) {
  auto* c = static_cast<Context*>(data);
  (void)grad;  // derivative-free algorithms only
  if (c->error || c->capped) {  // stopped: do not call the objective again
    nlopt_force_stop(c->active);
    return kInf;
  }
  try {
    return c->evaluate(x, dim).f;
  } catch (...) {
    c->error = std::current_exception();
    nlopt_force_stop(c->active);
    return kInf;
  }
}

void constraint_trampoline(unsigned m, double* result, unsigned dim, const double* x, double* grad, void* data) {
  auto* c = static_cast<Context*>(data);
  (void)grad;
  if (!c->error && !c->capped) {
    try {
      const Entry& e = c->evaluate(x, dim);
      for (unsigned j = 0; j < m; ++j) result[j] = e.c(j);
      return;
    } catch (...) {
      c->error = std::current_exception();
    }
  }
  nlopt_force_stop(c->active);
  for (unsigned j = 0; j < m; ++j) result[j] = kInf;
}

const char* result_name(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval_reached";
    case NLOPT_FTOL_REACHED: return "ftol_reached";
    case NLOPT_XTOL_REACHED: return "xtol_reached";
    case NLOPT_MAXEVAL_REACHED: return "maxeval_reached";
    case NLOPT_MAXTIME_REACHED: return "maxtime_reached";
    case NLOPT_FAILURE: return "failure";
    case NLOPT_INVALID_ARGS: return "invalid_args";
    case NLOPT_OUT_OF_MEMORY: return "out_of_memory";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff_limited";
    case NLOPT_FORCED_STOP: return "forced_stop";
    default: return "unknown";
  }
}

nlopt_algorithm local_code(LocalAlgorithm a) {
  switch (a) {
    case LocalAlgorithm::Bobyqa: return NLOPT_LN_BOBYQA;
    case LocalAlgorithm::NelderMead: return NLOPT_LN_NELDERMEAD;
    case LocalAlgorithm::Sbplx: return NLOPT_LN_SBPLX;
    case LocalAlgorithm::Cobyla: return NLOPT_LN_COBYLA;
    case LocalAlgorithm::None: break;
  }
  return NLOPT_LN_NELDERMEAD;
}

nlopt_algorithm global_code(GlobalAlgorithm a) {
  switch (a) {
    case GlobalAlgorithm::MlslLds: return NLOPT_G_MLSL_LDS;
    case GlobalAlgorithm::Crs2: return NLOPT_GN_CRS2_LM;
    case GlobalAlgorithm::Isres: return NLOPT_GN_ISRES;
    case GlobalAlgorithm::DirectL:
    case GlobalAlgorithm::None: break;
  }
  return NLOPT_GN_DIRECT_L;
}

const char* algorithm_label(nlopt_algorithm a) {
  switch (a) {
    case NLOPT_GN_DIRECT_L: return "DIRECT-L";
    case NLOPT_G_MLSL_LDS: return "MLSL-LDS";
    case NLOPT_GN_CRS2_LM: return "CRS2";
    case NLOPT_GN_ISRES: return "ISRES";
    case NLOPT_LN_BOBYQA: return "BOBYQA";
    case NLOPT_LN_NELDERMEAD: return "Nelder-Mead";
    case NLOPT_LN_SBPLX: return "Sbplx";
    case NLOPT_LN_COBYLA: return "COBYLA";
    default: return "?";
  }
}

bool takes_constraints(nlopt_algorithm a) { return a == NLOPT_GN_ISRES || a == NLOPT_LN_COBYLA; }

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using Opt = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

Opt create(nlopt_algorithm a, unsigned dim) {
  Opt o(nlopt_create(a, dim));
  if (!o) throw std::bad_alloc();
  return o;
}

/// Runs one NLopt problem from x (reduced coordinates); returns the result code.
nlopt_result run(Context& c, nlopt_opt opt, std::vector<double>& x) {
  c.active = opt;
  double fx = 0.0;
  nlopt_set_min_objective(opt, trampoline, &c);
  const nlopt_result r = nlopt_optimize(opt, x.data(), &fx);
  if (c.error) std::rethrow_exception(c.error);
  return r;
}

/// One phase with the constraints, if any: `inner` (already configured with bounds and
/// stopping criteria for `budget` evaluations) gets them natively, or runs inside AUGLAG.
/// Returns the result code and says how the constraints were handled.
nlopt_result run_phase(Context& c, Opt inner, nlopt_algorithm code, unsigned dim, const std::vector<double>& lo,
                       const std::vector<double>& hi, int budget, double subproblem_share, double xtol_rel,
                       double xtol_abs, std::vector<double>& x, std::string& handling) {
  if (c.constraints == 0) {
    handling = "none";
    return run(c, inner.get(), x);
  }
  const std::vector<double> tol(static_cast<std::size_t>(c.constraints), std::max(0.0, c.tolerance));
  if (takes_constraints(code)) {
    handling = std::string("native (") + algorithm_label(code) + ")";
    nlopt_add_inequality_mconstraint(inner.get(), static_cast<unsigned>(c.constraints), constraint_trampoline, &c,
                                     tol.data());
    return run(c, inner.get(), x);
  }
  handling = std::string("augmented Lagrangian around ") + algorithm_label(code);
  nlopt_set_maxeval(inner.get(), std::max(1, static_cast<int>(subproblem_share * budget)));
  Opt outer = create(NLOPT_AUGLAG, dim);
  nlopt_set_lower_bounds(outer.get(), lo.data());
  nlopt_set_upper_bounds(outer.get(), hi.data());
  nlopt_set_maxeval(outer.get(), budget);
  if (xtol_rel > 0.0) nlopt_set_xtol_rel(outer.get(), xtol_rel);
  if (xtol_abs > 0.0) nlopt_set_xtol_abs1(outer.get(), xtol_abs);
  nlopt_set_local_optimizer(outer.get(), inner.get());  // NLopt keeps a copy
  nlopt_add_inequality_mconstraint(outer.get(), static_cast<unsigned>(c.constraints), constraint_trampoline, &c,
                                   tol.data());
  return run(c, outer.get(), x);
}

}  // namespace

void GlobalMinimizeOptions::validate() const {
  using option_check::require;
  constexpr std::string_view o = "GlobalMinimizeOptions";
  require(global_max_evaluations >= 1, o, "global_max_evaluations", global_max_evaluations, "must be at least 1");
  require(local_max_evaluations >= 0, o, "local_max_evaluations", local_max_evaluations, "must be at least 0");
  require(global_population >= 0, o, "global_population", global_population, "must be at least 0 (0: NLopt's)");
  for (const auto& [field, value] : {std::pair<std::string_view, double>{"global_xtol_rel", global_xtol_rel},
                                     {"local_xtol_rel", local_xtol_rel},
                                     {"local_ftol_abs", local_ftol_abs},
                                     {"local_ftol_rel", local_ftol_rel},
                                     {"local_xtol_abs", local_xtol_abs},
                                     {"local_initial_step", local_initial_step},
                                     {"constraint_tolerance", constraint_tolerance}})
    require(value >= 0.0 && std::isfinite(value), o, field, value, "must be finite and >= 0");
}

namespace {

GlobalMinimizeResult minimize(Context& c, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                              const GlobalMinimizeOptions& options) {
  const Eigen::Index d = lo.size();
  if (d < 1 || hi.size() != d) throw std::invalid_argument("global_minimize: lo and hi must have the same positive size");
  for (Eigen::Index j = 0; j < d; ++j)
    if (!(std::isfinite(lo(j)) && std::isfinite(hi(j)) && lo(j) <= hi(j)))
      throw std::invalid_argument("global_minimize: bad box side " + std::to_string(j));
  options.validate();
  if (options.global_start && options.global_start->size() != d)
    throw std::invalid_argument("global_minimize: global start of the wrong size");
  for (const Eigen::VectorXd& p : options.initial_points)
    if (p.size() != d) throw std::invalid_argument("global_minimize: initial point of the wrong size");

  c.full = lo;
  c.tolerance = options.constraint_tolerance;
  c.memoize = options.reuse_evaluations;
  c.progress = &options.progress;
  for (Eigen::Index j = 0; j < d; ++j)
    if (hi(j) > lo(j)) c.free_index.push_back(static_cast<int>(j));
  GlobalMinimizeResult result;
  const bool constrained = c.constraints > 0;
  const bool polish = options.local != LocalAlgorithm::None && options.local_max_evaluations > 0;
  const bool global = options.global != GlobalAlgorithm::None;
  const int starts = (polish ? 1 : 0) + (polish ? static_cast<int>(options.extra_starts.size()) : 0);
  c.budget = static_cast<int>(options.initial_points.size()) + (global ? options.global_max_evaluations : 0) +
             starts * options.local_max_evaluations;

  auto finish_constrained = [&] {
    if (!constrained) return;
    result.c = c.best_c;
    result.max_violation = c.best_violation;
  };

  if (c.free_index.empty()) {  // a point: nothing to search
    result.x = lo;
    if (c.f) {
      result.f = (*c.f)(lo);
    } else {
      // Through the counting path, so that the violation is computed the same way.
      const Entry& e = c.evaluate(nullptr, 0);
      result.f = e.f;
    }
    result.evaluations = 1;
    finish_constrained();
    result.status = constrained && !c.feasible(c.best_violation) ? GlobalMinimizeStatus::Infeasible
                                                                  : GlobalMinimizeStatus::Converged;
    result.message = "the box is a single point";
    return result;
  }
  const auto rd = static_cast<unsigned>(c.free_index.size());
  std::vector<double> rlo(rd), rhi(rd), x(rd);
  for (unsigned i = 0; i < rd; ++i) {
    rlo[i] = lo(c.free_index[i]);
    rhi[i] = hi(c.free_index[i]);
    x[i] = 0.5 * (rlo[i] + rhi[i]);
  }
  auto reduce = [&](const Eigen::VectorXd& p) {
    std::vector<double> s(rd);
    for (unsigned i = 0; i < rd; ++i) s[i] = std::clamp(p(c.free_index[i]), rlo[i], rhi[i]);
    return s;
  };
  nlopt_srand(static_cast<unsigned long>(options.seed));

  // --- initial points
  c.phase = MinimizePhase::Initial;
  for (const Eigen::VectorXd& p : options.initial_points) {
    const std::vector<double> s = reduce(p);
    trampoline(rd, s.data(), nullptr, &c);
    if (c.error) std::rethrow_exception(c.error);
  }

  // --- global phase
  nlopt_result gr = NLOPT_SUCCESS;
  if (global) {
    c.phase = MinimizePhase::Global;
    if (options.global_start) x = reduce(*options.global_start);
    const nlopt_algorithm galg = global_code(options.global);
    Opt g = create(galg, rd);
    nlopt_set_lower_bounds(g.get(), rlo.data());
    nlopt_set_upper_bounds(g.get(), rhi.data());
    nlopt_set_maxeval(g.get(), options.global_max_evaluations);
    if (options.global_xtol_rel > 0.0) nlopt_set_xtol_rel(g.get(), options.global_xtol_rel);
    if (options.global_population > 0) nlopt_set_population(g.get(), static_cast<unsigned>(options.global_population));
    if (galg == NLOPT_G_MLSL_LDS) {
      Opt sub = create(local_code(options.local), rd);
      nlopt_set_xtol_rel(sub.get(), 1e-6);  // inner searches: coarse, the polish refines
      nlopt_set_maxeval(sub.get(), std::max(50, options.local_max_evaluations / 10));
      nlopt_set_local_optimizer(g.get(), sub.get());  // NLopt keeps a copy
    }
    if (galg == NLOPT_GN_CRS2_LM && options.cap_crs2_evaluations) c.cap_at = c.evaluations + options.global_max_evaluations;
    gr = run_phase(c, std::move(g), galg, rd, rlo, rhi, options.global_max_evaluations, 1.0, options.global_xtol_rel, 0.0, x,
                   result.global_constraint_handling);
    if (c.capped && gr == NLOPT_FORCED_STOP) gr = NLOPT_MAXEVAL_REACHED;
    c.cap_at = 0;
    c.capped = false;
    result.global_result = result_name(gr);
  } else {
    result.global_result = "none";
  }

  // --- local polish from the best point and from each extra start
  nlopt_result lr = NLOPT_SUCCESS;
  if (polish) {
    c.phase = MinimizePhase::Local;
    std::vector<std::vector<double>> from;
    if (c.best_x.size() == d) {  // not clamped: NLopt may step a rounding error outside the box
      std::vector<double> s(rd);
      for (unsigned i = 0; i < rd; ++i) s[i] = c.best_x(c.free_index[i]);
      from.push_back(s);
    }
    for (const Eigen::VectorXd& e : options.extra_starts) {
      if (e.size() != d) throw std::invalid_argument("global_minimize: extra start of the wrong size");
      from.push_back(reduce(e));
    }
    const nlopt_algorithm lalg = local_code(options.local);
    for (std::vector<double>& s : from) {
      Opt l = create(lalg, rd);
      nlopt_set_lower_bounds(l.get(), rlo.data());
      nlopt_set_upper_bounds(l.get(), rhi.data());
      nlopt_set_maxeval(l.get(), options.local_max_evaluations);
      nlopt_set_xtol_rel(l.get(), options.local_xtol_rel);
      nlopt_set_ftol_abs(l.get(), options.local_ftol_abs);
      if (options.local_ftol_rel > 0.0) nlopt_set_ftol_rel(l.get(), options.local_ftol_rel);
      if (options.local_xtol_abs > 0.0) nlopt_set_xtol_abs1(l.get(), options.local_xtol_abs);
      if (options.local_initial_step > 0.0) {
        std::vector<double> dx(rd);
        for (unsigned i = 0; i < rd; ++i) dx[i] = options.local_initial_step * (rhi[i] - rlo[i]);
        nlopt_set_initial_step(l.get(), dx.data());
      }
      lr = run_phase(c, std::move(l), lalg, rd, rlo, rhi, options.local_max_evaluations, kAuglagLocalSubproblemShare,
                     options.local_xtol_rel, options.local_xtol_abs, s,
                     result.local_constraint_handling);
    }
    result.local_result = result_name(lr);
  } else {
    result.local_result = "none";
  }

  result.evaluations = c.evaluations;
  if (c.best_x.size() != d) {
    result.status = GlobalMinimizeStatus::Failed;
    result.message = std::string("NLopt made no evaluation (") + result.global_result + ")";
    result.x = 0.5 * (lo + hi);
    result.f = kInf;
    return result;
  }
  result.x = c.best_x;
  result.f = c.best_f;
  finish_constrained();
  auto failed = [](nlopt_result r) { return r < 0 && r != NLOPT_ROUNDOFF_LIMITED && r != NLOPT_FORCED_STOP; };
  if (failed(gr) || failed(lr)) {
    result.status = GlobalMinimizeStatus::Failed;
  } else if (constrained && !c.feasible(c.best_violation)) {
    result.status = GlobalMinimizeStatus::Infeasible;
  } else if (gr == NLOPT_ROUNDOFF_LIMITED || lr == NLOPT_ROUNDOFF_LIMITED) {
    result.status = GlobalMinimizeStatus::RoundoffLimited;
  } else if (lr == NLOPT_MAXEVAL_REACHED || (!polish && gr == NLOPT_MAXEVAL_REACHED)) {
    result.status = GlobalMinimizeStatus::BudgetExhausted;
  } else {
    result.status = GlobalMinimizeStatus::Converged;
  }
  result.message = "global " + result.global_result + ", polish " + result.local_result + ", " +
                   std::to_string(result.evaluations) + " evaluations";
  if (constrained)
    result.message += result.status == GlobalMinimizeStatus::Infeasible
                          ? fmt::format(", no feasible point found (least max violation {:.4g})", c.best_violation)
                          : ", feasible";
  return result;
}

}  // namespace

int default_population(GlobalAlgorithm global, int dimension) {
  switch (global) {
    case GlobalAlgorithm::Crs2: return 10 * (dimension + 1);
    case GlobalAlgorithm::Isres: return 20 * (dimension + 1);
    case GlobalAlgorithm::DirectL:
    case GlobalAlgorithm::MlslLds:
    case GlobalAlgorithm::None: break;
  }
  return 0;
}

SearchBudget search_budget(GlobalAlgorithm global, LocalAlgorithm local, int dimension, int budget,
                           double global_share, int start_evaluations) {
  SearchBudget b;
  const int after_start = budget - start_evaluations;
  b.global_max_evaluations =
      local == LocalAlgorithm::None    ? after_start
      : global == GlobalAlgorithm::None ? 1
                                        : std::max(1, static_cast<int>(std::lround(global_share * budget)) - start_evaluations);
  b.local_max_evaluations = local == LocalAlgorithm::None    ? 0
                            : global == GlobalAlgorithm::None ? after_start
                                                              : std::max(1, after_start - b.global_max_evaluations);
  const int population = default_population(global, dimension);
  if (population > 0 && population > b.global_max_evaluations / 2)
    b.global_population = std::max(dimension + 2, b.global_max_evaluations / 2);
  return b;
}

GlobalMinimizeResult global_minimize(const Objective& f, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                                     const GlobalMinimizeOptions& options) {
  Context c;
  c.f = &f;
  return minimize(c, lo, hi, options);
}

GlobalMinimizeResult constrained_minimize(const ConstrainedObjective& f, int constraints, const Eigen::VectorXd& lo,
                                          const Eigen::VectorXd& hi, const GlobalMinimizeOptions& options) {
  if (constraints < 0) throw std::invalid_argument("constrained_minimize: negative number of constraints");
  Context c;
  c.g = &f;
  c.constraints = constraints;
  return minimize(c, lo, hi, options);
}

}  // namespace sjacert
