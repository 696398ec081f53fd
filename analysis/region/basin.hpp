#pragma once
/// The basin of attraction found by simulation (issue 8): along unit directions d of the
/// initial tracking error, the largest s for which the full closed loop (guard (6), SJA model
/// (2), gust and all) from x(0) = x_m(0) + s·d, controller states zero, converges by the Monte
/// Carlo criterion (the run completes and max ‖e‖ over the tail is below the tolerance).
///
/// Directions.  The ± coordinate axes first (as many as `directions` allows), then random unit
/// vectors: direction k ≥ 2n is a normalized vector of n standard normals (Box–Muller on
/// RandomStream(seed, k)), so every direction is a pure function of (seed, k).
///
/// Search along one direction.  s = initial_radius is simulated; then s is multiplied (or
/// divided) by 4 until the outcome changes, or s reaches max_radius (status BeyondLimit: the
/// basin extends at least that far) or initial_radius·1e-6 (FailsNearOrigin); then the bracket
/// [converged s, failing s] is bisected geometrically until failing − converged ≤
/// relative_tolerance·failing.  The radius reported is the converged end.  This assumes one
/// boundary crossing along the ray; the basin need not be star-shaped, so the result is
/// sampled evidence, not a bound.
///
/// The step.  A fixed RK4 step that is unstable for the closed loop's fast modes makes
/// simulations diverge for numerical reasons; such a divergence is not a basin boundary.  So
/// (i) the step is chosen from the linear part J of the unclipped loop at θ*
/// (closed_loop_linear_part of analysis/simulation/step_stability.hpp; exact while no array clips, the SJA
/// model being affine in u_d there): the largest configured_step/2^k with |R(safety·h·λ)| ≤ 1
/// for every eigenvalue λ (Re λ < 0) of J, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 the RK4
/// stability function; and (ii) the failing end of every bracket is re-run
/// with half the step: if it then converges, the step was the cause, and the search is repeated
/// with half the step (at most max_step_halvings times).  With integrator dp54 the configured
/// adaptive integrator is used as it is (no step selection, no confirmation).
///
/// The high-gain loop.  At large k_s the stable RK4 step shrinks like 1/k_s, and a basin whose
/// stable RK4 step needs more than max_run_steps steps per run is integrated instead with the
/// exponential integrator (ETD2RK, analysis/simulation/linear_split.hpp) at the configured step:
/// it treats the loop's stiff linear part exactly and is stable at any step.  (Where RK4 is
/// affordable it is kept, so a sweep's numbers there are those of RK4.)  With integrator
/// exponential every basin uses it; with auto, every basin whose RK4 step would have to be
/// halved.  Its failing ends are confirmed with half the step as RK4's are: its step is not
/// limited by stability, but near the boundary a chattering, clipping run is resolved only to
/// first order, and a failure that half the step turns into convergence is the step's.  Only when even the exponential integrator needs more than
/// max_run_steps steps (horizon/step) is a basin not simulated, and its message names the budget.
///
/// Batched.  With RK4 and with the exponential integrator the searches of all directions advance together: each round collects the
/// one run every unfinished search asks for next and simulates them on the batched kernel
/// (analysis/simulation/batch_simulation.hpp), one run per SIMD lane, each with its own x(0).  A search is
/// a sequence of runs whose next s depends only on the outcomes before it, and a lane's numbers
/// are those of simulate() (the batched kernel's guarantee), so every direction's result is the
/// one the scalar search (search_direction, one simulate() per run) finds.  With dp54, or with
/// BasinOptions::batched off, the directions are searched one by one with simulate(), in
/// parallel over directions.
///
/// Each direction's result depends only on (scenario, θ*, direction, options), so results are
/// identical for any thread count, batch size and instruction set.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/simulation/simulation.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"

