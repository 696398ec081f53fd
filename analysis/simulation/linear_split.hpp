#pragma once
/// The closed loop split for an exponential integrator: y' = L_P y + N_P(t, y), where L_P is the
/// loop's Jacobian for the guard pattern P (which arrays the guard (6) clips) and N_P = f − L_P y
/// the remainder, integrated explicitly (solvers/exponential_integrator.hpp, ETD2RK).
///
/// Why per pattern.  With the guard inactive the loop is affine in y apart from the sign term of
/// (16) and the inputs δ(t), f(t): its Jacobian is closed_loop_linear_part (J of
/// analysis/simulation/step_stability.hpp, the source of the stiffness at large k_s).  An array
/// the guard clips holds u_d at θ̂2 − ε_sat, so its row of K drops out: L_P is J with BΛK
/// replaced by BΛ D_P K, D_P = diag(1 for an unclipped array, 0 for a clipped one).  Keeping the
/// unclipped J while an array clips would leave N_P = f − J y with the stiff feedback of that
/// array, treated explicitly: stable, but a clipped phase would crawl by 1/‖G‖ per step instead
/// of h (the exponential step of y' = −k y + (c + k y) moves by (1 − e^{−kh}) c/k).  With L_P the
/// remainder is bounded — the sign term β sgn(e), the SJA offsets, the clipped command and the
/// inputs — whatever k_s, so a step that resolves the inputs resolves the loop.
///
/// The step matrices (e^{hL_P}, hφ1, hφ2, one 12n×12n Padé exponential) are formed the first
/// time a pattern occurs and kept: at most 2^m per run, usually one or two.  Stepping allocates
/// nothing after a pattern's first occurrence.

#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "model/scenario.hpp"
#include "solvers/exponential_integrator.hpp"

namespace sjacert {

/// The linear part of one guard pattern and its step matrices.
struct PatternSplit {
  std::uint64_t clipped_mask = 0;  ///< bit j set: array j clipped
  Eigen::MatrixXd L;               ///< L_P (4n×4n)
  ExponentialStepMatrices step;    ///< for L_P and the step h
};

/// L_P of the file comment at λ = θ1*/θ̂1 for the mask of clipped arrays (bit j: array j).
Eigen::MatrixXd closed_loop_pattern_linear_part(const Scenario& scenario, const Eigen::MatrixXd& K,
                                                const Eigen::VectorXd& lambda, std::uint64_t clipped_mask);

/// The splits of one run: one θ*, one step h.
class ClosedLoopLinearSplit {
 public:
  /// Up to 64 arrays (the mask's width).
  ClosedLoopLinearSplit(const Scenario& scenario, const SjaParameters& theta_true, double h);

  /// The split for the pattern of `clipped` (the signals of the state about to be stepped).
  const PatternSplit& split(const Eigen::Array<bool, Eigen::Dynamic, 1>& clipped);

  /// Patterns formed so far.
  std::size_t patterns() const { return splits_.size(); }

 private:
  const Scenario* scenario_;
  Eigen::MatrixXd K_;
  Eigen::VectorXd lambda_;
  double h_;
  std::vector<PatternSplit> splits_;
  std::size_t last_ = 0;
};

}  // namespace sjacert
