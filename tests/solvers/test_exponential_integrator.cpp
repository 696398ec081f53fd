#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "solvers/exponential_integrator.hpp"
#include "solvers/matrix_exponential.hpp"
#include "solvers/ode.hpp"

using namespace sjacert;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

/// y' = L y + N(t, y) with a smooth nonlinear, time-dependent N (zero when `linear`).
class Semilinear : public OdeSystem {
 public:
  Semilinear(Eigen::MatrixXd L, bool linear) : L_(std::move(L)), linear_(linear) {}
  void derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy.noalias() = L_ * y;
    if (linear_) return;
    // N acts on the slow components and depends on them only: an N that reads the fast mode
    // would see its initial layer (e^{−10⁴ t}) within the first step, which no interpolation of N
    // over a step resolves, and the measured order would drop to one (the error stays small).
    dy(0) += std::sin(y(1)) + std::cos(3.0 * t);
    dy(1) += y(0) * y(0) / (1.0 + y(1) * y(1));
  }
  const Eigen::MatrixXd& L() const { return L_; }

 private:
  Eigen::MatrixXd L_;
  bool linear_;
};

/// A stiff L: a slow rotation, a fast decaying mode (1e4 1/s) coupled to both.
Eigen::MatrixXd stiff_L() {
  Eigen::MatrixXd L(3, 3);
  L << -1.0, 2.0, 0.5,  //
      -2.0, -1.0, 0.0,  //
      300.0, 0.0, -1e4;
  return L;
}

Eigen::VectorXd y0_of() {
  Eigen::VectorXd y(3);
  y << 1.0, -0.5, 0.25;
  return y;
}

Eigen::VectorXd etd2rk(Semilinear& sys, double h, double T) {
  const ExponentialStepMatrices M = exponential_step_matrices(sys.L(), h);
  Etd2rkStepper stepper(3);
  Eigen::VectorXd y = y0_of(), f(3);
  const long steps = std::lround(T / h);
  for (long k = 0; k < steps; ++k) {
    sys.derivative(static_cast<double>(k) * h, y, f);
    stepper.step(sys, static_cast<double>(k) * h, sys.L(), M, f, y);
  }
  return y;
}

Eigen::VectorXd rk4(Semilinear& sys, double h, double T) {
  Rk4Stepper stepper(3);
  Eigen::VectorXd y = y0_of(), f(3);
  const long steps = std::lround(T / h);
  for (long k = 0; k < steps; ++k) {
    sys.derivative(static_cast<double>(k) * h, y, f);
    stepper.step(sys, static_cast<double>(k) * h, h, f, y);
  }
  return y;
}

}  // namespace

