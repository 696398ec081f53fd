#pragma once
/// ζ_Nd1, ζ_Ṅd1 of (24) for many matrices S⁻¹ from one set of N_d samples, fast: the box
/// analysis evaluates them at millions of parameter points.

#include <Eigen/Dense>

#include "analysis/disturbance_bounds.hpp"

namespace sjacert {

/// The N_d samples grouped in blocks of consecutive times, for FastZeta.
struct FastZetaData {
  explicit FastZetaData(const DisturbanceSamples& samples, Eigen::Index block = 32);
  bool status_bounded = true;
  Eigen::Index block_size = 32;
  Eigen::MatrixXd Nd, Nd_dot;                ///< the samples (time order)
  Eigen::MatrixXd Nd_centres, Nd_dot_centres;  ///< mean of each block
  Eigen::VectorXd Nd_radii, Nd_dot_radii;      ///< max distance of a block's samples to its mean
  static constexpr Eigen::Index kBlocksPerGroup = 16;  ///< blocks per group (the upper level)
  Eigen::MatrixXd Nd_group_centres, Nd_dot_group_centres;
  Eigen::VectorXd Nd_group_radii, Nd_dot_group_radii;
  Eigen::MatrixXd Nd_periodic, Nd_dot_periodic;
  double tail_Nd = 0.0, tail_Nd_dot = 0.0;
};

/// ζ_Nd1, ζ_Ṅd1 by the same formula as ZetaEvaluator (analysis/disturbance_bounds.hpp),
/// ζ = max(max_k ‖M v_k‖, σ_max(M P) + ‖M‖_F τ), computed by branch and bound over blocks of
/// time samples: a block whose bound ‖M c_b‖ + σ r_b (σ ≥ ‖M‖₂ supplied by the caller, e.g.
/// λ_max(S⁻¹)) is below the running max cannot contain the maximiser and is skipped.  The
/// result is the same number (up to rounding); typically a few blocks are scanned.
/// No allocation.
class FastZeta {
 public:
  explicit FastZeta(const FastZetaData& data);
  struct Values {
    double zeta_Nd1 = 0.0;
    double zeta_Nd1_dot = 0.0;
    long visited = 0;  ///< time samples scanned (max over the two)
  };
  Values operator()(const Eigen::Ref<const Eigen::MatrixXd>& M, double sigma_bound);

 private:
  const FastZetaData* d_;
  Eigen::VectorXd Mv_;
  Eigen::MatrixXd MP_;
  Eigen::VectorXd ub_, ubg_;
  Eigen::MatrixXd MC_, MG_, MB_;
};

}  // namespace sjacert
