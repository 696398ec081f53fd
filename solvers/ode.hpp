#pragma once
/// Explicit Runge–Kutta integrators: classical RK4 (fixed step, order 4) and Dormand–Prince
/// 5(4) (adaptive, local extrapolation).  Both work on preallocated workspaces: stepping
/// never allocates once the stepper is constructed for a dimension.

#include <Eigen/Dense>

namespace sjacert {

/// y' = f(t, y).  `dydt` is sized like y on entry; implementations must not resize it.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual void derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dydt) = 0;
};

/// Classical fourth-order Runge–Kutta.
class Rk4Stepper {
 public:
  explicit Rk4Stepper(Eigen::Index dimension);

  /// Advances y from t to t + h.  `k1` must hold f(t, y) (the caller usually has it already,
  /// because it evaluates the system at each step for its outputs).
  void step(OdeSystem& system, double t, double h, const Eigen::VectorXd& k1, Eigen::VectorXd& y);

 private:
  Eigen::VectorXd k2_, k3_, k4_, stage_;
};

struct AdaptiveStepOptions {
  double abs_tol = 1e-8;
  double rel_tol = 1e-6;
  double min_step = 1e-10;  ///< below this the step is accepted anyway and reported as forced
  double safety = 0.9;      ///< the usual safety factor on the optimal step
  double min_factor = 0.2;  ///< limits on the step-size change per attempt
  double max_factor = 5.0;

  /// Throws std::invalid_argument naming the first field out of its range.
  void validate() const;
};

struct AdaptiveStepOutcome {
  double h_taken = 0.0;   ///< the step actually taken
  double h_next = 0.0;    ///< proposed size of the next step
  int rejected = 0;       ///< rejected attempts before acceptance
  bool forced = false;    ///< accepted at min_step although the error test failed
  double error_norm = 0;  ///< scaled RMS error estimate of the accepted step (≤ 1 unless forced)
};

/// Dormand–Prince 5(4) with the scaled RMS error norm of Hairer–Nørsett–Wanner
/// (sc_i = abs_tol + rel_tol·max(|y_i|, |y_new_i|)).
class DormandPrince54Stepper {
 public:
  DormandPrince54Stepper(Eigen::Index dimension, AdaptiveStepOptions options);

  /// One accepted step from (t, y) trying h first and never stepping past t_end.
  /// `k1` must hold f(t, y).  On return y holds the solution at t + h_taken.
  AdaptiveStepOutcome step(OdeSystem& system, double t, double h, double t_end,
                           const Eigen::VectorXd& k1, Eigen::VectorXd& y);

  const AdaptiveStepOptions& options() const { return options_; }

 private:
  AdaptiveStepOptions options_;
  Eigen::VectorXd k2_, k3_, k4_, k5_, k6_, k7_, stage_, y5_, err_;
};

}  // namespace sjacert
