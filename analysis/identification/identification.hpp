#pragma once
/// The result of an SJA parameter identification (bench, analysis/identification/bench_identification.hpp, or
/// flight log, analysis/identification/flight_identification.hpp): estimates of θ1, θ2 per array with their
/// guarantee.
///
/// Guarantee of the numbers.  The estimates are *optimized* (a local least-squares minimum,
/// Levenberg–Marquardt).  Standard errors and intervals are *statistical*: the confidence
/// interval θ̂ ± t_{(1+L)/2, ν}·se covers the true θ with probability L when the model holds
/// and the errors are independent, zero-mean Gaussian with the assumed relative variances; for
/// a model linear in θ (bench data with v exact and no robust loss) this is exact, otherwise
/// asymptotic.  A flight log, whose errors are mostly the log's own model error (v is only
/// known at the samples), widens the half-width to a deterministic allowance for it
/// (ParameterEstimate::model_error).  The residuals are tested for the structure each method
/// assumes (solvers/residual_whiteness.hpp); a fit whose residuals reject its model has status
/// ModelRejected and no interval is offered as valid.  The assumptions of each method are
/// listed on its options.

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "solvers/least_squares.hpp"
#include "solvers/residual_whiteness.hpp"

namespace sjacert {

/// What the data say about one parameter.
enum class ParameterStatus {
  Estimated,        ///< identifiable; standard error and interval valid
  NotIdentifiable,  ///< the data do not determine it (a null direction of the Jacobian)
  Held,             ///< not estimated: held at the scenario's value
  AtBound,          ///< the estimate sits on its bound θ ≥ 0: the interval is not valid
};
inline constexpr std::array<std::pair<ParameterStatus, std::string_view>, 4> kParameterStatusNames{
    {{ParameterStatus::Estimated, "estimated"},
     {ParameterStatus::NotIdentifiable, "not_identifiable"},
     {ParameterStatus::Held, "held"},
     {ParameterStatus::AtBound, "at_bound"}}};
constexpr const auto& enum_names(ParameterStatus) { return kParameterStatusNames; }

struct ConfidenceInterval {
  double lower = std::numeric_limits<double>::quiet_NaN();
  double upper = std::numeric_limits<double>::quiet_NaN();
  bool contains(double x) const { return lower <= x && x <= upper; }
};

struct ParameterEstimate {
  double value = std::numeric_limits<double>::quiet_NaN();
  /// sqrt of the diagonal of the covariance scaled by the residual variance; NaN unless Estimated.
  double std_error = std::numeric_limits<double>::quiet_NaN();
  /// value ± max(t·std_error, model_error) at the result's level; NaN unless Estimated
  ConfidenceInterval interval;
  /// Flight log: the allowance for model error in the half-width, κ·sqrt((JᵀJ)⁻¹_cc)·‖f‖
  /// (analysis/identification/flight_identification.hpp); 0 for bench data, NaN unless Estimated.
  double model_error = std::numeric_limits<double>::quiet_NaN();
  ParameterStatus status = ParameterStatus::NotIdentifiable;
};

struct ArrayEstimate {
  int index = 0;  ///< 1-based array index
  ParameterEstimate theta1, theta2;
  double correlation = std::numeric_limits<double>::quiet_NaN();  ///< of θ̂1 and θ̂2
  // Bench only (zero or NaN for a flight log, where the statistics are those of the result):
  int samples = 0;
  int dof = 0;                 ///< residual degrees of freedom, samples − 2
  double t_quantile = std::numeric_limits<double>::quiet_NaN();  ///< t_{(1+L)/2, dof}
  double sigma = std::numeric_limits<double>::quiet_NaN();       ///< residual standard deviation, deg
  double rms_residual = std::numeric_limits<double>::quiet_NaN();  ///< sqrt(mean (u − û)²), deg
  double loss_scale = std::numeric_limits<double>::quiet_NaN();    ///< a of the robust loss, deg
  std::vector<int> outlier_samples;  ///< indices (into the array's data) of the down-weighted samples
  std::vector<int> outlier_lines;    ///< their CSV lines (0 for generated data)
  std::vector<double> robust_weights;  ///< ρ'(s) per sample, in the order of the data
  /// Runs test of the residual signs in the order of v (solvers/residual_whiteness.hpp): too
  /// few runs mean the curve (2) misses the data's shape.
  RunsTest residual_runs;
  LeastSquaresSummary solver;
};

/// A direction in (θ1, θ2, gust scale) along which the data do not determine the parameters,
/// in relative units (δθ_j/θ̂_j; δs for the gust scale), unit length.
struct NullDirection {
  Eigen::VectorXd theta1, theta2;
  double gust_scale = 0.0;
};

enum class IdentificationMethod { Bench, BenchErrorsInVariables, FlightPredictionError };
inline constexpr std::array<std::pair<IdentificationMethod, std::string_view>, 3> kIdentificationMethodNames{
    {{IdentificationMethod::Bench, "bench"},
     {IdentificationMethod::BenchErrorsInVariables, "bench_errors_in_variables"},
     {IdentificationMethod::FlightPredictionError, "flight_prediction_error"}}};
constexpr const auto& enum_names(IdentificationMethod) { return kIdentificationMethodNames; }

/// Identified: every fitted parameter has an interval and the residuals do not reject the
/// model.  ModelRejected: the residuals contradict the model the intervals rest on (structure
/// the method cannot attribute to noise or bound as hold error); no box is formed from it.
enum class IdentificationStatus { Identified, NotIdentifiable, SolverFailed, ModelRejected };
inline constexpr std::array<std::pair<IdentificationStatus, std::string_view>, 4> kIdentificationStatusNames{
    {{IdentificationStatus::Identified, "identified"},
     {IdentificationStatus::NotIdentifiable, "not_identifiable"},
     {IdentificationStatus::SolverFailed, "solver_failed"},
     {IdentificationStatus::ModelRejected, "model_rejected"}}};
constexpr const auto& enum_names(IdentificationStatus) { return kIdentificationStatusNames; }

struct IdentificationResult {
  IdentificationMethod method = IdentificationMethod::Bench;
  IdentificationStatus status = IdentificationStatus::SolverFailed;
  std::string message;   ///< one line: what was identified, or what was not and why
  std::string source;    ///< the data file
  double level = 0.95;   ///< confidence level of the intervals
  RobustLoss loss = RobustLoss::None;
  double variance_ratio = 0.0;  ///< σ_v²/σ_u² of errors in variables (0: v exact)
  std::vector<ArrayEstimate> arrays;
  std::optional<ParameterEstimate> gust_scale;  ///< flight log, when fitted or held
  double rms_residual = std::numeric_limits<double>::quiet_NaN();  ///< over every residual
  int residuals = 0;        ///< scalar residuals
  int free_parameters = 0;  ///< estimated coordinates (including nuisance parameters)
  int rank = 0;             ///< rank of the Jacobian at the solution
  std::vector<NullDirection> null_space;  ///< non-identifiable directions of (θ1, θ2, s)
  std::string covariance;   ///< how the covariance was obtained (ceres::Covariance, rank)
  LeastSquaresSummary solver;  ///< bench: the worst termination and the total over the arrays

