#pragma once
/// Bench identification of the SJA parameters: model (2), u = θ2 − θ1/v, one (θ1, θ2) per
/// array, fitted by Ceres with one residual block per sample.
///
/// Method, per array j (the arrays share nothing, so each is its own least-squares problem):
///  1. an initial fit without robust loss, f_i = √w_i (u_i − θ2 + θ1/v_i), bounds θ1, θ2 ≥ 0;
///  2. with a robust loss, its scale a defaults to c·σ̂, where σ̂ = 1.4826·MAD of the initial
///     fit's residuals f_i (MAD about their median; 1.4826 makes it consistent for the standard
///     deviation of Gaussian errors, and it ignores up to half of the samples as outliers) and
///     c is the loss's 95 %-efficiency constant at the Gaussian (Huber 1.345, Cauchy 2.3849),
///     so that clean data lose 5 % efficiency and no more; then the robust fit from the initial
///     estimate, σ̂ re-estimated from the robust fit's residuals and the fit repeated until σ̂
///     changes by less than 1 % (at most 10 fits; the scale iteration of an M-estimator with a
///     MAD scale, since the initial fit's MAD is inflated by the bias outliers give it);
///  3. covariance C = σ̂²·(JᵀJ)⁻¹ (ceres::Covariance, J the unweighted-by-loss Jacobian), with
///       no loss:     σ̂² = Σ f_i² / (N − 2), exact for Gaussian errors (the model is linear in θ);
///       robust loss: Huber's (1981) M-estimator variance σ̂² = K²·[Σψ_i²/(N − 2)] / [mean ψ'_i]²,
///                    ψ = ρ'(f²)·f, ψ' = ρ'(f²) + 2ρ''(f²)·f², K = 1 + (2/N)·var(ψ')/mean(ψ')²
///                    (asymptotic);
///  4. standard errors sqrt(C_kk), correlation C_12/sqrt(C_11 C_22), and the interval
///     θ̂ ± t_{(1+L)/2, N−2}·se (Student t with the residual degrees of freedom).
/// Errors in variables (variance_ratio κ = σ_v²/σ_u² > 0): each sample gets its true voltage
/// v*_i as an extra parameter and a second residual (v_i − v*_i)/√κ (orthogonal distance
/// regression in the metric of κ); the degrees of freedom are still N − 2 (2N residuals, N + 2
/// parameters) and the interval is asymptotic.
/// Identifiability: the rank of J (solvers/least_squares.hpp); an array whose samples all share
/// one voltage determines only θ2 − θ1/v, and is reported so.
/// Outliers: the samples whose robust weight ρ'(f²) is below `outlier_weight`.
/// Lack of fit: the residual signs of each array, ordered by v (samples at one voltage by their
/// mean), are tested for too few runs (Wald–Wolfowitz, exact; solvers/residual_whiteness.hpp).  Data that the curve (2) does not
/// describe (another law u(v), a drift with the voltage) leave residuals of one sign over whole
/// ranges of v, and the intervals, which assume the curve, would not cover the truth; an array
/// whose runs test rejects at `runs_level` makes the status ModelRejected (no interval is
/// valid).  Signs only, so outliers and the robust loss do not disturb it; six arrays at 1e-3
/// each refuse clean data with probability below 0.6 %.

#include "analysis/identification/identification.hpp"
#include "model/bench_data.hpp"

namespace sjacert {

struct BenchIdentificationOptions {
  RobustLoss loss = RobustLoss::None;
  /// Scale a of the robust loss (deg, in units of √w·u); 0: estimated from the data (above).
  double loss_scale = 0.0;
  double level = 0.95;  ///< confidence level of the intervals, in (0, 1)
  /// κ = σ_v²/σ_u² of errors in variables; 0: v is exact (the classical fit).
  double variance_ratio = 0.0;
  /// A sample is an outlier when its robust weight ρ'(f²) is below this: Huber then flags
  /// |f| > 2a, Cauchy |f| > a (about 0.7 % and 1.7 % of clean Gaussian samples).
  double outlier_weight = 0.5;
  /// Level of the runs test of each array (p-value below it: the curve (2) does not fit).
  double runs_level = 1e-3;
  LeastSquaresOptions solver;

  /// Throws InputError naming the field (level, loss_scale, variance_ratio, outlier_weight,
  /// runs_level, or the solver's options).
  void validate() const;
};

/// Identifies (θ1, θ2) of every array of `data`.  Throws InputError for invalid options
/// (naming the command-line option); solver and identifiability outcomes are statuses.
IdentificationResult identify_bench(const BenchData& data, const BenchIdentificationOptions& options = {});

/// The 95 %-efficiency tuning constant c of a loss (1.345 Huber, 2.3849 Cauchy; 0 for none).
double robust_tuning_constant(RobustLoss loss);

/// 1.4826·median(|r_i − median(r)|): a robust estimate of the standard deviation.
double robust_sigma(std::vector<double> residuals);

}  // namespace sjacert