namespace sjacert {

struct BasinOptions {
  int directions = RegionSettings{}.directions;
  std::uint64_t seed = RegionSettings{}.seed;
  double relative_tolerance = RegionSettings{}.relative_tolerance;
  double initial_radius = RegionSettings{}.initial_radius;
  double max_radius = RegionSettings{}.max_radius;
  /// RK4 steps one simulation may take (horizon/step); a basin whose stable step needs more is
  /// not simulated, and a confirmation never halves the step beyond it.
  std::int64_t max_run_steps = RegionSettings{}.max_run_steps;
  SimulationSettings simulation;   ///< horizon, integrator, configured step
  ConvergenceCriterion criterion;  ///< the Monte Carlo criterion
  /// The RK4 step must be stable at safety·h (the linearization ignores the guard and the sign
  /// term; 1.2 leaves a fifth of the stability interval free).
  double stability_safety = 1.2;
  int max_step_halvings = 4;       ///< confirmations that may halve the step
  int threads = 0;                 ///< 0: every hardware thread
  /// RK4 and exponential runs on the batched kernel (the default); false: one simulate() per run, the reference
  /// path (same results; for tests and benchmarks).
  bool batched = true;
  /// (finished, total) directions; from any worker, never concurrently.
  std::function<void(std::int64_t, std::int64_t)> progress;