TEST_CASE("phi-function matrices match the scalar closed forms", "[exponential]") {
  // Diagonal L: each entry is the scalar φ-function of h·λ.
  const Eigen::Vector3d lambda(-3.0, 0.7, -250.0);
  const double h = 0.1;
  const ExponentialStepMatrices M = exponential_step_matrices(Eigen::MatrixXd(lambda.asDiagonal()), h);
  for (int i = 0; i < 3; ++i) {
    const double z = h * lambda(i);
    CHECK_THAT(M.E(i, i), WithinRel(std::exp(z), 1e-13));
    CHECK_THAT(M.P1(i, i), WithinRel(h * std::expm1(z) / z, 1e-13));
    CHECK_THAT(M.P2(i, i), WithinRel(h * (std::expm1(z) - z) / (z * z), 1e-12));
  }
  CHECK((M.E - Eigen::Matrix3d(M.E.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0);

  // L = 0 (the singular case a direct (e^{hL} − I)(hL)⁻¹ cannot handle): φ1 = 1, φ2 = 1/2.
  const ExponentialStepMatrices Z = exponential_step_matrices(Eigen::MatrixXd::Zero(2, 2), 0.3);
  CHECK((Z.E - Eigen::MatrixXd::Identity(2, 2)).norm() < 1e-15);
  CHECK((Z.P1 - 0.3 * Eigen::MatrixXd::Identity(2, 2)).norm() < 1e-15);
  CHECK((Z.P2 - 0.15 * Eigen::MatrixXd::Identity(2, 2)).norm() < 1e-15);

  // A Jordan block: φ1(hJ) = [[φ1, h φ1'], [0, φ1]] with φ1'(z) = (z e^z − e^z + 1)/z², times h.
  Eigen::MatrixXd J(2, 2);
  J << -2.0, 1.0, 0.0, -2.0;
  const ExponentialStepMatrices Jm = exponential_step_matrices(J, 0.5);
  const double z = -1.0;
  CHECK_THAT(Jm.P1(0, 1), WithinRel(0.5 * 0.5 * (z * std::exp(z) - std::exp(z) + 1.0) / (z * z), 1e-13));
  CHECK_THAT(Jm.E(0, 1), WithinRel(0.5 * std::exp(z), 1e-13));
}

TEST_CASE("ETD2RK is exact on a linear system, at steps far beyond RK4's stability", "[exponential]") {
  Semilinear sys(stiff_L(), true);
  const MatrixExponential expm(stiff_L());
  const double T = 2.0;
  for (double h : {0.5, 0.01, 1e-3}) {
    const Eigen::VectorXd y = etd2rk(sys, h, T);
    const Eigen::VectorXd exact = expm.apply(T, y0_of());
    CHECK((y - exact).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + exact.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("ETD2RK converges at second order on a stiff semilinear system", "[exponential]") {
  Semilinear sys(stiff_L(), false);
  const double T = 1.0;
  // Reference: classical RK4 at a step inside its stability region (|hλ| = 0.1), an independent method.
  const Eigen::VectorXd ref = rk4(sys, 1e-5, T);
  double previous = 0.0;
  for (double h : {0.02, 0.01, 0.005, 0.0025}) {
    const double err = (etd2rk(sys, h, T) - ref).norm();
    if (previous > 0.0) {
      const double order = std::log2(previous / err);
      CAPTURE(h, err, order);
      CHECK(order > 1.8);
      CHECK(order < 2.3);
    }
    previous = err;
  }
  // RK4 at h = 0.01 is unstable here (|hλ| = 100): the exponential method is the one that runs.
  const Eigen::VectorXd unstable = rk4(sys, 0.01, T);
  CHECK_FALSE((unstable.allFinite() && unstable.norm() < 1e3));
}

TEST_CASE("the stepper's row products skip only blocks of exact zeros", "[exponential]") {
  // Second method: Eigen's dense product.  A 12×12 matrix in blocks of 3 columns, some blocks of a
  // row zero, some entries inside a kept block zero too.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::MatrixXd M(12, 12);
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j) M(i, j) = u(rng);
    for (int i = 0; i < 12; ++i)
      for (int q = 0; q < 4; ++q)
        if (u(rng) < -0.3) M.block(i, 3 * q, 1, 3).setZero();
    M(trial % 12, (trial * 5) % 12) = 0.0;
    Eigen::VectorXd v(12);
    for (int j = 0; j < 12; ++j) v(j) = u(rng);
    const Eigen::VectorXd dense = M * v;
    for (int i = 0; i < 12; ++i) {
      std::uint64_t expected = 0;
      for (int q = 0; q < 4; ++q)
        if (M.block(i, 3 * q, 1, 3).cwiseAbs().maxCoeff() > 0.0) expected |= std::uint64_t{1} << q;
      CHECK(row_blocks(M, i, 3) == expected);
      CHECK_THAT(row_times(M, i, v, 3), WithinAbs(dense(i), 1e-14));
      CHECK(row_times(M, i, v, 0) == row_times(M, i, v, 12));
    }
    // A non-finite entry of v reaches every row with a nonzero coefficient on it, and no other.
    Eigen::VectorXd bad = v;
    bad(7) = std::numeric_limits<double>::quiet_NaN();
    for (int i = 0; i < 12; ++i) CHECK(std::isnan(row_times(M, i, bad, 3)) == (((row_blocks(M, i, 3) >> 2) & 1u) != 0));
  }
}
