#pragma once
/// Flight-log identification of the SJA parameters θ1*, θ2* (and optionally a scale s of the
/// gust amplitude), with intervals that allow for the log's own model error.
///
/// Model: a discrete model of the log itself.  The plant (1) with the SJA model (2) and the
/// gust (4) of the scenario,
///     ẋ = A x + B u(t) + s·g·φ(t),   u_i(t) = θ2_i − θ1_i·w_i(t),   w = 1/v,
/// is linear in the state and in every unknown, and the only signal it needs between two
/// samples is w.  A log (from `sjacert simulate` or from flight) has v and x only every record
/// interval Δ, while v moves continuously in between (the controller acts at every integration
/// step).  The log is fitted with w held linear between samples (first-order hold; for the
/// robust inverse (5) w = (θ̂2 − u_d)/θ̂1 is affine in the controller's command, so this is its
/// linear interpolation), for which the plant has an exact discrete form (Van Loan's augmented
/// matrix exponential, model/open_loop_plant.hpp), and one-step prediction error from the
/// recorded state:
///     f_k = Φ_k x_k + Γ0_k u_k + Γ1_k (u_{k+1} − u_k) + s·p_k − x_{k+1},   k = 0..K−2.
/// No integration step enters the prediction (only the gust term p_k, which depends on no
/// unknown, is integrated, by RK4 no coarser than the scenario's simulation step), so the fit
/// is the same at every record interval, and an unstable open-loop plant needs no segments:
/// each prediction restarts from the record.  The problem is linear in (θ1, θ2, s); the least
/// squares minimum (Ceres, Levenberg–Marquardt) is the global one.
/// Rejected alternatives: output error (integrating the plant over many samples from fitted
/// initial states, with v interpolated) accumulates the error of the hold over a whole segment
/// into residuals of long memory and biases the estimate by many of its standard errors (the
/// former method: 16–43 σ on simulated logs); a statistical correction of it (e.g. a
/// heteroscedasticity-and-autocorrelation-consistent covariance) still treats a deterministic
/// error as noise.
///
/// Error of the estimate.  The fit is linear, f = J p − y, so θ̂_c − θ_c = g_cᵀ P d exactly, d
/// the error of the data (hold error of w, the simulator's integration error, noise),
/// P the projection on the span of J, g_c = J (JᵀJ)⁻¹ e_c, ‖g_c‖ = sqrt((JᵀJ)⁻¹_cc).  The data
/// show only the residual (I − P) d = f.  Hence, by Cauchy–Schwarz,
///     |θ̂_c − θ_c| ≤ sqrt((JᵀJ)⁻¹_cc)·‖P d‖ ≤ κ·sqrt((JᵀJ)⁻¹_cc)·‖f‖   when ‖P d‖ ≤ κ‖(I − P) d‖:
/// whatever the error's shape, the estimate is off by at most its worst alignment with the
/// parameter's direction, provided the fit absorbs at most κ (`alignment_factor`, 1) times the
/// error it leaves.  For an error of random direction ‖P d‖/‖(I − P) d‖ ≈ sqrt(p/(N − p)), so
/// the condition holds with a margin when the residuals have many degrees of freedom per
/// parameter (`min_dof_per_parameter`, 25: that ratio at most 1/5); for white noise it holds
/// with overwhelming probability, so the allowance also bounds noise.  On the tool's own logs
/// (both presets, true θ at θ̂ and 10 % off, record intervals 1 ms to 0.2 s) the measured
/// ratio is at most 0.65.  The interval is θ̂_c ± max(t·se_c, κ·sqrt((JᵀJ)⁻¹_cc)·‖f‖), se_c
/// the Newey–West standard error (Bartlett weights, 4(N/100)^{2/9} lags: the residuals of a
/// one-step fit are correlated over a few samples), t the Student quantile at the level; the
/// second term, which does not shrink with more data because a deterministic error does not
/// average out, is nearly always the larger.  It is deterministic under the stated condition,
/// not a confidence statement.
///
/// Tests of the residuals, before any interval is offered.  The condition fails when the error
/// is a signal resembling the inputs — the log is not of this plant (another A, B or gust), or
/// the samples are too far apart for the hold.  Such an error is slowly varying, while the
/// hold error of a correct model changes from one interval to the next (the chatter of the sgn
/// terms of RISE, curvature of the command): residuals whose energy-weighted lag-1
/// autocorrelation exceeds `max_residual_persistence` (0.8; the tool's own logs stay below
/// 0.6, logs of the other preset's aircraft above 0.88) make the status ModelRejected.  Too
/// few residual degrees of freedom per parameter (above) make it NotIdentifiable: the log
/// cannot bound its model error.  The lag-1 whiteness test (z, p) is reported with them.
///
/// Identifiability is read from the rank of the Jacobian (solvers/least_squares.hpp), never
/// assumed.  θ2 enters only through the constant B·θ2, so with B of rank n < m only n
/// combinations of θ2 are identifiable from any log; θ1_j is identifiable only when v_j varies
/// in a way the other inputs do not reproduce (an array held at a constant voltage is not).
/// The result names every parameter that is not identifiable and the null directions.
///
/// Work.  The log is resolved on a grid of steps of at most min(max_step, step_factor/ρ(A)),
/// at least kMinQuadratureSteps per interval (the gust integral's); a log that needs more than
/// max_steps of them (samples far apart), with or without a gust, is refused before any work,
/// naming the line, as is one whose Jacobian would exceed kMaxJacobianEntries and one over
/// whose gap the plant's exponential leaves double range.
///
/// Remaining assumptions: A, B, g, φ and v at the samples are exact.