  /// Throws InputError naming the field.
  void validate() const;
};

/// The options of a configuration's run settings.
BasinOptions basin_options(const RunSettings& run);
/// The same from its parts: the [region] settings, how each run is integrated and judged.
BasinOptions basin_options(const RegionSettings& region, const SimulationSettings& simulation,
                           const ConvergenceCriterion& criterion);

/// The closed loop's fastest linear mode and the RK4 step chosen for it.
struct StableStep {
  double step = 0.0;             ///< the step to use, s
  double spectral_radius = 0.0;  ///< max |λ| of the unclipped loop's Jacobian, 1/s
  int halvings = 0;              ///< step = configured / 2^halvings
  /// The integrator of the basin's runs: Rk4 (at `step`), Exponential (at the configured step)
  /// or DormandPrince54.
  Integrator method = Integrator::Rk4;
};
StableStep stable_rk4_step(const Scenario& scenario, const SjaParameters& theta, double configured_step,
                           double safety);

/// The step and integrator of a basin at θ* (the file comment, "The step" and "The high-gain
/// loop"): from options.simulation's integrator, step and options.max_run_steps.
StableStep basin_step(const Scenario& scenario, const SjaParameters& theta, const BasinOptions& options);

/// Whether a basin with this step can be simulated within options.max_run_steps.
bool basin_affordable(const StableStep& step, const BasinOptions& options);

/// n×count: the ± axes, then random unit vectors (see the file comment).
Eigen::MatrixXd basin_directions(int n, int count, std::uint64_t seed);

enum class BasinDirectionStatus {
  Bracketed,        ///< converges at `radius`, not at `failing` (relative gap ≤ tolerance)
  BeyondLimit,      ///< converges at max_radius: the basin extends at least that far
  FailsNearOrigin,  ///< does not converge even at initial_radius·1e-6 (radius 0)
};
inline constexpr std::array<std::pair<BasinDirectionStatus, std::string_view>, 3> kBasinDirectionStatusNames{
    {{BasinDirectionStatus::Bracketed, "bracketed"},
     {BasinDirectionStatus::BeyondLimit, "beyond_limit"},
     {BasinDirectionStatus::FailsNearOrigin, "fails_near_origin"}}};
constexpr const auto& enum_names(BasinDirectionStatus) { return kBasinDirectionStatusNames; }

struct BasinDirection {
  Eigen::VectorXd direction;  ///< unit vector d
  BasinDirectionStatus status = BasinDirectionStatus::Bracketed;
  double radius = 0.0;   ///< the largest s found to converge (0 when FailsNearOrigin)
  double failing = std::numeric_limits<double>::infinity();  ///< the smallest s found not to
  int simulations = 0;
  double step = 0.0;     ///< step used, s (the configured one for dp54 and exponential)
  int step_halvings = 0; ///< halvings forced by the half-step confirmation
  /// The failing end was re-run with half the step and failed again (false when there was none
  /// or with dp54).
  bool confirmed = false;
};

enum class BasinStatus {
  Found,         ///< every direction was bracketed or reached the limit
  OriginFails,   ///< some direction fails near the origin: the loop does not converge at all
  NotSimulated,  ///< the stable RK4 step needs more than max_run_steps steps per run
};
inline constexpr std::array<std::pair<BasinStatus, std::string_view>, 3> kBasinStatusNames{
    {{BasinStatus::Found, "found"}, {BasinStatus::OriginFails, "origin_fails"},
     {BasinStatus::NotSimulated, "not_simulated"}}};
constexpr const auto& enum_names(BasinStatus) { return kBasinStatusNames; }

struct BasinResult {
  BasinStatus status = BasinStatus::Found;
  std::string message;
  SjaParameters theta;                 ///< the parameter point simulated
  std::vector<BasinDirection> directions;
  double min_radius = 0.0;             ///< min over directions of `radius`
  int min_direction = -1;              ///< its index
  bool min_beyond_limit = false;       ///< every direction reached max_radius
  /// Directions (RK4) whose failing end could not be re-run with half the step (the halvings or
  /// the run budget were used up): their boundary may be the step's.
  int unconfirmed = 0;
  StableStep step;                     ///< the step chosen before any confirmation
  std::int64_t simulations = 0;
  std::uint64_t seed = 0;
  double relative_tolerance = 0.0;
  double max_radius = 0.0;
};

/// Searches one direction (see the file comment) with the given starting step, integrated with
/// `method` (nullopt: options.simulation.integrator).
BasinDirection search_direction(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& direction,
                                const BasinOptions& options, double step,
                                std::optional<Integrator> method = std::nullopt);

/// One direction to search: from the scenario's gains at θ*, along the unit vector
/// `direction`, starting with the RK4 step `step`.  The pointers must outlive the search.
struct DirectionTask {
  const Scenario* scenario = nullptr;
  const SjaParameters* theta = nullptr;
  Eigen::VectorXd direction;
  double step = 0.0;
  std::optional<Integrator> method;  ///< nullopt: options.simulation.integrator
};

/// A search along a ray as a sequence of runs, whose next run depends only on the outcomes
/// before it: the next run starts at e(0) = radius()·d and is integrated with step(); report()
/// gives it that run's outcome.  The basin's and the guard-clip search (guard_clip.hpp) are two.
class RaySearch {
 public:
  virtual ~RaySearch() = default;
  virtual bool done() const = 0;
  virtual double radius() const = 0;
  virtual double step() const = 0;
  virtual void report(SimulationStatus status, const SimulationSummary& summary) = 0;
};

/// Advances searches[k] along tasks[k] (its scenario, θ*, direction d and method; the task's own
/// step is not used) until every one is done: each round simulates the one run every unfinished
/// search asks for, the runs of one (scenario, step, method) as one batch on the batched kernel
/// (analysis/simulation/batch_simulation.hpp; the method must run there).  A lane's numbers are
/// simulate()'s, so each search ends as it would with one simulate() per run.  after_round gets
/// the count of finished searches.
void advance_on_batched_kernel(std::span<RaySearch* const> searches, std::span<const DirectionTask> tasks,
                               const BasinOptions& options, const std::function<void(std::int64_t)>& after_round);

/// Searches every task (each as search_direction would) and returns the results in task order.
/// With RK4 or exponential and options.batched the searches advance together on the batched kernel, tasks of
/// the same scenario and step sharing batches (see the file comment); otherwise one by one in
/// parallel.  options.progress counts finished tasks.
std::vector<BasinDirection> search_directions(std::span<const DirectionTask> tasks, const BasinOptions& options);

/// RK4 steps of one run with step h over the horizon (what the simulator takes).
std::int64_t run_steps(const SimulationSettings& simulation, double step);

/// The basin that was not simulated because the stable step needs more than the budget.
BasinResult skipped_basin(const SjaParameters& theta, const StableStep& step, const BasinOptions& options);

/// Gathers per-direction results into a basin.
BasinResult summarize_basin(const SjaParameters& theta, std::vector<BasinDirection> directions,
                            const StableStep& step, const BasinOptions& options);

/// The basin at θ* for the scenario's gains (parallel over directions).  Throws InputError for
/// invalid options.
BasinResult simulated_basin(const Scenario& scenario, const SjaParameters& theta, const BasinOptions& options);

/// The scenario with x0 = x_m(0) + e0 (the simulator takes x(0) from the scenario).
Scenario with_initial_error(const Scenario& scenario, const Eigen::VectorXd& e0);

/// The closed loop from x0 = x_m(0) + e0 at θ*, integrated with `step` (RK4) or as configured
/// (dp54), judged by the criterion.
struct BasinRun {
  bool converged = false;
  SimulationResult simulation;
};
BasinRun simulate_initial_error(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& e0,
                                const BasinOptions& options, double step,
                                std::optional<Integrator> method = std::nullopt);

}  // namespace sjacert
