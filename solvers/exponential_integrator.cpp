#include "solvers/exponential_integrator.hpp"

#include <cassert>

#include <unsupported/Eigen/MatrixFunctions>

namespace sjacert {

ExponentialStepMatrices exponential_step_matrices(const Eigen::MatrixXd& L, double h) {
  assert(L.rows() == L.cols() && h > 0.0);
  const Eigen::Index N = L.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3 * N, 3 * N);
  M.topLeftCorner(N, N) = h * L;
  M.block(0, N, N, N).setIdentity();
  M.block(N, 2 * N, N, N).setIdentity();
  const Eigen::MatrixXd eM = M.exp();
  ExponentialStepMatrices out;
  out.h = h;
  out.E = eM.topLeftCorner(N, N);
  out.P1 = h * eM.block(0, N, N, N);
  out.P2 = h * eM.block(0, 2 * N, N, N);
  return out;
}

Etd2rkStepper::Etd2rkStepper(Eigen::Index dimension)
    : n1_(dimension), a_(dimension), f2_(dimension), n2_(dimension) {}

namespace {

/// Σ_j M(i, j)·v(j), added from j = 0 up: the order of the batched kernel's ETD2RK
/// (analysis/simulation/batch_kernel_impl.hpp), which reproduces this stepper bit for bit.
double row_times(const Eigen::MatrixXd& M, Eigen::Index i, const Eigen::VectorXd& v) {
  double s = M(i, 0) * v(0);
  for (Eigen::Index j = 1; j < v.size(); ++j) s = s + M(i, j) * v(j);
  return s;
}

}  // namespace

void Etd2rkStepper::step(OdeSystem& system, double t, const Eigen::MatrixXd& L, const ExponentialStepMatrices& M,
                         const Eigen::VectorXd& f1, Eigen::VectorXd& y) {
  const Eigen::Index N = y.size();
  // N1 = f1 − L y;  a = e^{hL} y + hφ1 N1.
  for (Eigen::Index i = 0; i < N; ++i) n1_(i) = f1(i) - row_times(L, i, y);
  for (Eigen::Index i = 0; i < N; ++i) a_(i) = row_times(M.E, i, y) + row_times(M.P1, i, n1_);
  system.derivative(t + M.h, a_, f2_);
  // N2 − N1 = (f2 − L a) − N1;  y = a + hφ2 (N2 − N1).
  for (Eigen::Index i = 0; i < N; ++i) n2_(i) = (f2_(i) - row_times(L, i, a_)) - n1_(i);
  for (Eigen::Index i = 0; i < N; ++i) y(i) = a_(i) + row_times(M.P2, i, n2_);
}

}  // namespace sjacert
