#pragma once
/// The complete description of one closed-loop study: plant (1), SJA arrays (2), robust
/// inverse (5) with guard (6), reference model (7), FAR gust (4), gains (16), uncertainty box
/// and simulation settings.  A Scenario is a constant model; nothing in it changes while a
/// simulation runs (the mutable workspace lives in analysis/).

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Dense>

namespace sjacert {

/// Parameters of m SJA arrays, u_i = theta2_i - theta1_i / v_i, eq. (2).
struct SjaParameters {
  Eigen::VectorXd theta1;  ///< volt·deg (Table 1 row θ1; see PAPER-NOTES §5.3 for the units)
  Eigen::VectorXd theta2;  ///< deg
};

/// Reference input δ(t) of the reference model (7).
struct ReferenceInput {
  enum class Kind { Sine, Step, Zero };
  Kind kind = Kind::Sine;
  double amplitude = 1.0;  ///< sine amplitude or step height
  double frequency = 1.0;  ///< rad/s (sine)
  double phase = 0.0;      ///< rad (sine)
  double step_time = 0.0;  ///< s (step)
};

/// Reference model x_m' = A_m x_m + B_m δ(t), eq. (7).
struct ReferenceModel {
  Eigen::MatrixXd A_m;
  Eigen::VectorXd B_m;
  ReferenceInput input;
};

/// FAR discrete 1-cosine gust, eq. (4): f(t) = g (1/V0)(U_ds/2)(1 − cos(π s/H)),
/// s = V0 (t − onset) ∈ [0, 2H], zero elsewhere.
struct Gust {
  bool enabled = false;
  double U_ds = 0.0;   ///< design gust velocity, m/s
  double H = 1.0;      ///< gust gradient distance, m
  double V0 = 1.0;     ///< forward speed, m/s
  double onset = 0.0;  ///< s
  Eigen::VectorXd direction;  ///< g, the gust input vector (n)
};

/// Controller gains of (9) and (16); k_s and β are diagonal, given by their diagonals.
struct Gains {
  Eigen::VectorXd k_s;
  Eigen::VectorXd beta;
  double gamma = 1.0;
};

/// Sign of μ1' in (16): the convergent one (+β sgn e with u_d = K(μ0 − μ1), PAPER-NOTES
/// §5.1) or the one printed in the paper (−β sgn e).
enum class Mu1Sign { Convergent, Paper };

struct ControllerSettings {
  double epsilon_sat = 1.0;  ///< guard margin ε of (6), deg; not the dominance ε of (21)
  Mu1Sign mu1_sign = Mu1Sign::Convergent;
  /// Allocation K (m×n); when absent K = B̂⁺ (Moore–Penrose), eq. (15).
  std::optional<Eigen::MatrixXd> allocation;
};

/// Relative deviation bounds of the true parameters from the estimates, per array:
/// θ_j* / θ̂_j ∈ [1 − d_j, 1 + d_j].
struct Uncertainty {
  Eigen::VectorXd theta1_deviation;
  Eigen::VectorXd theta2_deviation;
};

enum class Integrator { Rk4, DormandPrince54 };

struct SimulationSettings {
  double horizon = 20.0;           ///< s
  Integrator integrator = Integrator::Rk4;
  double step = 1e-3;              ///< s, RK4 step and DP5(4) initial step
  double abs_tol = 1e-8;           ///< DP5(4)
  double rel_tol = 1e-6;           ///< DP5(4)
  double min_step = 1e-7;          ///< s, DP5(4): below this a step is forced (and counted)
  double record_interval = 1e-2;   ///< s between recorded samples of the time series
  double divergence_bound = 1e6;   ///< a state component beyond this counts as divergence
};

/// Monte Carlo settings and the convergence criterion of one case.
struct MonteCarloSettings {
  int cases = 20;
  std::uint64_t seed = 1;
  double tail_fraction = 0.1;        ///< the "tail" is the last fraction of the horizon
  double converged_tolerance = 1e-2; ///< converged iff max ‖e‖ over the tail is below this
};

struct Scenario {
  std::string name;
  std::string description;
  std::string state_units = "state units";  ///< unit of x for labels, e.g. "rad/s"
  std::string source;  ///< file name or "preset:NAME"; used in messages

  Eigen::MatrixXd A;      ///< n×n, eq. (1)
  Eigen::MatrixXd B;      ///< n×m, eq. (1)
  Eigen::MatrixXd B_hat;  ///< n×m estimate used by the allocation (default B)

  SjaParameters theta_hat;   ///< estimates used by the inverse (5)
  SjaParameters theta_true;  ///< true parameters of the simulated plant (default θ̂)

  ReferenceModel reference;
  Gust gust;
  Gains gains;
  ControllerSettings controller;
  Uncertainty uncertainty;

  Eigen::VectorXd x0;   ///< initial plant state
  Eigen::VectorXd xm0;  ///< initial reference state

  SimulationSettings simulation;
  MonteCarloSettings montecarlo;

  int n() const { return static_cast<int>(A.rows()); }
  int m() const { return static_cast<int>(B.cols()); }
};

}  // namespace sjacert
