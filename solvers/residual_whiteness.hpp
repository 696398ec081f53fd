#pragma once
/// Tests of the independence of fit residuals: whether the errors a least-squares fit leaves
/// behave like the independent noise its confidence intervals assume, or carry structure
/// (model error) that the intervals do not account for.
///
/// Lag-1 autocorrelation test (for residuals in time order, e.g. a flight log).  Over one or
/// more series r_1..r_N (each contiguous; pairs never straddle two series)
///     S = Σ r_k r_{k+1},   z = S / sqrt(Σ (r_k r_{k+1})²),   ρ̂1 = S / Σ r_k².
/// For independent, zero-mean errors the products r_k r_{k+1} are uncorrelated with mean 0
/// (a martingale difference sequence), so z → N(0, 1) as the number of pairs grows, whatever
/// the (possibly unequal) variances of the r_k: the self-normalized form needs no common σ,
/// so series of different scales (the states of a plant) may be pooled.  Two-sided p-value
/// 2(1 − Φ(|z|)).  Residuals of a fit are (I − P)ε rather than ε; with p parameters the
/// difference shifts E S by O(p/N) of its spread, negligible for the N ≫ p of a log.
///
/// Runs test (Wald and Wolfowitz 1940; for residuals ordered by a regressor, e.g. bench samples
/// by voltage).  R = number of runs of equal sign among the nonzero residuals; given n₊ positive
/// and n₋ negative ones, under independence (exchangeability) every order is equally likely and
///     P(R = 2s)     = 2·C(n₊−1, s−1)·C(n₋−1, s−1) / C(N, n₊),
///     P(R = 2s + 1) = [C(n₊−1, s)·C(n₋−1, s−1) + C(n₊−1, s−1)·C(n₋−1, s)] / C(N, n₊).
/// A model that misses a curvature leaves residuals of one sign over whole ranges of the
/// regressor, hence too few runs: the one-sided p-value P(R ≤ R_obs) is exact (summed from the
/// distribution above in logarithms), for any N, and needs no Gaussian assumption (signs only,
/// so an outlier counts as one sign).

#include <vector>

#include <Eigen/Dense>

namespace sjacert {

struct Lag1AutocorrelationTest {
  double correlation = 0.0;  ///< ρ̂1 = S / Σ r²; about ±1/√N for independent errors
  double z = 0.0;            ///< S / sqrt(Σ (r_k r_{k+1})²), N(0, 1) for independent errors
  double p_value = 1.0;      ///< two-sided, 2(1 − Φ(|z|))
  long long pairs = 0;       ///< adjacent pairs within the series
};

/// The lag-1 test over `series` (each one contiguous run of residuals; fewer than two values
/// contribute no pair).  With no pair, or all products zero, z = 0 and p = 1.
Lag1AutocorrelationTest lag1_autocorrelation_test(const std::vector<Eigen::VectorXd>& series);

/// The |z| at which the two-sided p-value of the lag-1 test equals `level` (0 < level < 1):
/// Φ⁻¹(1 − level/2), e.g. 3.29 for 1e-3.
double lag1_critical_z(double level);

struct RunsTest {
  int runs = 0;           ///< R, runs of equal sign among the nonzero residuals
  int positive = 0;       ///< n₊
  int negative = 0;       ///< n₋
  double expected = 0.0;  ///< E R = 1 + 2 n₊ n₋ / N
  double p_value = 1.0;   ///< P(R ≤ R_obs) under independence (exact); 1 when n₊ or n₋ is 0
};

/// The runs test of `ordered` (the residuals in the order of the regressor; zeros are left out).
RunsTest runs_test(const std::vector<double>& ordered);

}  // namespace sjacert
