#pragma once
/// Closed-loop simulation of one true parameter point.

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

#include "analysis/simulation/step_stability.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Whether a run keeps its time series (the summary is always computed).
enum class SeriesRecording { Off, Record };
inline constexpr std::array<std::pair<SeriesRecording, std::string_view>, 2> kSeriesRecordingNames{
    {{SeriesRecording::Off, "off"}, {SeriesRecording::Record, "record"}}};
constexpr const auto& enum_names(SeriesRecording) { return kSeriesRecordingNames; }

struct SimulationOptions {
  SimulationSettings settings;
  /// summary.tail_max_error is over this last fraction of the horizon.
  double tail_fraction = ConvergenceCriterion{}.tail_fraction;
  SeriesRecording recording = SeriesRecording::Record;

  /// Throws InputError naming the field for the first violated constraint.
  void validate() const;
};

/// Completed means the horizon was reached; every other status names what stopped the run.
enum class SimulationStatus { Completed, Diverged, StepBudgetExhausted };
inline constexpr std::array<std::pair<SimulationStatus, std::string_view>, 3> kSimulationStatusNames{
    {{SimulationStatus::Completed, "completed"},
     {SimulationStatus::Diverged, "diverged"},
     {SimulationStatus::StepBudgetExhausted, "step_budget_exhausted"}}};
constexpr const auto& enum_names(SimulationStatus) { return kSimulationStatusNames; }

/// Samples every `simulation.record_interval` seconds (and at the end); rows are samples.
struct TimeSeries {
  Eigen::VectorXd t;
  Eigen::MatrixXd x, xm, e;  ///< n columns
  Eigen::MatrixXd u_d, u, v; ///< m columns
  Eigen::MatrixXd f;         ///< n columns
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> clipped;  ///< m columns, 1 = guard active
  Eigen::Index samples() const { return t.size(); }

  /// Room for `capacity` samples of n states and m arrays (the recorders fill it row by row).
  void allocate(Eigen::Index capacity, int n, int m);
  /// Keeps the first `rows` samples.
  void truncate(Eigen::Index rows);
};

/// The samples a run of `settings` can record: the grid k·record_interval over the horizon and
/// the final sample (one spare for rounding).
Eigen::Index record_capacity(const SimulationSettings& settings);

/// Figures of merit computed at every integration step (not only at recorded samples).
struct SimulationSummary {
  double final_error = 0.0;     ///< ‖e(T)‖
  double tail_max_error = 0.0;  ///< max ‖e‖ over t ≥ (1 − tail_fraction)·T
  double rms_error = 0.0;       ///< sqrt((1/T)∫‖e‖² dt) (left rectangle rule on the step grid)
  double max_error = 0.0;       ///< max ‖e‖ over the run
  double peak_u = 0.0;          ///< max_i,t |u_i|, deg
  double peak_v = 0.0;          ///< max_i,t v_i
  /// The share of the physical limits used: max_i,t |u_i|/u_limit_i and max_i,t v_i/v_limit_i
  /// (Scenario::u_limit, v_limit); above 1 a limit is exceeded; 0 when the limit is not set.
  double u_limit_use = 0.0;
  double v_limit_use = 0.0;
  double clipped_time = 0.0;    ///< time during which the guard (6) clipped at least one array, s
  double end_time = 0.0;        ///< T, or the time of divergence
  std::int64_t steps = 0;              ///< accepted integration steps
  std::int64_t rejected_steps = 0;     ///< DP5(4) only
  std::int64_t forced_steps = 0;       ///< DP5(4) steps accepted at min_step with a failed error test
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::Completed;
  std::string message;
  /// RK4: whether the step this run took lies inside the stability region of the loop's linear
  /// part at its θ* (RunStepCheck, analysis/simulation/step_stability.hpp); Unstable makes the run's
  /// numbers numerical artefacts: it never counts as converged.  NotFixedStep for DP5(4).
  StepStability step_stability = StepStability::Stable;
  SjaParameters theta;  ///< the true parameters simulated
  SimulationSettings settings;  ///< how it was integrated
  SimulationSummary summary;
  TimeSeries series;    ///< empty unless options.recording == Record
};

/// Simulates the closed loop with the configured integrator from t = 0 to the horizon.
/// A trajectory that turns non-finite or leaves the divergence bound stops with status
/// Diverged, one that uses up the step budget with StepBudgetExhausted, each with a message;
/// it never throws for a mathematical outcome (only InputError for invalid options).
SimulationResult simulate(const Scenario& scenario, const SjaParameters& theta_true,
                          const SimulationOptions& options = {});

/// Whether a run's numbers describe the loop: it reached the horizon, with a step inside RK4's
/// stability region (or an adaptive integrator).
bool completed_stably(const SimulationResult& result);

/// Whether a run counts as converged under `criterion`: completed_stably and max ‖e‖ over the
/// tail below the tolerance (the tail is the one the run was summarised with).
bool converged(const SimulationResult& result, const ConvergenceCriterion& criterion);

/// "; the RK4 step ... is outside the stability region ...: not counted as converged" for an
/// Unstable run, else "" (appended to reports of a run).
std::string step_stability_note(const SimulationResult& result);

}  // namespace sjacert
