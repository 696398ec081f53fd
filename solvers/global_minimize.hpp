#pragma once
/// The one wrapper of NLopt in sjacert: bound-constrained global minimisation (a global
/// algorithm, then a local polish from the best point found).
///
/// What the wrapper guarantees, and why it exists:
///  - stopping criteria are always set (NLopt disables all of them by default, so an unset
///    criterion means "run forever"): an evaluation budget per phase and relative x / absolute
///    f tolerances;
///  - on request (cap_crs2_evaluations) the global phase of CRS2 never exceeds its budget:
///    NLopt's CRS2 checks maxeval only after a trial point that fails to replace the worst one,
///    so a run of successful trials goes past it; the wrapper then stops it at the budget
///    (reported as maxeval_reached);
///  - an exception thrown by the objective is caught, NLopt is stopped, and the *original*
///    exception is rethrown (NLopt itself would turn it into a generic std::runtime_error);
///  - NLopt's result codes become a status and a message; roundoff_limited is not an error:
///    the best point found so far is returned and usable;
///  - the best point seen over all evaluations is returned (not just the last phase's);
///  - sides of zero width are fixed and removed (DIRECT rejects them);
///  - no guarantee of global optimality is implied: the result is labelled "optimized".
///
/// Inequality constraints c_j(x) ≤ 0 (constrained_minimize).  The objective returns f and c
/// together (they usually share one expensive computation); NLopt asks for them in separate
/// callbacks at the same x, so the last point is cached.  Algorithms that take constraints
/// natively get them directly (ISRES, COBYLA); every other one runs inside NLopt's augmented
/// Lagrangian (AUGLAG), whose subproblems get their own budget (NLopt would otherwise run the
/// first subproblem with no stopping criterion but the outer budget): a quarter of the polish
/// budget for a local subsidiary; the whole phase for a global one (one penalized global
/// search; the polish then enforces the constraints).  The best point is the
/// feasible point of least f (feasible: every c_j ≤ constraint_tolerance); when no evaluated
/// point is feasible the status is Infeasible and the point of least violation is returned.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace sjacert {

enum class GlobalAlgorithm {
  DirectL,  ///< NLOPT_GN_DIRECT_L: deterministic, a good default for ≤ 10 dimensions
  MlslLds,  ///< NLOPT_G_MLSL_LDS with the local algorithm below: low-discrepancy multistart
  Crs2,     ///< NLOPT_GN_CRS2_LM: controlled random search (seeded)
  Isres,    ///< NLOPT_GN_ISRES: evolution strategy with native inequality constraints (seeded)
  None      ///< no global phase (the polish starts from the best initial point)
};
inline constexpr std::array<std::pair<GlobalAlgorithm, std::string_view>, 5> kGlobalAlgorithmNames{
    {{GlobalAlgorithm::DirectL, "direct_l"},
     {GlobalAlgorithm::MlslLds, "mlsl_lds"},
     {GlobalAlgorithm::Crs2, "crs2"},
     {GlobalAlgorithm::Isres, "isres"},
     {GlobalAlgorithm::None, "none"}}};
/// Whether the global stage draws from NLopt's generator (GlobalMinimizeOptions::seed): CRS2
/// and ISRES; DIRECT-L is deterministic, MLSL-LDS uses a low-discrepancy sequence, and the local
/// algorithms are deterministic.
constexpr bool uses_seed(GlobalAlgorithm g) { return g == GlobalAlgorithm::Crs2 || g == GlobalAlgorithm::Isres; }
constexpr const auto& enum_names(GlobalAlgorithm) { return kGlobalAlgorithmNames; }

enum class LocalAlgorithm {
  Bobyqa,      ///< NLOPT_LN_BOBYQA (derivative-free, quadratic models)
  NelderMead,  ///< NLOPT_LN_NELDERMEAD (robust to kinks such as the |·| in (21))
  Sbplx,       ///< NLOPT_LN_SBPLX
  None,        ///< no polish
  Cobyla       ///< NLOPT_LN_COBYLA (linear models; native inequality constraints)
};
inline constexpr std::array<std::pair<LocalAlgorithm, std::string_view>, 5> kLocalAlgorithmNames{
    {{LocalAlgorithm::Bobyqa, "bobyqa"},
     {LocalAlgorithm::NelderMead, "nelder_mead"},
     {LocalAlgorithm::Sbplx, "sbplx"},
     {LocalAlgorithm::None, "none"},
     {LocalAlgorithm::Cobyla, "cobyla"}}};
