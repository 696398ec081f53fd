#pragma once
/// The physical description of one closed-loop study: plant (1), SJA arrays (2), robust
/// inverse (5) with guard (6), reference model (7), FAR gust (4), gains (16), the uncertainty
/// box and the initial state.  How a study is run (integrator, step, Monte Carlo counts) is not
/// part of it (model/run_settings.hpp).  A Scenario is a constant model; nothing in it changes
/// while a simulation runs (the mutable workspace lives in analysis/).

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace sjacert {

/// Parameters of m SJA arrays, u_i = theta2_i - theta1_i / v_i, eq. (2).
struct SjaParameters {
  Eigen::VectorXd theta1;  ///< volt·deg (Table 1 row θ1; see docs/paper-notes.md §5.3 for the units)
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
inline constexpr std::array<std::pair<ReferenceInput::Kind, std::string_view>, 3> kReferenceKindNames{
    {{ReferenceInput::Kind::Sine, "sine"}, {ReferenceInput::Kind::Step, "step"}, {ReferenceInput::Kind::Zero, "zero"}}};
constexpr const auto& enum_names(ReferenceInput::Kind) { return kReferenceKindNames; }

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

/// Sign of μ1' in (16): the convergent one (+β sgn e with u_d = K(μ0 − μ1), docs/paper-notes.md §5.1)
/// or the one printed in the paper (−β sgn e).
enum class Mu1Sign { Convergent, Paper };
inline constexpr std::array<std::pair<Mu1Sign, std::string_view>, 2> kMu1SignNames{
    {{Mu1Sign::Convergent, "convergent"}, {Mu1Sign::Paper, "paper"}}};
constexpr const auto& enum_names(Mu1Sign) { return kMu1SignNames; }

struct ControllerSettings {
  double epsilon_sat = 1.0;  ///< guard margin ε of (6), deg; not the dominance ε of (21)
  Mu1Sign mu1_sign = Mu1Sign::Convergent;
  /// Allocation K (m×n); when absent K = B̂⁺ (Moore–Penrose), eq. (15).
  std::optional<Eigen::MatrixXd> allocation;
  /// The state order in which the certificate is stated (model/state_order.hpp): analysis
  /// state i is state order[i], a permutation of 0..n−1; absent: the identity.  It changes
  /// the S·T factorization (20) and everything computed from it, not the controller.
  std::optional<std::vector<int>> state_order;
  /// Sampled-data implementation (analysis/simulation/sampled_data.hpp): the controller samples
  /// x and x_m every sample_period seconds and holds its command (zero-order hold); the command
  /// reaches the arrays `delay` seconds after its sample.  Both 0: the continuous controller.
  /// A delay with sample_period = 0 runs the controller at every integration step.
  double sample_period = 0.0;  ///< s
  double delay = 0.0;          ///< s
  bool sampled() const { return sample_period > 0.0 || delay > 0.0; }
};

/// Relative bounds of a ratio r_j = θ_j*/θ̂_j per array: r_j ∈ [1 − minus_j, 1 + plus_j]
/// (0 ≤ minus_j < 1 keeps θ* positive; plus_j ≥ 0).
struct RelativeBounds {
  Eigen::VectorXd minus;
  Eigen::VectorXd plus;

  /// The symmetric bounds ±d.
  static RelativeBounds symmetric(const Eigen::VectorXd& d) { return {d, d}; }
  bool is_symmetric() const { return minus == plus; }
  /// max_j max(minus_j, plus_j): the largest relative deviation in the box (0 when empty).
  double max_deviation() const {
    return minus.size() == 0 ? 0.0 : std::max(minus.maxCoeff(), plus.maxCoeff());
  }
};

/// The uncertainty box Θ of the true SJA parameters around the estimates.
struct Uncertainty {
  RelativeBounds theta1;  ///< θ1*/θ̂1 (enters Ω = B·diag(λ))
  RelativeBounds theta2;  ///< θ2*/θ̂2 (enters only the constant offset and the guard)
  /// Where the box came from (e.g. an identification and its confidence level); empty when it
  /// was written in the configuration by hand.
  std::string source;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string state_units = "state units";  ///< unit of x for labels, e.g. "rad/s"
  std::string source;  ///< file name(s) or "preset:NAME"; used in messages
  /// Known caveats of the source data and what the configuration does about each (e.g. a
  /// suspected misprint kept as printed); every report repeats them.
  std::vector<std::string> notes;

  Eigen::MatrixXd A;      ///< n×n, eq. (1)
  Eigen::MatrixXd B;      ///< n×m, eq. (1)
  Eigen::MatrixXd B_hat;  ///< n×m estimate used by the allocation (default B)

  SjaParameters theta_hat;   ///< estimates used by the inverse (5)
  SjaParameters theta_true;  ///< true parameters of the simulated plant (default θ̂)
  /// The physical limits of each array (sja.u_limit, sja.v_limit): |u_i| ≤ u_limit_i (deg) and
  /// v_i ≤ v_limit_i (V).  Empty: not set, and no simulation is checked against it.
  Eigen::VectorXd u_limit, v_limit;

  ReferenceModel reference;
  Gust gust;
  Gains gains;
  ControllerSettings controller;
  Uncertainty uncertainty;

  Eigen::VectorXd x0;   ///< initial plant state
  Eigen::VectorXd xm0;  ///< initial reference state

  int n() const { return static_cast<int>(A.rows()); }
  int m() const { return static_cast<int>(B.cols()); }
};

}  // namespace sjacert
