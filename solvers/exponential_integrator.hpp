#pragma once
/// Exponential integration of a semilinear system y' = L y + N(t, y): the linear part L is
/// integrated exactly, the remainder N explicitly (Hochbruck and Ostermann, "Exponential
/// integrators", Acta Numerica 19, 2010).  Stable at any step for a stiff but stable L, which is
/// what an explicit Runge–Kutta method is not.
///
/// φ-functions.  φ0(z) = e^z, φ1(z) = (e^z − 1)/z, φ2(z) = (e^z − 1 − z)/z², extended to
/// matrices.  All three come from one exponential of the augmented 3N×3N matrix
///     M = [[hL, I, 0], [0, 0, I], [0, 0, 0]],   e^M = [[e^{hL}, φ1(hL), φ2(hL)], [0, I, I], [0, 0, I]]
/// (Saad 1992; Al-Mohy and Higham 2011), by Padé scaling and squaring, which needs no
/// diagonalization and so is exact also for defective L (the closed loop's ∫e and μ1 directions
/// are a Jordan-type chain).  Forming φ1 = (e^{hL} − I)(hL)⁻¹ directly is rejected: L is
/// singular there.
///
/// ETD2RK (Cox and Matthews, J. Comput. Phys. 176, 2002), with N1 = N(t, y):
///     a     = e^{hL} y + h φ1(hL) N1
///     y_new = a + h φ2(hL) (N(t + h, a) − N1)
/// Second order for smooth N, exact when N = 0 (y_new = e^{hL} y), and when N is constant.

#include <cstdint>

#include <Eigen/Dense>

#include "solvers/ode.hpp"

namespace sjacert {

/// e^{hL}, h·φ1(hL), h·φ2(hL) for one L and one step h.
struct ExponentialStepMatrices {
  double h = 0.0;
  Eigen::MatrixXd E;   ///< e^{hL}
  Eigen::MatrixXd P1;  ///< h φ1(hL)
  Eigen::MatrixXd P2;  ///< h φ2(hL)
  /// The stepper's products skip the blocks of this many columns that a row has no nonzero in
  /// (row_times); 0: one block, the whole row.
  Eigen::Index block_width = 0;
};

/// The matrices of the file comment, from one augmented exponential.  L must be square and h > 0;
/// block_width (0, or a divisor of L's size giving at most 64 blocks) as in ExponentialStepMatrices.
ExponentialStepMatrices exponential_step_matrices(const Eigen::MatrixXd& L, double h, Eigen::Index block_width = 0);

/// Bit q set: row i of M has a nonzero entry in columns [q·w, (q + 1)·w) (w = block_width, or the
/// whole row for 0).
std::uint64_t row_blocks(const Eigen::MatrixXd& M, Eigen::Index i, Eigen::Index block_width);

/// Row i of M times v as the stepper forms it: Σ_j M(i, j)·v(j) from +0, over the columns of
/// row_blocks(M, i, block_width), in increasing j.  Leaving out blocks of exact zeros changes no
/// finite sum but the sign of a zero; a non-finite v(j) still reaches every row that uses it.
/// The batched kernel's ETD2RK (analysis/simulation/batch_kernel_impl.hpp) adds in this order.
double row_times(const Eigen::MatrixXd& M, Eigen::Index i, const Eigen::VectorXd& v, Eigen::Index block_width);

/// ETD2RK on a preallocated workspace: step() never allocates.
class Etd2rkStepper {
 public:
  explicit Etd2rkStepper(Eigen::Index dimension);

  /// Advances y from t to t + M.h for y' = f(t, y) split as L y + N with N = f − L y; `f1` must
  /// hold f(t, y) and M must be exponential_step_matrices(L, M.h).
  void step(OdeSystem& system, double t, const Eigen::MatrixXd& L, const ExponentialStepMatrices& M,
            const Eigen::VectorXd& f1, Eigen::VectorXd& y);

 private:
  Eigen::VectorXd n1_, a_, f2_, n2_;
};

}  // namespace sjacert