constexpr const auto& enum_names(LocalAlgorithm) { return kLocalAlgorithmNames; }

/// Which phase an evaluation belongs to (progress reports).
enum class MinimizePhase { Initial, Global, Local };
inline constexpr std::array<std::pair<MinimizePhase, std::string_view>, 3> kMinimizePhaseNames{
    {{MinimizePhase::Initial, "initial"}, {MinimizePhase::Global, "global"}, {MinimizePhase::Local, "local"}}};
constexpr const auto& enum_names(MinimizePhase) { return kMinimizePhaseNames; }

/// State after one evaluation, for progress displays.
struct MinimizeProgress {
  MinimizePhase phase = MinimizePhase::Initial;
  int evaluations = 0;   ///< objective calls so far
  int budget = 0;        ///< the most evaluations the run can make
  double best_f = 0.0;   ///< f of the best point so far (feasible points first)
  /// max(0, max_j c_j) at the best point: 0 when it is feasible (or without constraints).
  double best_violation = 0.0;
};

struct GlobalMinimizeOptions {
  GlobalAlgorithm global = GlobalAlgorithm::DirectL;
  int global_max_evaluations = 3000;
  /// Relative x tolerance of the global phase; 0 leaves only the budget.
  double global_xtol_rel = 0.0;
  LocalAlgorithm local = LocalAlgorithm::NelderMead;
  int local_max_evaluations = 1000;
  /// Polish tolerances: near the resolution of double for well-scaled problems.
  double local_xtol_rel = 1e-10;
  double local_ftol_abs = 1e-14;
  /// Extra starting points for the polish (e.g. the best vertex); the best result wins.
  std::vector<Eigen::VectorXd> extra_starts;
  /// Seed of NLopt's generator for the stochastic algorithms (nlopt_srand before each run).
  std::uint64_t seed = 1;

  // The fields below change nothing at their defaults.
  /// Population of CRS2 / ISRES (and MLSL's sample size); 0: NLopt's default (10(d+1) for
  /// CRS2, 20(d+1) for ISRES), which a small budget may not even fill.
  int global_population = 0;
  /// Starting point of the global phase (CRS2 and ISRES include it in their first population);
  /// absent: the centre of the box.  DIRECT-L ignores it.
  std::optional<Eigen::VectorXd> global_start;
  /// Points evaluated before the global phase (clamped to the box); they compete for the best
  /// point, so the polish starts from the best of them and of the global phase.
  std::vector<Eigen::VectorXd> initial_points;
  /// Relative polish tolerance on f (0: unused).
  double local_ftol_rel = 0.0;
  /// Absolute polish tolerance on every coordinate (0: unused); the natural one for
  /// coordinates near 0, where a relative tolerance is never met (e.g. log-scale variables).
  double local_xtol_abs = 0.0;
  /// First step of the polish as a fraction of each side of the box; 0: NLopt's default.
  double local_initial_step = 0.0;
  /// A point is feasible when every c_j ≤ this (constrained_minimize only).
  double constraint_tolerance = 0.0;
  /// Remember every evaluated point and answer repeats from memory (the objective must be
  /// deterministic).  DIRECT restarted inside AUGLAG revisits the same points.
  bool reuse_evaluations = false;
  /// Stop CRS2's global phase at global_max_evaluations.  NLopt's CRS2 checks maxeval only
  /// after a trial point that fails to replace the worst one, so a run of successful trials
  /// goes past the budget: the gain optimization's default search (300 evaluations, half of
  /// them global) makes 295 instead of 255.  Off by default, because the cap changes the
  /// results of such runs, and a review certificate records them (review --verify).
  bool cap_crs2_evaluations = false;
  /// Called after every evaluation, from the calling thread.
  std::function<void(const MinimizeProgress&)> progress;

  /// Throws std::invalid_argument naming the first field out of its range.
  void validate() const;
};

