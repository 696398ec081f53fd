// S·T factorization (Lemma 1, (20)): residual, invariants, uniqueness against an independent
// construction, and the non-existence outcome.
#include <catch2/catch.hpp>

#include <random>

#include "solvers/st_decomposition.hpp"

using namespace sjacert;
using Catch::Matchers::WithinAbs;

namespace {

/// X = L·D·U with random unit triangular L, U and positive D: all leading minors positive by
/// construction (Δ_k = d_1···d_k).
struct Factors {
  Eigen::MatrixXd L, U, X;
  Eigen::VectorXd D;
};
Factors random_positive_minors(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> off(-1.0, 1.0), piv(0.3, 3.0);
  Factors f;
  f.L = Eigen::MatrixXd::Identity(n, n);
  f.U = Eigen::MatrixXd::Identity(n, n);
  f.D.resize(n);
  for (int i = 0; i < n; ++i) {
    f.D(i) = piv(rng);
    for (int j = 0; j < i; ++j) {
      f.L(i, j) = off(rng);
      f.U(j, i) = off(rng);
    }
  }
  f.X = f.L * f.D.asDiagonal() * f.U;
  return f;
}

/// A second construction of S·T: T⁻¹ = V is unit upper triangular and S = X·V must be
/// symmetric.  The n(n−1)/2 symmetry conditions (XV)_ij = (XV)_ji, i < j, are linear in the
/// strictly upper entries of V; solve them with a full-pivoting LU (nothing shared with the
/// unpivoted elimination under test).
void st_by_symmetry(const Eigen::MatrixXd& X, Eigen::MatrixXd& S, Eigen::MatrixXd& T) {
  const int n = static_cast<int>(X.rows());
  std::vector<std::pair<int, int>> unknowns;  // (k, j), k < j: V(k, j)
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < j; ++k) unknowns.emplace_back(k, j);
  const int u = static_cast<int>(unknowns.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(u, u);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(u);
  int row = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i, ++row) {
      // (XV)_ij − (XV)_ji = Σ_k X_ik V_kj − Σ_k X_jk V_ki, V_kk = 1, V_kl = 0 for k > l.
      b(row) = -(X(i, j) - X(j, i));
      for (int c = 0; c < u; ++c) {
        const auto [k, l] = unknowns[static_cast<std::size_t>(c)];
        if (l == j) A(row, c) += X(i, k);
        if (l == i) A(row, c) -= X(j, k);
      }
    }
  const Eigen::VectorXd v = u > 0 ? Eigen::VectorXd(A.fullPivLu().solve(b)) : Eigen::VectorXd();
  Eigen::MatrixXd V = Eigen::MatrixXd::Identity(n, n);
  for (int c = 0; c < u; ++c) V(unknowns[static_cast<std::size_t>(c)].first, unknowns[static_cast<std::size_t>(c)].second) = v(c);
  S = X * V;
  T = V.inverse();
}

}  // namespace

TEST_CASE("S*T on random matrices with positive leading minors", "[solvers][st]") {
  std::mt19937_64 rng(20240613);
  for (int n : {1, 2, 3, 4, 6, 8}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Factors f = random_positive_minors(n, rng);
      const StDecomposition r = st_decompose(f.X);
      INFO("n = " << n << ", trial " << trial);
      REQUIRE(r.exists());
      REQUIRE(r.status == StStatus::Exists);
      CHECK(r.failed_minor == -1);
      // Residual of the product, relative to the size of the factors.
      CHECK(r.residual <= 1e-13 * (f.L.norm() * f.D.maxCoeff() * f.U.norm()));
      // S symmetric positive definite.
      CHECK((r.S - r.S.transpose()).norm() == 0.0);
      CHECK(Eigen::LLT<Eigen::MatrixXd>(r.S).info() == Eigen::Success);
      CHECK(r.S_eigenvalues.minCoeff() > 0.0);
      // T unit upper triangular (exactly: the triangular product creates no rounding there).
      for (int i = 0; i < n; ++i) {
        CHECK(r.T(i, i) == 1.0);
        for (int j = 0; j < i; ++j) CHECK(r.T(i, j) == 0.0);
      }
      // S⁻¹ is the inverse of S.
      CHECK((r.S * r.S_inv - Eigen::MatrixXd::Identity(n, n)).norm() <= 1e-11 * r.S.norm() * r.S_inv.norm());
      // The LDU factors are unique: they are the ones the matrix was built from.
      CHECK((r.L - f.L).norm() <= 1e-11 * f.L.norm() * f.U.norm());
      CHECK((r.D - f.D).norm() <= 1e-11 * f.D.norm() * f.L.norm() * f.U.norm());
      // Leading minors: the determinants equal the pivot products.
      double prod = 1.0;
      for (int k = 0; k < n; ++k) {
        prod *= f.D(k);
        CHECK_THAT(r.minors(k), WithinAbs(prod, 1e-10 * std::max(1.0, std::abs(prod))));
      }
      // Uniqueness: an independent construction gives the same S and T.
      Eigen::MatrixXd S2, T2;
      st_by_symmetry(f.X, S2, T2);
      CHECK((S2 - r.S).norm() <= 1e-9 * r.S.norm());
      CHECK((T2 - r.T).norm() <= 1e-9 * r.T.norm());
    }
  }
}

