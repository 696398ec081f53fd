#pragma once
/// The plant (1) with the SJA model (2) and the gust (4), driven by a recorded voltage signal,
/// as a discrete model of the record itself: the one-step prediction that the flight-log
/// identification fits to the recorded state.
///
///     ẋ = A x + B u(t) + s·g·φ(t),   u_i(t) = θ2_i − θ1_i·w_i(t),   w = 1/v   (1), (2), (4)
///
/// Between two samples t_k, t_{k+1} (Δ = t_{k+1} − t_k) w is taken linear (first-order hold),
/// so u is linear in time and the plant has the exact discrete form
///     x_{k+1} = Φ x_k + Γ0 u_k + Γ1 (u_{k+1} − u_k) + s·p_k,
///     Φ = e^{AΔ},  Γ0 = ∫₀^Δ e^{A(Δ−τ)} B dτ,  Γ1 = ∫₀^Δ e^{A(Δ−τ)} B (τ/Δ) dτ,
///     p_k = ∫₀^Δ e^{A(Δ−τ)} g φ(t_k + τ) dτ,
/// whose matrices the caller supplies (analysis/identification/flight_identification.cpp computes them).  The
/// prediction of x_{k+1} starts from the *recorded* x_k, so no integration step and no error
/// carried over from earlier intervals enter it: its only error is the hold (w between the
/// samples).  It is templated on the scalar T of the unknowns (θ1, θ2, s), so the same code
/// gives the prediction in double and its exact derivatives with an automatic-differentiation
/// type.  Dependency-free: Eigen only.

#include <vector>

#include <Eigen/Dense>

namespace sjacert {

/// The discrete plant over one sample interval of length Δ.
struct SampledPlant {
  Eigen::MatrixXd Phi;     ///< e^{AΔ} (n×n)
  Eigen::MatrixXd Gamma0;  ///< ∫₀^Δ e^{A(Δ−τ)} B dτ (n×m)
  Eigen::MatrixXd Gamma1;  ///< ∫₀^Δ e^{A(Δ−τ)} B τ/Δ dτ (n×m)
};

/// A log prepared for the one-step prediction: K samples, K − 1 intervals.
struct SampledLog {
  std::vector<SampledPlant> plants;  ///< the distinct discretizations (one per distinct Δ)
  std::vector<int> plant_of;         ///< K−1 entries: the plant of interval k
  Eigen::MatrixXd x;                 ///< recorded state (K×n)
  Eigen::MatrixXd w;                 ///< 1/v at the samples (K×m)
  Eigen::MatrixXd gust;              ///< p_k of the unit gust (s = 1), (K−1)×n; zero without gust
  Eigen::Index samples() const { return x.rows(); }
};

/// x̂_{k+1} from the recorded x_k for every interval, written row by row into `x_out`
/// ((K−1)·n values, interval-major).  `theta1`, `theta2` have m entries.
template <class T>
void predict_one_step(const SampledLog& log, const T* theta1, const T* theta2, const T& gust_scale, T* x_out) {
  const Eigen::Index K = log.samples(), n = log.x.cols(), m = log.w.cols();
  std::vector<T> u0(static_cast<std::size_t>(m)), du(static_cast<std::size_t>(m));
  for (Eigen::Index k = 0; k + 1 < K; ++k) {
    const SampledPlant& P = log.plants[static_cast<std::size_t>(log.plant_of[static_cast<std::size_t>(k)])];
    for (Eigen::Index j = 0; j < m; ++j) {
      u0[static_cast<std::size_t>(j)] = theta2[j] - theta1[j] * log.w(k, j);  // (2)
      du[static_cast<std::size_t>(j)] = theta1[j] * (log.w(k, j) - log.w(k + 1, j));
    }
    T* next = x_out + k * n;
    for (Eigen::Index i = 0; i < n; ++i) {
      T acc = gust_scale * log.gust(k, i);
      for (Eigen::Index c = 0; c < n; ++c) acc += P.Phi(i, c) * log.x(k, c);
      for (Eigen::Index j = 0; j < m; ++j)
        acc += P.Gamma0(i, j) * u0[static_cast<std::size_t>(j)] + P.Gamma1(i, j) * du[static_cast<std::size_t>(j)];
      next[i] = acc;
    }
  }
}

}  // namespace sjacert
