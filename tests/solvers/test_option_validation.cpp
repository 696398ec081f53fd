// The solvers' options validate themselves: the defaults pass, the ends of each range pass, and
// a field out of its range is refused by std::invalid_argument naming the structure and the
// field, both by validate() and by the solver given those options.
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

#include "solvers/branch_and_bound.hpp"
#include "solvers/global_minimize.hpp"
#include "solvers/matrix_exponential.hpp"
#include "solvers/ode.hpp"
#include "solvers/parallel_for.hpp"
#include "solvers/st_decomposition.hpp"

using namespace sjacert;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The message of `call`, which must throw std::invalid_argument.
std::string refusal(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

/// `field` of `Options` refused when `spoil` is applied to the defaults, named "<name>.<field> = ".
template <class Options>
void refused(const std::string& name, const std::string& field, const std::function<void(Options&)>& spoil) {
  Options o;
  spoil(o);
  INFO(name << "." << field);
  CHECK(refusal([&] { o.validate(); }).rfind(name + "." + field + " = ", 0) == 0);
}

}  // namespace

TEST_CASE("the solvers' default options pass their own validation", "[solvers][options]") {
  CHECK_NOTHROW(AdaptiveStepOptions{}.validate());
  CHECK_NOTHROW(BranchAndBoundOptions{}.validate());
  CHECK_NOTHROW(GlobalMinimizeOptions{}.validate());
  CHECK_NOTHROW(MatrixExponentialOptions{}.validate());
  CHECK_NOTHROW(ParallelForOptions{}.validate());
  CHECK_NOTHROW(StDecompositionOptions{}.validate());
}

TEST_CASE("a solver option out of its range is refused naming it; the ends of each range pass", "[solvers][options]") {
  using A = AdaptiveStepOptions;
  for (double bad : {-1e-12, kNaN, kInf}) {
    refused<A>("AdaptiveStepOptions", "abs_tol", [bad](A& o) { o.abs_tol = bad; });
    refused<A>("AdaptiveStepOptions", "rel_tol", [bad](A& o) { o.rel_tol = bad; });
  }
  refused<A>("AdaptiveStepOptions", "rel_tol", [](A& o) { o.abs_tol = o.rel_tol = 0.0; });
  for (double bad : {0.0, -1.0, kNaN, kInf}) refused<A>("AdaptiveStepOptions", "min_step", [bad](A& o) { o.min_step = bad; });
  for (double bad : {0.0, 1.0 + 1e-15, kNaN}) {
    refused<A>("AdaptiveStepOptions", "safety", [bad](A& o) { o.safety = bad; });
    refused<A>("AdaptiveStepOptions", "min_factor", [bad](A& o) { o.min_factor = bad; });
  }
  for (double bad : {1.0 - 1e-15, kInf, kNaN}) refused<A>("AdaptiveStepOptions", "max_factor", [bad](A& o) { o.max_factor = bad; });
  A edge;
  edge.abs_tol = 0.0;
  edge.safety = edge.min_factor = edge.max_factor = 1.0;
  CHECK_NOTHROW(edge.validate());

  using B = BranchAndBoundOptions;
  refused<B>("BranchAndBoundOptions", "threshold", [](B& o) { o.threshold = kNaN; });
  refused<B>("BranchAndBoundOptions", "abs_tolerance", [](B& o) { o.abs_tolerance = -1e-300; });
  refused<B>("BranchAndBoundOptions", "rel_tolerance", [](B& o) { o.rel_tolerance = kInf; });
  refused<B>("BranchAndBoundOptions", "max_boxes", [](B& o) { o.max_boxes = 0; });
  for (double bad : {0.0, 1.0, kNaN})
    refused<B>("BranchAndBoundOptions", "min_relative_width", [bad](B& o) { o.min_relative_width = bad; });
  refused<B>("BranchAndBoundOptions", "round_size", [](B& o) { o.round_size = 0; });
  refused<B>("BranchAndBoundOptions", "threads", [](B& o) { o.threads = -1; });
  refused<B>("BranchAndBoundOptions", "progress_interval", [](B& o) { o.progress_interval = 0; });
  B b_edge;
  b_edge.threshold = 0.0;
  b_edge.abs_tolerance = b_edge.rel_tolerance = 0.0;
  b_edge.max_boxes = b_edge.progress_interval = 1;
  b_edge.round_size = 1;
  CHECK_NOTHROW(b_edge.validate());

  using G = GlobalMinimizeOptions;
  refused<G>("GlobalMinimizeOptions", "global_max_evaluations", [](G& o) { o.global_max_evaluations = 0; });
  refused<G>("GlobalMinimizeOptions", "local_max_evaluations", [](G& o) { o.local_max_evaluations = -1; });
  refused<G>("GlobalMinimizeOptions", "global_population", [](G& o) { o.global_population = -1; });
  for (double bad : {-1e-300, kNaN, kInf}) {
    refused<G>("GlobalMinimizeOptions", "global_xtol_rel", [bad](G& o) { o.global_xtol_rel = bad; });
    refused<G>("GlobalMinimizeOptions", "local_xtol_rel", [bad](G& o) { o.local_xtol_rel = bad; });
    refused<G>("GlobalMinimizeOptions", "local_ftol_abs", [bad](G& o) { o.local_ftol_abs = bad; });
    refused<G>("GlobalMinimizeOptions", "local_ftol_rel", [bad](G& o) { o.local_ftol_rel = bad; });
    refused<G>("GlobalMinimizeOptions", "local_xtol_abs", [bad](G& o) { o.local_xtol_abs = bad; });
    refused<G>("GlobalMinimizeOptions", "local_initial_step", [bad](G& o) { o.local_initial_step = bad; });
    refused<G>("GlobalMinimizeOptions", "constraint_tolerance", [bad](G& o) { o.constraint_tolerance = bad; });
  }
  G g_edge;
  g_edge.global_max_evaluations = 1;
  g_edge.local_max_evaluations = 0;
  g_edge.local_xtol_rel = g_edge.local_ftol_abs = 0.0;
  CHECK_NOTHROW(g_edge.validate());

  using M = MatrixExponentialOptions;
  for (double bad : {1.0 - 1e-15, 0.0, kNaN})
    refused<M>("MatrixExponentialOptions", "max_eigenvector_condition", [bad](M& o) { o.max_eigenvector_condition = bad; });
  M m_edge;
  m_edge.max_eigenvector_condition = 1.0;
  CHECK_NOTHROW(m_edge.validate());
  m_edge.max_eigenvector_condition = kInf;
  CHECK_NOTHROW(m_edge.validate());

  refused<ParallelForOptions>("ParallelForOptions", "threads", [](ParallelForOptions& o) { o.threads = -1; });
  using S = StDecompositionOptions;
  for (double bad : {-1e-300, kNaN, kInf})
    refused<S>("StDecompositionOptions", "pivot_tolerance_factor", [bad](S& o) { o.pivot_tolerance_factor = bad; });
  S s_edge;
  s_edge.pivot_tolerance_factor = 0.0;
  CHECK_NOTHROW(s_edge.validate());
}