#include <array>
#include <cstdint>
#include <string_view>
#include <utility>

#include "analysis/identification/identification.hpp"
#include "model/flight_log.hpp"
#include "model/open_loop_plant.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Whether a parameter group is fitted or held at the scenario's value.
enum class FitChoice { Fit, Hold };
inline constexpr std::array<std::pair<FitChoice, std::string_view>, 2> kFitChoiceNames{
    {{FitChoice::Fit, "fit"}, {FitChoice::Hold, "hold"}}};
constexpr const auto& enum_names(FitChoice) { return kFitChoiceNames; }

/// Steps of the gust integral per sample interval, at least.
inline constexpr int kMinQuadratureSteps = 4;
/// The largest Jacobian (residuals × parameters) a log may need: 2.5e7 doubles, 200 MB, of
/// which the solver and the SVD of the identifiability analysis keep a few copies.
inline constexpr double kMaxJacobianEntries = 2.5e7;

struct FlightIdentificationOptions {
  /// θ2 fitted, or held at the scenario's θ̂2 (e.g. a bench estimate loaded with --config).
  FitChoice theta2 = FitChoice::Fit;
  /// The gust amplitude scale s: held at 1 (the scenario's gust), or fitted.
  FitChoice gust_scale = FitChoice::Hold;
  double level = 0.95;  ///< confidence level of the statistical part, in (0, 1)
  /// Gust integral step h ≤ step_factor/ρ(A), ρ the spectral radius: |hλ| ≤ 0.1 for every
  /// mode, where RK4's local error is about |hλ|⁵/120 ≈ 1e-7 of the state.
  double step_factor = 0.1;
  /// Largest gust integral step, s (the scenario's simulation.step: the log is integrated no
  /// coarser than the simulation that may have made it); 0: step_factor/ρ(A) only.
  double max_step = 0.0;
  /// Budget of grid steps over the whole log (the scenario's simulation.max_steps).
  std::int64_t max_steps = 10'000'000;
  /// κ: the share of the model error the fit may absorb, relative to what it leaves (above).
  double alignment_factor = 1.0;
  /// Fewer residual degrees of freedom per estimated parameter than this: no interval.
  double min_dof_per_parameter = 25.0;
  /// Residuals more persistent than this (energy-weighted lag-1 autocorrelation): ModelRejected.
  double max_residual_persistence = 0.8;
  LeastSquaresOptions solver;

  /// Refuses a field out of its range (InputError naming it); identify_flight also checks the
  /// options against its scenario and log.
  void validate() const;
};

/// Identifies θ1 (and θ2, s as chosen) from a log of the scenario's plant.  The initial values
/// (and the held ones) are the scenario's θ̂ and s = 1.  Throws InputError for invalid options,
/// for a log whose columns do not fit the scenario and for one that needs more work than the
/// budgets allow (naming the line).
IdentificationResult identify_flight(const Scenario& scenario, const FlightLog& log,
                                     const FlightIdentificationOptions& options = {});

/// The exact discretization of ẋ = A x + B u over an interval of length dt with u linear in
/// time (model/open_loop_plant.hpp), from the exponential of [[A, B, 0], [0, 0, I/dt], [0, 0, 0]]·dt.
SampledPlant sampled_plant(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt);

}  // namespace sjacert
