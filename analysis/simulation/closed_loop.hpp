#pragma once
/// The closed loop of (1), (2), (5), (6), (15), (16) in the implementable form of
/// docs/paper-notes.md §2, as an ODE in y = [x; x_m; ∫e dt; μ1] (4n states).
///
/// μ0 needs no ė: integrating μ0' = −(k_s + I) r with r = ė + γe gives
/// μ0(t) = −(k_s + I)[e(t) − e(0) + γ ∫₀ᵗ e dτ].  The plant uses the full SJA model (2) with
/// the true parameters; the controller sees only the estimates.

#include <limits>

#include <Eigen/Dense>

#include "model/scenario.hpp"
#include "solvers/ode.hpp"

namespace sjacert {

/// Controller and plant signals at one instant.
struct ClosedLoopSignals {
  Eigen::VectorXd e;     ///< tracking error x − x_m (n)
  Eigen::VectorXd u_d;   ///< auxiliary control after the guard (6) (m)
  Eigen::VectorXd v;     ///< voltage signal of the robust inverse (5) (m)
  Eigen::VectorXd u;     ///< virtual deflection of the true SJA model (2), deg (m)
  Eigen::VectorXd f;     ///< gust disturbance (n)
  Eigen::Array<bool, Eigen::Dynamic, 1> clipped;  ///< guard active per array (m)
};

/// Constant closed-loop model for one true parameter point plus its evaluation workspace.
/// One instance per thread: derivative() writes the signals of the evaluated state.
class ClosedLoop final : public OdeSystem {
 public:
  ClosedLoop(const Scenario& scenario, const SjaParameters& theta_true);

  int n() const { return n_; }
  int m() const { return m_; }
  /// Size of the ODE state, 4n.
  Eigen::Index state_size() const { return 4 * n_; }
  /// The initial ODE state [x0; x_m0; 0; 0].
  Eigen::VectorXd initial_state() const;

  void derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dydt) override;

  /// Signals of the last derivative() call.
  const ClosedLoopSignals& signals() const { return signals_; }

  /// The two halves of derivative(), for the sampled-data loop (analysis/simulation/sampled_data):
  /// control() evaluates (15), (6), (5) and the true SJA model (2) from x, x_m (n each) and the
  /// controller states ∫e, μ1 (n each), writing signals() e, u_d, v, u and clipped;
  /// plant() evaluates (1) and (7) at t with the deflections u (m), writing signals() f.
  void control(const double* x, const double* xm, const double* int_e, const double* mu1);
  void plant(double t, const double* x, const double* xm, const double* u, double* dx, double* dxm);
  /// +1 for the convergent sign of μ1' (16), −1 for the paper's.
  double mu1_sign() const { return mu1_sign_; }

 private:
  const Scenario& scenario_;
  int n_, m_;
  Eigen::MatrixXd K_;
  Eigen::VectorXd ks_plus_one_;
  Eigen::VectorXd lambda_;  // θ1*/θ̂1 per array
  Eigen::VectorXd theta2_true_;
  Eigen::VectorXd e0_;
  double mu1_sign_;
  // workspace
  ClosedLoopSignals signals_;
  Eigen::VectorXd mu_;  // μ0 − μ1 (n)
  double cached_t_ = std::numeric_limits<double>::quiet_NaN();
  double cached_delta_ = 0.0, cached_gust_ = 0.0;
};

}  // namespace sjacert
