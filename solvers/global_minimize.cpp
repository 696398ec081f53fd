#include "solvers/global_minimize.hpp"

#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include <nlopt.hpp>

namespace sjacert {

namespace {

struct Context {
  const Objective* f = nullptr;
  const Eigen::VectorXd* full_lo = nullptr;
  std::vector<int> free_index;  // reduced coordinate -> full coordinate
  Eigen::VectorXd full;         // workspace: the full point
  Eigen::VectorXd best_x;
  double best_f = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  std::exception_ptr error;
  nlopt_opt active = nullptr;
};

double trampoline(unsigned dim, const double* x, double* grad, void* data) {
  auto* c = static_cast<Context*>(data);
  (void)grad;  // derivative-free algorithms only
  try {
    for (unsigned i = 0; i < dim; ++i) c->full(c->free_index[i]) = x[i];
    const double v = (*c->f)(c->full);
    ++c->evaluations;
    // NaN would derail the algorithms; treat it as +∞ (never the minimum).
    const double value = std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
    if (value < c->best_f) {
      c->best_f = value;
      c->best_x = c->full;
    }
    return value;
  } catch (...) {
    c->error = std::current_exception();
    nlopt_force_stop(c->active);
    return std::numeric_limits<double>::infinity();
  }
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
    case LocalAlgorithm::None: break;
  }
  return NLOPT_LN_NELDERMEAD;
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

}  // namespace

GlobalMinimizeResult global_minimize(const Objective& f, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                                     const GlobalMinimizeOptions& options) {
  const Eigen::Index d = lo.size();
  if (d < 1 || hi.size() != d) throw std::invalid_argument("global_minimize: lo and hi must have the same positive size");
  for (Eigen::Index j = 0; j < d; ++j)
    if (!(std::isfinite(lo(j)) && std::isfinite(hi(j)) && lo(j) <= hi(j)))
      throw std::invalid_argument("global_minimize: bad box side " + std::to_string(j));
  if (options.global_max_evaluations < 1 || options.local_max_evaluations < 0)
    throw std::invalid_argument("global_minimize: evaluation budgets must be positive");

  Context c;
  c.f = &f;
  c.full = lo;
  for (Eigen::Index j = 0; j < d; ++j)
    if (hi(j) > lo(j)) c.free_index.push_back(static_cast<int>(j));
  GlobalMinimizeResult result;

  if (c.free_index.empty()) {  // a point: nothing to search
    result.x = lo;
    result.f = f(lo);
    result.evaluations = 1;
    result.status = GlobalMinimizeStatus::Converged;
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
  nlopt_srand(static_cast<unsigned long>(options.seed));

  // --- global phase
  nlopt_algorithm galg = NLOPT_GN_DIRECT_L;
  if (options.global == GlobalAlgorithm::MlslLds) galg = NLOPT_G_MLSL_LDS;
  if (options.global == GlobalAlgorithm::Crs2) galg = NLOPT_GN_CRS2_LM;
  nlopt_opt g = nlopt_create(galg, rd);
  nlopt_opt sub = nullptr;
  nlopt_result gr = NLOPT_FAILURE;
  try {
    nlopt_set_lower_bounds(g, rlo.data());
    nlopt_set_upper_bounds(g, rhi.data());
    nlopt_set_maxeval(g, options.global_max_evaluations);
    if (options.global_xtol_rel > 0.0) nlopt_set_xtol_rel(g, options.global_xtol_rel);
    if (galg == NLOPT_G_MLSL_LDS) {
      sub = nlopt_create(local_code(options.local), rd);
      nlopt_set_xtol_rel(sub, 1e-6);  // inner searches: coarse, the polish refines
      nlopt_set_maxeval(sub, std::max(50, options.local_max_evaluations / 10));
      nlopt_set_local_optimizer(g, sub);
    }
    gr = run(c, g, x);
  } catch (...) {
    nlopt_destroy(g);
    if (sub) nlopt_destroy(sub);
    throw;
  }
  nlopt_destroy(g);
  if (sub) nlopt_destroy(sub);
  result.global_result = result_name(gr);

  // --- local polish from the best point and from each extra start
  nlopt_result lr = NLOPT_SUCCESS;
  if (options.local != LocalAlgorithm::None && options.local_max_evaluations > 0) {
    std::vector<std::vector<double>> starts;
    if (c.best_x.size() == d) {
      std::vector<double> s(rd);
      for (unsigned i = 0; i < rd; ++i) s[i] = c.best_x(c.free_index[i]);
      starts.push_back(s);
    }
    for (const Eigen::VectorXd& e : options.extra_starts) {
      if (e.size() != d) throw std::invalid_argument("global_minimize: extra start of the wrong size");
      std::vector<double> s(rd);
      for (unsigned i = 0; i < rd; ++i) s[i] = std::clamp(e(c.free_index[i]), rlo[i], rhi[i]);
      starts.push_back(s);
    }
    for (std::vector<double>& s : starts) {
      nlopt_opt l = nlopt_create(local_code(options.local), rd);
      try {
        nlopt_set_lower_bounds(l, rlo.data());
        nlopt_set_upper_bounds(l, rhi.data());
        nlopt_set_maxeval(l, options.local_max_evaluations);
        nlopt_set_xtol_rel(l, options.local_xtol_rel);
        nlopt_set_ftol_abs(l, options.local_ftol_abs);
        lr = run(c, l, s);
      } catch (...) {
        nlopt_destroy(l);
        throw;
      }
      nlopt_destroy(l);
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
    result.f = std::numeric_limits<double>::infinity();
    return result;
  }
  result.x = c.best_x;
  result.f = c.best_f;
  auto failed = [](nlopt_result r) { return r < 0 && r != NLOPT_ROUNDOFF_LIMITED && r != NLOPT_FORCED_STOP; };
  if (failed(gr) || failed(lr)) {
    result.status = GlobalMinimizeStatus::Failed;
  } else if (gr == NLOPT_ROUNDOFF_LIMITED || lr == NLOPT_ROUNDOFF_LIMITED) {
    result.status = GlobalMinimizeStatus::RoundoffLimited;
  } else if (lr == NLOPT_MAXEVAL_REACHED || (options.local == LocalAlgorithm::None && gr == NLOPT_MAXEVAL_REACHED)) {
    result.status = GlobalMinimizeStatus::BudgetExhausted;
  } else {
    result.status = GlobalMinimizeStatus::Converged;
  }
  result.message = "global " + result.global_result + ", polish " + result.local_result + ", " +
                   std::to_string(result.evaluations) + " evaluations";
  return result;
}

}  // namespace sjacert