TEST_CASE("the workspace factorization equals the one-shot factorization", "[solvers][st]") {
  std::mt19937_64 rng(7);
  StWorkspace ws(4);
  for (int trial = 0; trial < 10; ++trial) {
    const Factors f = random_positive_minors(4, rng);
    REQUIRE(ws.factor(f.X) == StStatus::Exists);
    const StDecomposition r = st_decompose(f.X);
    CHECK(ws.S() == r.S);
    CHECK(ws.T() == r.T);
    CHECK(ws.S_inv() == r.S_inv);
    CHECK((ws.minors() - r.minors).norm() <= 1e-12 * r.minors.norm());
  }
}

TEST_CASE("a non-positive leading minor means no S*T factorization, not an error", "[solvers][st]") {
  SECTION("negative first minor") {
    Eigen::MatrixXd X(2, 2);
    X << -1.0, 0.5, 0.2, 2.0;
    const StDecomposition r = st_decompose(X);
    CHECK_FALSE(r.exists());
    CHECK(r.status == StStatus::NonPositiveMinor);
    CHECK(r.failed_minor == 0);
    CHECK(r.message.find("minor 1") != std::string::npos);
  }
  SECTION("negative second minor of a matrix with positive diagonal") {
    Eigen::MatrixXd X(3, 3);
    X << 1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0;  // Δ2 = 1 − 4 < 0
    const StDecomposition r = st_decompose(X);
    CHECK_FALSE(r.exists());
    CHECK(r.failed_minor == 1);
    CHECK_THAT(r.minors(1), WithinAbs(-3.0, 1e-14));
    CHECK(r.message.find("minor 2") != std::string::npos);
  }
  SECTION("a zero minor (at rounding level) counts as not positive") {
    Eigen::MatrixXd X(2, 2);
    X << 1.0, 1.0, 1.0, 1.0 + 1e-17;
    CHECK_FALSE(st_decompose(X).exists());
  }
  SECTION("a NaN entry") {
    Eigen::MatrixXd X = Eigen::MatrixXd::Identity(2, 2);
    X(0, 0) = std::numeric_limits<double>::quiet_NaN();
    CHECK_FALSE(st_decompose(X).exists());
  }
}

TEST_CASE("positive minors suffice even when the symmetric part is indefinite", "[solvers][st]") {
  // X = [[1, 3], [0, 1]]: minors 1, 1; ½(X + Xᵀ) has eigenvalues 1 ± 1.5.  S = I, T = X.
  Eigen::MatrixXd X(2, 2);
  X << 1.0, 3.0, 0.0, 1.0;
  const StDecomposition r = st_decompose(X);
  REQUIRE(r.exists());
  CHECK((r.S - Eigen::MatrixXd::Identity(2, 2)).norm() == 0.0);
  CHECK((r.T - X).norm() == 0.0);
}

TEST_CASE("the pivot threshold scales with the matrix", "[solvers][st]") {
  std::mt19937_64 rng(3);
  const Factors f = random_positive_minors(3, rng);
  const double tau = st_pivot_threshold(f.X);
  CHECK(st_pivot_threshold(1e6 * f.X) == Approx(1e6 * tau).epsilon(1e-14));
  // A tiny but well-scaled matrix factors; the factorization of c·X is (c·S)·T.
  const StDecomposition a = st_decompose(f.X), b = st_decompose(1e-200 * f.X);
  REQUIRE(b.exists());
  CHECK((b.T - a.T).norm() <= 1e-12 * a.T.norm());
  StDecompositionOptions strict;
  strict.pivot_tolerance_factor = 1e30;  // demands pivots far above roundoff
  CHECK_FALSE(st_decompose(f.X, strict).exists());
}
