#pragma once
/// The plant (1) with the SJA model (2) and the gust (4), driven by a recorded voltage signal:
/// the prediction that the flight-log identification fits to the recorded state.
///
///     ẋ = A x + B u(t) + s·g·φ(t),   u_i(t) = θ2_i − θ1_i / v_i(t)   (1), (2), (4)
///
/// Between two recorded samples v is interpolated linearly (first-order hold); the state is
/// integrated with `substeps` classical RK4 steps per sample interval.  Everything is templated
/// on the scalar T of the unknowns (θ1, θ2, the gust scale s and the initial state), so the same
/// code gives the prediction in double and its exact derivatives with an automatic-
/// differentiation type.  A and B are known (double).  Dependency-free: Eigen only.

#include <vector>

#include <Eigen/Dense>

#include "model/sja_actuator.hpp"

namespace sjacert {

/// The recorded data one prediction runs over (one segment of a log).
struct OpenLoopSegment {
  const Eigen::MatrixXd* A = nullptr;  ///< n×n, eq. (1)
  const Eigen::MatrixXd* B = nullptr;  ///< n×m, eq. (1)
  Eigen::VectorXd gust_direction;      ///< g (n); zero when the scenario has no gust
  Eigen::VectorXd t;                   ///< sample times (K), strictly increasing
  Eigen::MatrixXd v;                   ///< recorded voltages (K×m), v > 0
  /// φ(t) of (4) at every RK4 stage time: for interval k and substep j the three values at
  /// τ, τ + h/2, τ + h (row k, columns 3j..3j+2); K−1 rows.
  Eigen::MatrixXd gust_profile;
  int substeps = 1;                    ///< RK4 steps per sample interval
};

namespace detail {

/// ẋ = A x + B u + f, eq. (1), written out for any scalar (no Eigen expression templates, so
/// that mixed double·T products need no scalar traits).
template <class T>
void plant_rhs(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const T* x, const T* u,
               const T* f, T* dx) {
  const Eigen::Index n = A.rows(), m = B.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    T acc = f[i];
    for (Eigen::Index k = 0; k < n; ++k) acc += A(i, k) * x[k];
    for (Eigen::Index j = 0; j < m; ++j) acc += B(i, j) * u[j];
    dx[i] = acc;
  }
}

}  // namespace detail

/// Predicted state at every sample time of the segment, written row by row into `x_out`
/// (K·n values, sample-major); x(t_0) = x0.  `theta1`, `theta2` have m entries, x0 has n.
template <class T>
void predict_open_loop(const OpenLoopSegment& seg, const T* theta1, const T* theta2,
                       const T& gust_scale, const T* x0, T* x_out) {
  const Eigen::MatrixXd& A = *seg.A;
  const Eigen::MatrixXd& B = *seg.B;
  const Eigen::Index n = A.rows(), m = B.cols(), K = seg.t.size();
  std::vector<T> x(x0, x0 + n), xs(n), k1(n), k2(n), k3(n), k4(n), u(m), f(n);
  for (Eigen::Index i = 0; i < n; ++i) x_out[i] = x[i];
  // One stage: u from the interpolated voltage (2), f from the tabulated profile (4).
  auto stage = [&](double alpha, const Eigen::Index k, double phi, const std::vector<T>& state,
                   std::vector<T>& out) {
    for (Eigen::Index j = 0; j < m; ++j) {
      const double vj = (1.0 - alpha) * seg.v(k, j) + alpha * seg.v(k + 1, j);
      u[j] = sja_deflection(theta1[j], theta2[j], vj);
    }
    for (Eigen::Index i = 0; i < n; ++i) f[i] = gust_scale * (seg.gust_direction(i) * phi);
    detail::plant_rhs(A, B, state.data(), u.data(), f.data(), out.data());
  };
  for (Eigen::Index k = 0; k + 1 < K; ++k) {
    const double dt = seg.t(k + 1) - seg.t(k);
    const double h = dt / seg.substeps;
    for (int s = 0; s < seg.substeps; ++s) {
      const double a0 = static_cast<double>(s) / seg.substeps;
      const double am = (s + 0.5) / seg.substeps, a1 = (s + 1.0) / seg.substeps;
      const double phi0 = seg.gust_profile(k, 3 * s), phim = seg.gust_profile(k, 3 * s + 1),
                   phi1 = seg.gust_profile(k, 3 * s + 2);
      stage(a0, k, phi0, x, k1);
      for (Eigen::Index i = 0; i < n; ++i) xs[i] = x[i] + (0.5 * h) * k1[i];
      stage(am, k, phim, xs, k2);
      for (Eigen::Index i = 0; i < n; ++i) xs[i] = x[i] + (0.5 * h) * k2[i];
      stage(am, k, phim, xs, k3);
      for (Eigen::Index i = 0; i < n; ++i) xs[i] = x[i] + h * k3[i];
      stage(a1, k, phi1, xs, k4);
      for (Eigen::Index i = 0; i < n; ++i)
        x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    for (Eigen::Index i = 0; i < n; ++i) x_out[(k + 1) * n + i] = x[i];
  }
}

}  // namespace sjacert
