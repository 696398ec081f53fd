// Interval LDU: enclosures contain the point values at random members of the box, point
// evaluation matches an independent factorization, Cauchy–Binet minima match the vertices.
#include <random>

#include <catch2/catch.hpp>

#include "solvers/interval_ldu.hpp"

using namespace sjacert;

namespace {

/// Independent reference: determinants of leading blocks via Eigen (pivoted LU is fine for a
/// determinant) and T from S⁻¹X with S = L D Lᵀ obtained from the unpivoted recurrence on
/// the symmetric part is not independent, so T is checked through X = S·T instead.
Eigen::MatrixXd product(const Eigen::MatrixXd& B, const Eigen::VectorXd& lambda, const Eigen::MatrixXd& K) {
  return B * lambda.asDiagonal() * K;
}

struct Problem {
  Eigen::MatrixXd B, K;
};

/// B near a well-conditioned matrix, K = B⁺: X(1) = I.
Problem random_problem(std::mt19937_64& gen, int n, int m) {
  std::normal_distribution<double> z(0.0, 1.0);
  Problem p;
  p.B = Eigen::MatrixXd::Zero(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) p.B(i, j) = (j % n == i ? 2.0 : 0.0) + 0.4 * z(gen);
  p.K = p.B.completeOrthogonalDecomposition().pseudoInverse();
  return p;
}

}  // namespace

TEST_CASE("point evaluation reproduces X = S T with unit upper T and the minors", "[interval_ldu]") {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(0.8, 1.2);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial % 3, m = n + trial % 4;
    const Problem p = random_problem(gen, n, m);
    IntervalLdu ldu(p.B, p.K);
    Eigen::VectorXd lambda(m);
    for (int j = 0; j < m; ++j) lambda(j) = u(gen);
    const Eigen::MatrixXd X = product(p.B, lambda, p.K);
    const LduPointValues& v = ldu.evaluate(lambda.data(), true);
    REQUIRE(v.first_bad_pivot == -1);
    for (int k = 1; k <= n; ++k)
      CHECK(v.minors[static_cast<std::size_t>(k - 1)] ==
            Approx(X.topLeftCorner(k, k).determinant()).epsilon(1e-10));
    // S⁻¹ X = T must be unit upper triangular with the reported entries.
    Eigen::MatrixXd S_inv(n, n), T = Eigen::MatrixXd::Identity(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) S_inv(a, b) = v.S_inv[static_cast<std::size_t>(a * kMaxIntervalStates + b)];
    for (int i = 0; i < n; ++i)
      for (int k = i + 1; k < n; ++k) T(i, k) = v.T[static_cast<std::size_t>(i * kMaxIntervalStates + k)];
    CHECK((S_inv * X - T).norm() < 1e-10);
    CHECK((S_inv - S_inv.transpose()).norm() < 1e-12);
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S_inv).eigenvalues().minCoeff() > 0.0);
    double eps = 1.0;
    for (int i = 0; i + 1 < n; ++i) {
      double mi = 1.0;
      for (int k = i + 1; k < n; ++k) mi -= std::fabs(T(i, k));
      CHECK(v.margins[static_cast<std::size_t>(i)] == Approx(mi).margin(1e-14));
      eps = std::min(eps, mi);
    }
    CHECK(v.epsilon == Approx(eps).margin(1e-14));
  }
}

TEST_CASE("box enclosures contain the values at random members of the box", "[interval_ldu]") {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 3, m = n + trial % 4;
    const Problem p = random_problem(gen, n, m);
    IntervalLdu ldu(p.B, p.K);
    Eigen::VectorXd lo(m), hi(m);
    const double half = 0.02 + 0.15 * u(gen);
    for (int j = 0; j < m; ++j) {
      const double c = 0.9 + 0.2 * u(gen);
      lo(j) = c - half * u(gen);
      hi(j) = c + half * u(gen);
    }
    const LduBoxEnclosure box = ldu.enclose(lo.data(), hi.data(), true);
    if (box.pivots != PivotStatus::Positive) continue;
    for (int s = 0; s < 200; ++s) {
      Eigen::VectorXd lambda(m);
      for (int j = 0; j < m; ++j) lambda(j) = lo(j) + u(gen) * (hi(j) - lo(j));
      if (s == 0) lambda = lo;  // a vertex
      const LduPointValues& v = ldu.evaluate(lambda.data(), true);
      REQUIRE(v.first_bad_pivot == -1);
      // The point values carry rounding errors of ~1e-15; the enclosure must contain them up
      // to that level (the exact values are contained by construction).
      const double slack = 1e-12;
      for (int k = 0; k < n; ++k) {
        CHECK(box.D[static_cast<std::size_t>(k)].lo <= v.D[static_cast<std::size_t>(k)] + slack);
        CHECK(box.D[static_cast<std::size_t>(k)].hi >= v.D[static_cast<std::size_t>(k)] - slack);
        CHECK(box.minors[static_cast<std::size_t>(k)].lo <= v.minors[static_cast<std::size_t>(k)] + slack);
        CHECK(box.minors[static_cast<std::size_t>(k)].hi >= v.minors[static_cast<std::size_t>(k)] - slack);
      }
      for (int i = 0; i + 1 < n; ++i) {
        CHECK(box.margins[static_cast<std::size_t>(i)].lo <= v.margins[static_cast<std::size_t>(i)] + slack);
        CHECK(box.margins[static_cast<std::size_t>(i)].hi >= v.margins[static_cast<std::size_t>(i)] - slack);
      }
      CHECK(box.epsilon.lo <= v.epsilon + slack);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          const auto idx = static_cast<std::size_t>(a * kMaxIntervalStates + b);
          CHECK(box.S_inv[idx].lo <= v.S_inv[idx] + slack);
          CHECK(box.S_inv[idx].hi >= v.S_inv[idx] - slack);
        }
      ++checked;
    }
  }
  CHECK(checked > 1000);
}

