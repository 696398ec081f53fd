#pragma once
/// The random parametric products X(λ) = B·diag(λ)·K of the interval LDU tests: B near a
/// well-conditioned matrix (2 where j ≡ i mod n, plus 0.4·N(0, 1)), K = B⁺, so that X(1) = I.

#include <random>

#include <Eigen/Dense>

namespace sjacert::testing {

struct LduProblem {
  Eigen::MatrixXd B, K;
};

inline LduProblem random_ldu_problem(std::mt19937_64& gen, int n, int m) {
  std::normal_distribution<double> z(0.0, 1.0);
  LduProblem p;
  p.B = Eigen::MatrixXd::Zero(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) p.B(i, j) = (j % n == i ? 2.0 : 0.0) + 0.4 * z(gen);
  p.K = p.B.completeOrthogonalDecomposition().pseudoInverse();
  return p;
}

}  // namespace sjacert::testing