TEST_CASE("each solver refuses the options its validation refuses", "[solvers][options]") {
  const Eigen::VectorXd lo = Eigen::VectorXd::Zero(1), hi = Eigen::VectorXd::Ones(1);
  AdaptiveStepOptions a;
  a.min_step = 0.0;
  CHECK(refusal([&] { DormandPrince54Stepper(2, a); }).rfind("AdaptiveStepOptions.min_step", 0) == 0);
  BranchAndBoundOptions b;
  b.round_size = 0;
  const BoxBounder bound = [](const double* l, const double*, BoxBound& out) { out.lower = l[0]; };
  CHECK(refusal([&] { branch_and_bound_minimize(bound, lo, hi, b); }).rfind("BranchAndBoundOptions.round_size", 0) == 0);
  GlobalMinimizeOptions g;
  g.global_max_evaluations = 0;
  const Objective f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return x(0) * x(0); };
  CHECK(refusal([&] { global_minimize(f, lo, hi, g); }).rfind("GlobalMinimizeOptions.global_max_evaluations", 0) == 0);
  MatrixExponentialOptions e;
  e.max_eigenvector_condition = 0.5;
  CHECK(refusal([&] { MatrixExponential(Eigen::MatrixXd::Identity(2, 2), e); })
            .rfind("MatrixExponentialOptions.max_eigenvector_condition", 0) == 0);
  ParallelForOptions p;
  p.threads = -2;
  CHECK(refusal([&] { parallel_for(3, [](std::int64_t, int) {}, p); }).rfind("ParallelForOptions.threads", 0) == 0);
  StDecompositionOptions s;
  s.pivot_tolerance_factor = kNaN;
  CHECK(refusal([&] { st_decompose(Eigen::MatrixXd::Identity(2, 2), s); })
            .rfind("StDecompositionOptions.pivot_tolerance_factor", 0) == 0);
}