TEST_CASE("enclosures shrink with the box (centred forms converge)", "[interval_ldu]") {
  std::mt19937_64 gen(3);
  const Problem p = random_problem(gen, 3, 6);
  IntervalLdu ldu(p.B, p.K);
  double previous = INFINITY;
  for (double h : {0.1, 0.01, 0.001}) {
    Eigen::VectorXd lo = Eigen::VectorXd::Constant(6, 1.0 - h), hi = Eigen::VectorXd::Constant(6, 1.0 + h);
    const LduBoxEnclosure& box = ldu.enclose(lo.data(), hi.data(), false);
    REQUIRE(box.pivots == PivotStatus::Positive);
    const double w = box.epsilon.width();
    CHECK(w < previous);
    previous = w;
  }
  CHECK(previous < 0.05);
}

TEST_CASE("a thin box gives a thin rigorous enclosure of the point values", "[interval_ldu]") {
  std::mt19937_64 gen(5);
  const Problem p = random_problem(gen, 3, 5);
  IntervalLdu ldu(p.B, p.K);
  const Eigen::VectorXd lambda = Eigen::VectorXd::Constant(5, 1.1);
  const LduBoxEnclosure box = ldu.enclose(lambda.data(), lambda.data(), false);
  const LduPointValues& v = ldu.evaluate(lambda.data(), false);
  REQUIRE(box.pivots == PivotStatus::Positive);
  CHECK(box.epsilon.width() < 1e-12);
  CHECK(box.epsilon.lo <= v.epsilon + 1e-14);
  CHECK(box.epsilon.hi >= v.epsilon - 1e-14);
}

TEST_CASE("a non-positive pivot is reported as NotPositive or Unknown", "[interval_ldu]") {
  // X = diag(λ1, −λ2): minor 2 is negative on every λ > 0.
  Eigen::MatrixXd B(2, 2), K(2, 2);
  B << 1, 0, 0, -1;
  K = Eigen::MatrixXd::Identity(2, 2);
  IntervalLdu ldu(B, K);
  const double lo[2] = {0.5, 0.5}, hi[2] = {1.5, 1.5};
  const LduBoxEnclosure& box = ldu.enclose(lo, hi, false);
  CHECK(box.pivots == PivotStatus::NotPositive);
  CHECK(box.first_bad_pivot == 1);
}

TEST_CASE("Cauchy–Binet minor minima agree with vertex evaluation and bound random points", "[interval_ldu]") {
  std::mt19937_64 gen(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 2, m = n + 1 + trial % 3;
    const Problem p = random_problem(gen, n, m);
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(m, 0.6), hi = Eigen::VectorXd::Constant(m, 1.4);
    const MinorBoxMinimum mm = leading_minor_box_minimum(p.B, p.K, lo, hi);
    for (int k = 1; k <= n; ++k) {
      const Interval bound = mm.minimum[static_cast<std::size_t>(k - 1)];
      // The reported argmin vertex attains the bound.
      const Eigen::MatrixXd Xv = product(p.B, mm.argmin[static_cast<std::size_t>(k - 1)], p.K);
      CHECK(Xv.topLeftCorner(k, k).determinant() == Approx(bound.mid()).margin(1e-10));
      // Random interior points never go below it (multilinearity).
      for (int s = 0; s < 200; ++s) {
        Eigen::VectorXd lambda(m);
        for (int j = 0; j < m; ++j) lambda(j) = lo(j) + u(gen) * (hi(j) - lo(j));
        CHECK(product(p.B, lambda, p.K).topLeftCorner(k, k).determinant() >= bound.lo - 1e-12);
      }
    }
  }
}