enum class GlobalMinimizeStatus {
  Converged,        ///< a tolerance was met (global optimality is still not guaranteed)
  BudgetExhausted,  ///< an evaluation budget was hit; the best point is returned
  RoundoffLimited,  ///< NLopt reported roundoff limits; the best point is usable
  Failed,           ///< NLopt failed (invalid arguments, out of memory, ...)
  Infeasible        ///< no evaluated point met the constraints; x is the least-violating one
};
inline constexpr std::array<std::pair<GlobalMinimizeStatus, std::string_view>, 5> kGlobalMinimizeStatusNames{
    {{GlobalMinimizeStatus::Converged, "converged"},
     {GlobalMinimizeStatus::BudgetExhausted, "budget_exhausted"},
     {GlobalMinimizeStatus::RoundoffLimited, "roundoff_limited"},
     {GlobalMinimizeStatus::Failed, "failed"},
     {GlobalMinimizeStatus::Infeasible, "infeasible"}}};
constexpr const auto& enum_names(GlobalMinimizeStatus) { return kGlobalMinimizeStatusNames; }

struct GlobalMinimizeResult {
  GlobalMinimizeStatus status = GlobalMinimizeStatus::Failed;
  std::string message;
  Eigen::VectorXd x;  ///< best point seen
  double f = 0.0;     ///< f(x)
  int evaluations = 0;
  std::string global_result;  ///< NLopt result code name of the global phase
  std::string local_result;   ///< ... and of the (last) polish
  Eigen::VectorXd c;           ///< constraint values at x (empty without constraints)
  double max_violation = 0.0;  ///< max(0, max_j c_j) at x
  /// How constraints reached NLopt in each phase, e.g. "native (COBYLA)", "augmented
  /// Lagrangian around BOBYQA"; "none" without constraints.
  std::string global_constraint_handling = "none";
  std::string local_constraint_handling = "none";
};

/// NLopt's own population of a global algorithm in `dimension` free coordinates: 10(d+1) for
/// CRS2 (Kaelo and Ali's suggestion, NLopt's crs.c) and 20(d+1) for ISRES (isres.c); 0 for
/// the algorithms without a population.
int default_population(GlobalAlgorithm global, int dimension);

/// How an evaluation budget is shared by the phases of a search (search_budget).
struct SearchBudget {
  int global_max_evaluations = 0;  ///< GlobalMinimizeOptions::global_max_evaluations
  int local_max_evaluations = 0;   ///< GlobalMinimizeOptions::local_max_evaluations
  int global_population = 0;       ///< GlobalMinimizeOptions::global_population (0: NLopt's)
};

/// The phases' shares of `budget` evaluations in all, `start_evaluations` of which were made
/// before the search (the caller's own start point).  The global phase gets
/// round(global_share · budget) − start_evaluations of them (at least 1), the polish the rest
/// (at least 1); a phase that is not run gets nothing and the other one everything (the global
/// phase at least 1: the wrapper needs one).  CRS2 and ISRES evaluate their whole population
/// before they iterate, so a population that would not fit in half of the global phase is cut
/// to that half, and to no fewer than d + 2 points (a simplex of the d free coordinates and
/// one point to reflect: below d + 1 NLopt refuses the run).
SearchBudget search_budget(GlobalAlgorithm global, LocalAlgorithm local, int dimension, int budget,
                           double global_share, int start_evaluations = 1);

/// f is called with points inside [lo, hi].  Throws std::invalid_argument for a bad box;
/// rethrows whatever f throws.
using Objective = std::function<double(const Eigen::Ref<const Eigen::VectorXd>& x)>;
GlobalMinimizeResult global_minimize(const Objective& f, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                                     const GlobalMinimizeOptions& options = {});

/// f(x) and the inequality constraints c(x) ≤ 0 of one point.
struct ConstrainedValue {
  double f = 0.0;
  Eigen::VectorXd c;  ///< exactly `constraints` entries; NaN counts as violated
};
using ConstrainedObjective = std::function<ConstrainedValue(const Eigen::Ref<const Eigen::VectorXd>& x)>;

/// Minimises f subject to c_j(x) ≤ 0, j < constraints, inside [lo, hi]: the same phases and
/// guarantees as global_minimize, constraints handled as described at the top.  With
/// constraints == 0 it is global_minimize.  Throws std::invalid_argument for a bad box or a
/// value with the wrong number of constraints; rethrows whatever f throws.
GlobalMinimizeResult constrained_minimize(const ConstrainedObjective& f, int constraints, const Eigen::VectorXd& lo,
                                          const Eigen::VectorXd& hi, const GlobalMinimizeOptions& options = {});

}  // namespace sjacert
