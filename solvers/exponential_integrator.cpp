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

void Etd2rkStepper::step(OdeSystem& system, double t, const Eigen::MatrixXd& L, const ExponentialStepMatrices& M,
                         const Eigen::VectorXd& f1, Eigen::VectorXd& y) {
  n1_.noalias() = -L * y;
  n1_ += f1;
  a_.noalias() = M.E * y;
  a_.noalias() += M.P1 * n1_;
  system.derivative(t + M.h, a_, f2_);
  n2_.noalias() = -L * a_;
  n2_ += f2_;
  n2_ -= n1_;
  y = a_;
  y.noalias() += M.P2 * n2_;
}

}  // namespace sjacert
