#pragma once
/// Closed-loop simulation of one true parameter point.

#include <string>

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

struct SimulationOptions {
  bool record_series = true;   ///< keep the time series (the summary is always computed)
  /// summary.tail_max_error is over the last fraction of the horizon (default: the scenario file's)
  double tail_fraction = MonteCarloSettings{}.tail_fraction;
};

enum class SimulationStatus { Completed, Diverged };

/// Samples every `simulation.record_interval` seconds (and at the end); rows are samples.
struct TimeSeries {
  Eigen::VectorXd t;
  Eigen::MatrixXd x, xm, e;  ///< n columns
  Eigen::MatrixXd u_d, u, v; ///< m columns
  Eigen::MatrixXd f;         ///< n columns
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> clipped;  ///< m columns, 1 = guard active
  Eigen::Index samples() const { return t.size(); }
};

/// Figures of merit computed at every integration step (not only at recorded samples).
struct SimulationSummary {
  double final_error = 0.0;     ///< ‖e(T)‖
  double tail_max_error = 0.0;  ///< max ‖e‖ over t ≥ (1 − tail_fraction)·T
  double rms_error = 0.0;       ///< sqrt((1/T)∫‖e‖² dt) (left rectangle rule on the step grid)
  double max_error = 0.0;       ///< max ‖e‖ over the run
  double peak_u = 0.0;          ///< max_i,t |u_i|, deg
  double peak_v = 0.0;          ///< max_i,t v_i
  double clipped_time = 0.0;    ///< time during which the guard (6) clipped at least one array, s
  double end_time = 0.0;        ///< T, or the time of divergence
  long steps = 0;               ///< accepted integration steps
  long rejected_steps = 0;      ///< DP5(4) only
  long forced_steps = 0;        ///< DP5(4) steps accepted at min_step with a failed error test
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::Completed;
  std::string message;
  SjaParameters theta;  ///< the true parameters simulated
  SimulationSummary summary;
  TimeSeries series;    ///< empty unless options.record_series
};

/// Simulates the closed loop with the scenario's integrator from t = 0 to the horizon.
/// A trajectory that turns non-finite or leaves the divergence bound stops with status
/// Diverged and a message; it never throws for a mathematical outcome.
SimulationResult simulate(const Scenario& scenario, const SjaParameters& theta_true,
                          const SimulationOptions& options = {});

}  // namespace sjacert
