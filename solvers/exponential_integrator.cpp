#include "solvers/exponential_integrator.hpp"

#include <cassert>

#include <unsupported/Eigen/MatrixFunctions>

namespace sjacert {

ExponentialStepMatrices exponential_step_matrices(const Eigen::MatrixXd& L, double h, Eigen::Index block_width) {
  assert(L.rows() == L.cols() && h > 0.0);
  assert(block_width >= 0 && (block_width == 0 || (L.rows() % block_width == 0 && L.rows() / block_width <= 64)));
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
  out.block_width = block_width;
  return out;
}

Etd2rkStepper::Etd2rkStepper(Eigen::Index dimension)
    : n1_(dimension), a_(dimension), f2_(dimension), n2_(dimension) {}

std::uint64_t row_blocks(const Eigen::MatrixXd& M, Eigen::Index i, Eigen::Index block_width) {
  const Eigen::Index w = block_width > 0 ? block_width : M.cols();
  std::uint64_t flags = 0;
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    if (M(i, j) != 0.0) flags |= std::uint64_t{1} << (j / w);
  return flags;
}

double row_times(const Eigen::MatrixXd& M, Eigen::Index i, const Eigen::VectorXd& v, Eigen::Index block_width) {
  const Eigen::Index w = block_width > 0 ? block_width : M.cols();
  const std::uint64_t flags = row_blocks(M, i, block_width);
  double s = 0.0;
  for (Eigen::Index q = 0; q * w < M.cols(); ++q) {
    if (!((flags >> q) & 1u)) continue;
    for (Eigen::Index j = q * w; j < (q + 1) * w; ++j) s = s + M(i, j) * v(j);
  }
  return s;
}

void Etd2rkStepper::step(OdeSystem& system, double t, const Eigen::MatrixXd& L, const ExponentialStepMatrices& M,
                         const Eigen::VectorXd& f1, Eigen::VectorXd& y) {
  const Eigen::Index N = y.size(), b = M.block_width;
  // N1 = f1 − L y;  a = e^{hL} y + hφ1 N1.
  for (Eigen::Index i = 0; i < N; ++i) n1_(i) = f1(i) - row_times(L, i, y, b);
  for (Eigen::Index i = 0; i < N; ++i) a_(i) = row_times(M.E, i, y, b) + row_times(M.P1, i, n1_, b);
  system.derivative(t + M.h, a_, f2_);
  // N2 − N1 = (f2 − L a) − N1;  y = a + hφ2 (N2 − N1).
  for (Eigen::Index i = 0; i < N; ++i) n2_(i) = (f2_(i) - row_times(L, i, a_, b)) - n1_(i);
  for (Eigen::Index i = 0; i < N; ++i) y(i) = a_(i) + row_times(M.P2, i, n2_, b);
}

}  // namespace sjacert
