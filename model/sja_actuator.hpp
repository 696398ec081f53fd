#pragma once
/// The SJA actuator model (2), the robust inverse (5) and the singularity guard (6).

#include <Eigen/Dense>

namespace sjacert {

/// Virtual deflection of one array, eq. (2): u = θ2 − θ1 / v  (v > 0).
///
/// Templated on the scalar types (double, or an automatic-differentiation type for θ with a
/// recorded double v) so that the identification differentiates this very expression.
template <class T, class V>
T sja_deflection(const T& theta1, const T& theta2, const V& v) {
  return theta2 - theta1 / v;
}

/// The command after the guard (6), and whether the guard acted.
struct GuardedCommand {
  double u_d = 0.0;
  bool clipped = false;
};

/// Guard (6): u_d is clipped from above at θ̂2 − ε_sat so that the denominator of (5) stays
/// at least ε_sat.
inline GuardedCommand sja_guard(double u_d, double theta2_hat, double epsilon_sat) {
  const double ceiling = theta2_hat - epsilon_sat;
  const bool clipped = u_d >= ceiling;
  return {clipped ? ceiling : u_d, clipped};
}

/// (2) driven through the robust inverse (5): with v = θ̂1/(θ̂2 − u_d),
/// u = θ2 − θ1/v = θ2 − (θ1/θ̂1)(θ̂2 − u_d) exactly, so no division is needed once
/// λ = θ1/θ̂1 is known.  (The batched kernel, analysis/simulation/batch_kernel_impl.hpp, writes the same
/// expression.)
inline double sja_deflection_through_inverse(double lambda, double theta2, double theta2_hat, double u_d) {
  return theta2 - lambda * (theta2_hat - u_d);
}

/// Robust inverse (5): v = θ̂1 / (θ̂2 − u_d), for a guarded u_d (θ̂2 − u_d ≥ ε_sat > 0).
inline double sja_inverse(double theta1_hat, double theta2_hat, double u_d) {
  return theta1_hat / (theta2_hat - u_d);
}

}  // namespace sjacert
