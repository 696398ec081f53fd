// e^{A s} x: the eigendecomposition branch against Eigen's Padé exponential and against the
// semigroup identity, the defective branch against the closed form of a Jordan block.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <unsupported/Eigen/MatrixFunctions>

#include "solvers/matrix_exponential.hpp"

using namespace sjacert;

TEST_CASE("a diagonalizable matrix is propagated by its eigendecomposition", "[solvers][expm]") {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> z(0.0, 1.0);
  for (int n : {1, 2, 3, 5}) {
    for (int trial = 0; trial < 10; ++trial) {
      // A random matrix has distinct eigenvalues (real or complex pairs) with probability 1.
      const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return z(rng); }) -
                                1.5 * Eigen::MatrixXd::Identity(n, n);
      const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(n, [&] { return z(rng); });
      const MatrixExponential E(A);
      INFO("n = " << n << ", trial " << trial);
      REQUIRE(E.method() == ExponentialMethod::Eigendecomposition);
      for (double s : {0.0, 0.3, 1.7}) {
        const Eigen::VectorXd reference = Eigen::MatrixXd((A * s).exp()) * x;
        CHECK((E.apply(s, x) - reference).norm() <= 1e-12 * (1.0 + reference.norm()));
      }
      // Semigroup: e^{A(s+u)} x = e^{As} e^{Au} x.
      const Eigen::VectorXd composed = E.apply(0.4, E.apply(0.9, x));
      CHECK((E.apply(1.3, x) - composed).norm() <= 1e-12 * (1.0 + composed.norm()));
    }
  }
}

TEST_CASE("a rotation generator gives the closed-form rotation", "[solvers][expm]") {
  // A = [[a, w], [−w, a]]: e^{As} = e^{as} [[cos ws, sin ws], [−sin ws, cos ws]] (complex
  // eigenvalues a ± iw, unitary eigenvectors).
  const double a = -0.2, w = 3.0, s = 0.7;
  const Eigen::MatrixXd A = (Eigen::MatrixXd(2, 2) << a, w, -w, a).finished();
  const Eigen::VectorXd x = (Eigen::VectorXd(2) << 1.0, -2.0).finished();
  const MatrixExponential E(A);
  REQUIRE(E.method() == ExponentialMethod::Eigendecomposition);
  const double c = std::cos(w * s), sn = std::sin(w * s), d = std::exp(a * s);
  const Eigen::VectorXd exact = (Eigen::VectorXd(2) << d * (c * x(0) + sn * x(1)), d * (-sn * x(0) + c * x(1))).finished();
  CHECK((E.apply(s, x) - exact).norm() <= 1e-14);
}

TEST_CASE("a defective matrix is propagated by the Pade exponential", "[solvers][expm]") {
  // The Jordan block J = [[a, 1], [0, a]] has one eigenvector: e^{Js} = e^{as} [[1, s], [0, 1]].
  const double a = -0.5;
  const Eigen::MatrixXd J = (Eigen::MatrixXd(2, 2) << a, 1.0, 0.0, a).finished();
  const MatrixExponential E(J);
  REQUIRE(E.method() == ExponentialMethod::PadeScalingSquaring);
  const Eigen::VectorXd x = (Eigen::VectorXd(2) << 0.3, 2.0).finished();
  for (double s : {0.0, 0.5, 4.0}) {
    const double d = std::exp(a * s);
    const Eigen::VectorXd exact = (Eigen::VectorXd(2) << d * (x(0) + s * x(1)), d * x(1)).finished();
    CHECK((E.apply(s, x) - exact).norm() <= 1e-13 * exact.norm());
  }
  // A nearly defective matrix is ill-conditioned for diagonalization: the same branch.
  Eigen::MatrixXd near = J;
  near(1, 1) += 1e-9;
  CHECK(MatrixExponential(near).method() == ExponentialMethod::PadeScalingSquaring);
  // ... unless the caller accepts that conditioning.
  MatrixExponentialOptions loose;
  loose.max_eigenvector_condition = 1e12;
  CHECK(MatrixExponential(near, loose).method() == ExponentialMethod::Eigendecomposition);
}
