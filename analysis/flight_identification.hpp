#pragma once
/// Flight-log identification of the SJA parameters θ1*, θ2* (and optionally a scale s of the
/// gust amplitude) by output error.
///
/// Model: the plant (1) with the SJA model (2) and the gust (4) of the scenario,
///     ẋ = A x + B u(t) + s·g·φ(t),   u_i(t) = θ2_i − θ1_i / v_i(t),
/// driven by the recorded voltages v(t) (linear between samples), integrated inside the cost
/// (model/open_loop_plant.hpp, RK4 with `substeps` steps per sample interval) and compared with
/// the recorded state at every sample: f_k = x̂(t_k) − x_k.  Ceres differentiates the whole
/// integration with Jets, so the sensitivities are exact for the discretized model.
///
/// Why output error rather than equation error: equation error needs ẋ from the samples, and
/// the fast poles of a rate plant have time constants of the order of the record interval
/// (below it for bantam), so difference quotients of x are dominated by truncation error and
/// smoothing them biases the estimate; output error needs x only, takes the noise of x as it
/// is (white noise on x gives an unbiased, efficient fit) and uses the plant's own dynamics to
/// interpolate.  Its price is the integration inside the cost, cheap for n states.
///
/// Why segments: the open-loop plant may be unstable (bantam's is; the controller that keeps it
/// stable in flight is not part of this model), and one prediction over a whole log would
/// amplify every model and interpolation error by e^{λ_max T}.  The log is cut into segments,
/// each with its own initial state as a nuisance parameter (n per segment), short enough that
/// the fastest-growing open-loop mode grows by at most `segment_growth_limit` over one.
///
/// Identifiability is read from the rank of the Jacobian (solvers/least_squares.hpp), never
/// assumed.  θ2 enters only through the constant B·θ2, so with B of rank n < m only n
/// combinations of θ2 are identifiable from any log; θ1_j is identifiable only when v_j varies
/// in a way the other inputs do not reproduce (an array held at a constant voltage is not).
/// The result names every parameter that is not identifiable and the null directions.
///
/// Assumptions of the intervals: the model is exact (A, B, g, φ known; the linear interpolation
/// of v is exact), the errors of x are independent, zero-mean and Gaussian with one common
/// variance for all states and samples, v is exact.  Colored errors (unmodelled dynamics) make
/// the intervals too narrow.

#include <array>
#include <string_view>
#include <utility>

#include "analysis/identification.hpp"
#include "model/flight_log.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Whether a parameter group is fitted or held at the scenario's value.
enum class FitChoice { Fit, Hold };
inline constexpr std::array<std::pair<FitChoice, std::string_view>, 2> kFitChoiceNames{
    {{FitChoice::Fit, "fit"}, {FitChoice::Hold, "hold"}}};
constexpr const auto& enum_names(FitChoice) { return kFitChoiceNames; }

struct FlightIdentificationOptions {
  /// θ2 fitted, or held at the scenario's θ̂2 (e.g. a bench estimate loaded with --config).
  FitChoice theta2 = FitChoice::Fit;
  /// The gust amplitude scale s: held at 1 (the scenario's gust), or fitted.
  FitChoice gust_scale = FitChoice::Hold;
  double level = 0.95;  ///< confidence level of the intervals, in (0, 1)
  /// Segment length, s; 0: derived from segment_growth_limit (the whole log for a stable plant).
  double segment_duration = 0.0;
  /// Largest growth e^{λ_max T} of the open-loop plant over one segment when the duration is
  /// derived: an error at a segment's start at most doubles by its end.
  double segment_growth_limit = 2.0;
  /// RK4 step h ≤ step_factor/ρ(A), ρ the spectral radius: |hλ| ≤ 0.1 for every mode, where
  /// the local error of RK4 is about |hλ|⁵/120 ≈ 1e-7 of the state.
  double step_factor = 0.1;
  LeastSquaresOptions solver;
};

/// Identifies θ1 (and θ2, s as chosen) from a log of the scenario's plant.  The initial values
/// (and the held ones) are the scenario's θ̂ and s = 1.  Throws InputError for invalid options
/// and for a log whose columns do not fit the scenario.
IdentificationResult identify_flight(const Scenario& scenario, const FlightLog& log,
                                     const FlightIdentificationOptions& options = {});

}  // namespace sjacert
