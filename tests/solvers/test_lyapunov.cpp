// Aᵀ P + P A + Q = 0: the residual, symmetry and definiteness of P, a scalar closed form, and
// P as the integral ∫ e^{Aᵀt} Q e^{At} dt (a second, independent construction).
#include <catch2/catch.hpp>

#include <random>

#include <unsupported/Eigen/MatrixFunctions>

#include "solvers/lyapunov.hpp"

using namespace sjacert;

namespace {
/// A random Hurwitz matrix: a random matrix shifted left of its spectral abscissa.
Eigen::MatrixXd random_hurwitz(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> z(0.0, 1.0);
  Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return z(rng); });
  const double abscissa = A.eigenvalues().real().maxCoeff();
  A -= (abscissa + 0.5) * Eigen::MatrixXd::Identity(n, n);
  return A;
}
}  // namespace

TEST_CASE("the Lyapunov solution has zero residual and is symmetric positive definite", "[solvers][lyapunov]") {
  std::mt19937_64 rng(17);
  for (int n : {1, 2, 3, 4, 6}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::MatrixXd A = random_hurwitz(n, rng);
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
      const Eigen::MatrixXd P = continuous_lyapunov(A, I);
      INFO("n = " << n << ", trial " << trial);
      const Eigen::MatrixXd residual = A.transpose() * P + P * A + I;
      CHECK(residual.norm() <= 1e-10 * (1.0 + A.norm() * P.norm()));
      CHECK((P - P.transpose()).norm() == 0.0);
      CHECK(Eigen::LLT<Eigen::MatrixXd>(P).info() == Eigen::Success);
    }
  }
}

TEST_CASE("scalar closed form and the integral representation", "[solvers][lyapunov]") {
  // n = 1: 2 a p + q = 0, p = −q/(2a).
  CHECK(continuous_lyapunov(Eigen::MatrixXd::Constant(1, 1, -4.0), Eigen::MatrixXd::Constant(1, 1, 3.0))(0, 0) ==
        Approx(3.0 / 8.0).epsilon(1e-15));
  // P = ∫₀^∞ e^{Aᵀt} Q e^{At} dt by the trapezoidal rule on a fine grid (the integrand decays
  // like e^{−2·0.5 t}; 40 s leaves e^{−40}).
  std::mt19937_64 rng(3);
  const Eigen::MatrixXd A = random_hurwitz(3, rng);
  const Eigen::MatrixXd Q = (Eigen::MatrixXd(3, 3) << 2.0, 0.3, 0.0, 0.3, 1.0, -0.2, 0.0, -0.2, 0.5).finished();
  const double h = 1e-3, T = 40.0;
  const Eigen::MatrixXd step = (A * h).exp();
  Eigen::MatrixXd E = Eigen::MatrixXd::Identity(3, 3), integral = Eigen::MatrixXd::Zero(3, 3);
  for (int k = 0; k * h < T; ++k) {
    const Eigen::MatrixXd f = E.transpose() * Q * E;
    integral += (k == 0 ? 0.5 : 1.0) * h * f;
    E = E * step;
  }
  const Eigen::MatrixXd P = continuous_lyapunov(A, Q);
  // Trapezoidal error O(h²) ≈ 1e-7 relative.
  CHECK((integral - P).norm() <= 1e-5 * P.norm());
}