  // Flight log only: the fit's own statistics and the prediction for figures.
  int dof = 0;                 ///< residuals − rank
  double sigma = std::numeric_limits<double>::quiet_NaN();   ///< residual standard deviation
  double t_quantile = std::numeric_limits<double>::quiet_NaN();
  /// Lag-1 autocorrelation ρ1 of the residuals (per state, pooled; energy-weighted): about 0
  /// (± 1/√samples) for white errors, near 1 for a slowly varying error the model misses;
  /// and its test (solvers/residual_whiteness.hpp).
  double residual_lag1_correlation = std::numeric_limits<double>::quiet_NaN();
  Lag1AutocorrelationTest whiteness;
  int hac_bandwidth = 0;       ///< lags of the Newey–West covariance of the standard errors
  /// ‖residuals‖, the scale of the model-error allowance (ParameterEstimate::model_error).
  double residual_norm = std::numeric_limits<double>::quiet_NaN();
  double record_interval = std::numeric_limits<double>::quiet_NaN();  ///< largest sample interval, s
  double quadrature_step = std::numeric_limits<double>::quiet_NaN();  ///< largest step of the gust integral, s
  long long quadrature_steps = 0;  ///< steps of that integral over the whole log
  Eigen::VectorXd t;           ///< sample times
  Eigen::MatrixXd x_measured;  ///< K×n
  Eigen::MatrixXd x_model;     ///< K×n, the one-step prediction with the estimates (row 0: recorded)

  bool identifiable() const { return status == IdentificationStatus::Identified; }
};

}  // namespace sjacert
