#pragma once
/// The one wrapper of NLopt in sjacert: bound-constrained global minimisation (a global
/// algorithm, then a local polish from the best point found).
///
/// What the wrapper guarantees, and why it exists:
///  - stopping criteria are always set (NLopt disables all of them by default, so an unset
///    criterion means "run forever"): an evaluation budget per phase and relative x / absolute
///    f tolerances;
///  - an exception thrown by the objective is caught, NLopt is stopped, and the *original*
///    exception is rethrown (NLopt itself would turn it into a generic std::runtime_error);
///  - NLopt's result codes become a status and a message; roundoff_limited is not an error:
///    the best point found so far is returned and usable;
///  - the best point seen over all evaluations is returned (not just the last phase's);
///  - sides of zero width are fixed and removed (DIRECT rejects them);
///  - no guarantee of global optimality is implied: the result is labelled "optimized".

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace sjacert {

enum class GlobalAlgorithm {
  DirectL,  ///< NLOPT_GN_DIRECT_L: deterministic, a good default for ≤ 10 dimensions
  MlslLds,  ///< NLOPT_G_MLSL_LDS with the local algorithm below: low-discrepancy multistart
  Crs2      ///< NLOPT_GN_CRS2_LM: controlled random search (seeded)
};
inline constexpr std::array<std::pair<GlobalAlgorithm, std::string_view>, 3> kGlobalAlgorithmNames{
    {{GlobalAlgorithm::DirectL, "direct_l"}, {GlobalAlgorithm::MlslLds, "mlsl_lds"}, {GlobalAlgorithm::Crs2, "crs2"}}};
constexpr const auto& enum_names(GlobalAlgorithm) { return kGlobalAlgorithmNames; }

enum class LocalAlgorithm {
  Bobyqa,      ///< NLOPT_LN_BOBYQA (derivative-free, quadratic models)
  NelderMead,  ///< NLOPT_LN_NELDERMEAD (robust to kinks such as the |·| in (21))
  Sbplx,       ///< NLOPT_LN_SBPLX
  None         ///< no polish
};
inline constexpr std::array<std::pair<LocalAlgorithm, std::string_view>, 4> kLocalAlgorithmNames{
    {{LocalAlgorithm::Bobyqa, "bobyqa"},
     {LocalAlgorithm::NelderMead, "nelder_mead"},
     {LocalAlgorithm::Sbplx, "sbplx"},
     {LocalAlgorithm::None, "none"}}};
constexpr const auto& enum_names(LocalAlgorithm) { return kLocalAlgorithmNames; }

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
};

enum class GlobalMinimizeStatus {
  Converged,        ///< a tolerance was met (global optimality is still not guaranteed)
  BudgetExhausted,  ///< an evaluation budget was hit; the best point is returned
  RoundoffLimited,  ///< NLopt reported roundoff limits; the best point is usable
  Failed            ///< NLopt failed (invalid arguments, out of memory, ...)
};
inline constexpr std::array<std::pair<GlobalMinimizeStatus, std::string_view>, 4> kGlobalMinimizeStatusNames{
    {{GlobalMinimizeStatus::Converged, "converged"},
     {GlobalMinimizeStatus::BudgetExhausted, "budget_exhausted"},
     {GlobalMinimizeStatus::RoundoffLimited, "roundoff_limited"},
     {GlobalMinimizeStatus::Failed, "failed"}}};
constexpr const auto& enum_names(GlobalMinimizeStatus) { return kGlobalMinimizeStatusNames; }

struct GlobalMinimizeResult {
  GlobalMinimizeStatus status = GlobalMinimizeStatus::Failed;
  std::string message;
  Eigen::VectorXd x;  ///< best point seen
  double f = 0.0;     ///< f(x)
  int evaluations = 0;
  std::string global_result;  ///< NLopt result code name of the global phase
  std::string local_result;   ///< ... and of the (last) polish
};

/// f is called with points inside [lo, hi].  Throws std::invalid_argument for a bad box;
/// rethrows whatever f throws.
using Objective = std::function<double(const Eigen::Ref<const Eigen::VectorXd>& x)>;
GlobalMinimizeResult global_minimize(const Objective& f, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                                     const GlobalMinimizeOptions& options = {});

}  // namespace sjacert
