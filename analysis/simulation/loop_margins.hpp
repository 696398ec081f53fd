#pragma once
/// Classical margins of the closed loop's linear part (`sjacert margins`): the loop broken at the
/// plant input u, with the sign term of μ1 removed (β = 0) and the guard (6) inactive.
///
/// With θ* = (θ1*, θ2*) the SJA law and the inverse (5) give u = θ2* − λ∘(θ̂2 − u_d), λ = θ1*/θ̂1:
/// a gain diag(λ) on u_d plus a constant.  With μ0 = −(k_s + I)[e − e(0) + γ∫e] and u_d = K μ0,
/// the loop transfer at the plant input (negative feedback, u = −L u) is
///   L(s) = diag(λ) K (k_s + I) (1 + γ/s) (sI − A)⁻¹ B     (m × m),
/// and the closed loop is stable when [A − BΛKD, −γBΛKD; I, 0] (D = k_s + I) is Hurwitz.
/// Per input channel j (the others closed), the loop is l_j = 1/S_jj − 1 with S = (I + L)⁻¹:
///  - gain margins: the factors g on channel j at which 1 + g·l_j(jω) = 0, the nearest above and
///    below 1 (at the frequencies where l_j crosses the negative real axis);
///  - phase margin: at each gain crossover |l_j| = 1, the phase change of either sign that takes
///    l_j to −1, min(φ, 360° − φ) with φ = 180° + ∠l_j ∈ (0°, 360°]; the smallest;
///  - delay margin: the smallest φ/ω_c (rad over rad/s) over the gain crossovers (a delay only
///    lags);
///  - disk margin: α_j = 1/max_ω |S_jj − ½|, the grid's maximum refined by a golden-section
///    search (balanced disk: gains in [(2 − α)/(2 + α),
///    (2 + α)/(2 − α)] and phases up to ±2·atan(α/2) together);
/// and the multivariable disk margin 1/max_ω σ_max(S − ½I) (every channel perturbed at once).
/// Computed on a log-spaced frequency grid, every crossover refined by bisection: numerical, not
/// interval-verified; and the sign term's chattering and the guard are outside it.

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

struct ChannelMargins {
  double gain_margin_upper = 0.0;  ///< factor > 1 (+∞: no crossing of the negative real axis)
  double gain_margin_lower = 0.0;  ///< factor < 1 (0: none)
  double phase_margin = 0.0;       ///< degrees (+∞: no gain crossover)
  double phase_crossover = 0.0;    ///< rad/s of the binding gain crossover (NaN: none)
  double delay_margin = 0.0;       ///< s (+∞: no gain crossover)
  double disk_margin = 0.0;        ///< α_j
};

struct MarginPoint {
  std::string name;        ///< "theta_hat", "corner 3", ...
  Eigen::VectorXd lambda;  ///< θ1*/θ̂1 per array
  bool stable = false;     ///< the closed loop's linear part is Hurwitz (else no margin is defined)
  double spectral_abscissa = 0.0;  ///< max Re of its eigenvalues
  std::vector<ChannelMargins> channels;
  double disk_margin = 0.0;        ///< multivariable (all channels at once)
};

struct LoopMarginsOptions {
  int frequencies = 2000;        ///< grid points, log-spaced
  int max_corners = 1024;        ///< the corners of the θ1 box searched when 2^m is at most this
  int threads = 0;               ///< workers over the points (0: every core); the result does not depend on it
  void validate() const;
};

struct LoopMarginsResult {
  std::vector<MarginPoint> points;  ///< θ̂ first, then the corners of the box
  bool corners_all = false;         ///< every corner of the box (else the two uniform ones)
  double omega_min = 0.0, omega_max = 0.0;
  /// Worst over the points and channels (the stable points; a point that is unstable is a
  /// failure of its own).
  double gain_margin_upper = 0.0, gain_margin_lower = 0.0, phase_margin = 0.0, delay_margin = 0.0,
         disk_margin = 0.0;
  int unstable_points = 0;
  std::string guarantee;
  std::string message;
};

/// The loop transfer at the plant input at s = jω and θ1* = λ∘θ̂1.
Eigen::MatrixXcd loop_transfer(const Scenario& scenario, const Eigen::VectorXd& lambda, double omega);
/// The closed loop's linear part [x; ∫e] with channel gains g on u (g = 1: the loop itself).
Eigen::MatrixXd closed_loop_matrix(const Scenario& scenario, const Eigen::VectorXd& lambda,
                                   const Eigen::VectorXd& channel_gain);
/// The margins at one λ.
MarginPoint margins_at(const Scenario& scenario, const Eigen::VectorXd& lambda, const LoopMarginsOptions& options);
/// The margins at θ̂ and at the corners of the θ1 box.
LoopMarginsResult loop_margins(const Scenario& scenario, const LoopMarginsOptions& options = {});

}  // namespace sjacert
