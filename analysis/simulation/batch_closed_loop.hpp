#pragma once
/// The closed loop of analysis/simulation/closed_loop.hpp in the layout of the batched kernel: the
/// constant part shared by every case of a batch (plant, reference model, gust direction,
/// allocation, gains, guard, initial state) as flat row-major arrays, and the per-case part
/// (the true SJA parameters) as λ = θ1*/θ̂1 and θ2*.
///
/// The kernel evaluates the same right-hand side as ClosedLoop::derivative(), for many cases at
/// once, one per SIMD lane (analysis/simulation/batch_kernel_impl.hpp).

#include <vector>

#include <Eigen/Dense>

#include "analysis/simulation/batch_kernel.hpp"
#include "model/scenario.hpp"

namespace sjacert {

class BatchClosedLoop {
 public:
  /// Throws InputError when the allocation cannot be built (see allocation_matrix()).
  explicit BatchClosedLoop(const Scenario& scenario);

  int n() const { return n_; }
  int m() const { return m_; }

  /// Appends case `theta`'s per-lane parameters: λ_j = θ1*_j/θ̂1_j and θ2*_j (m each).
  void append_case(const SjaParameters& theta, std::vector<double>& lambda,
                   std::vector<double>& theta2) const;

  /// Appends the per-lane initial state of a case that starts at x(0) = `x0` instead of the
  /// scenario's x0: y0 = [x0; x_m0; 0; 0] (4n) and e(0) = x0 − x_m0 (n), as ClosedLoop forms them.
  void append_initial_state(const Eigen::VectorXd& x0, std::vector<double>& y0, std::vector<double>& e0) const;

  /// Pointers into this object for the kernel (valid while it lives).
  batch_kernel::Model view() const;

 private:
  int n_, m_;
  double gamma_;
  std::vector<double> A_, B_, A_m_, B_m_, K_, ks_plus_one_, e0_, signed_beta_, signed_beta_zero_,
      gust_direction_, ceiling_, theta1_hat_, theta2_hat_, y0_, u_limit_, v_limit_;
};

}  // namespace sjacert
