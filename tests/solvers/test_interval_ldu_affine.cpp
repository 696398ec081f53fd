// Affine-arithmetic LDU: the enclosures of T and of the pieces of ε contain the point
// factorization's values at random members of random boxes (vertices included), for
// n = 1 to 6, m up to 16, narrow and wide boxes, sides of zero width, allocations that make
// X(1) = I (the skew part small) and allocations that do not; a pivot it proves positive or not
// positive is so at every member.  Second method: StWorkspace, the point factorization.
#include <algorithm>
#include <cstdint>
#include <random>

#include <catch2/catch.hpp>

#include "solvers/interval_ldu.hpp"
#include "solvers/interval_ldu_affine.hpp"
#include "solvers/st_decomposition.hpp"
#include "support/ldu_problem.hpp"

using namespace sjacert;

namespace {

using Problem = testing::LduProblem;

/// testing::random_ldu_problem (X(1) = I) or, when `skewed`, with K = B⁺ plus a random
/// perturbation (X(1) neither I nor symmetric).
Problem random_problem(std::mt19937_64& gen, int n, int m, bool skewed) {
  std::normal_distribution<double> z(0.0, 1.0);
  Problem p = testing::random_ldu_problem(gen, n, m);
  if (skewed)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i) p.K(j, i) += 0.15 * z(gen) / m;
  return p;
}

struct Point {
  StStatus status = StStatus::NonPositiveMinor;
  Eigen::MatrixXd T;
  Eigen::VectorXd minors;
};

Point point_at(const Problem& p, const Eigen::VectorXd& lambda) {
  StWorkspace ws(p.B.rows());
  Point v;
  v.status = ws.factor(p.B * lambda.asDiagonal() * p.K);
  v.T = ws.T();
  v.minors = ws.minors();
  return v;
}

double piece_value(const AffinePiece& f, const Eigen::MatrixXd& T) {
  double value = 1.0;
  for (int k = f.row + 1; k < T.cols(); ++k)
    value -= (((f.negative >> (k - f.row - 1)) & 1u) ? -1.0 : 1.0) * T(f.row, k);
  return value;
}

}  // namespace

TEST_CASE("affine enclosures of T and of the pieces of epsilon contain the point values", "[interval_ldu_affine]") {
  std::mt19937_64 gen(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0, boxes = 0;
  for (int trial = 0; trial < 240; ++trial) {
    const int n = 1 + trial % 6;
    const int m = std::min(kMaxIntervalParameters, n + (trial / 6) % 11);
    const bool skewed = (trial / 3) % 2 == 1;
    const bool with_pivots = trial % 4 < 2;
    const Problem p = random_problem(gen, n, m, skewed);
    // Half-widths from 0.01 to 0.5; about one side in five of zero width.
    const double half = 0.01 + 0.49 * u(gen) * u(gen);
    Eigen::VectorXd lo(m), hi(m);
    for (int j = 0; j < m; ++j) {
      const double c = 0.9 + 0.2 * u(gen);
      if (u(gen) < 0.2) {
        lo(j) = hi(j) = c;
      } else {
        lo(j) = c - half * u(gen);
        hi(j) = c + half * u(gen);
      }
    }
    IntervalLdu ldu(p.B, p.K);
    const LduBoxEnclosure& e = ldu.enclose(lo.data(), hi.data(), SInverse::Skip);
    AffineLdu affine(p.B, p.K);
    const int known = e.pivots == PivotStatus::Positive ? n : e.first_bad_pivot + 1;
    const PivotStatus status = with_pivots ? affine.enclose(lo.data(), hi.data(), e.D.data(), known)
                                           : affine.enclose(lo.data(), hi.data());
    INFO("trial " << trial << ": n = " << n << ", m = " << m << ", half-width " << half << (skewed ? ", skewed" : "")
                  << (with_pivots ? ", with pivot enclosures" : ""));
    if (status == PivotStatus::Positive) {
      ++boxes;
      // The pieces: every sign pattern of every row, less those T's enclosure excludes.
      std::size_t expected = 0;
      for (int i = 0; i + 1 < n; ++i) {
        std::size_t patterns = 1;
        for (int k = i + 1; k < n; ++k) {
          const Interval t = affine.T(i, k);
          patterns *= (t.lo > 0.0 || t.hi < 0.0) ? 1 : 2;
        }
        expected += patterns;
      }
      CHECK(affine.pieces().size() == expected);
    }
    for (int s = 0; s < 40; ++s) {
      Eigen::VectorXd lambda(m);
      for (int j = 0; j < m; ++j)
        lambda(j) = s < 8 ? ((s >> (j % 3)) & 1 ? hi(j) : lo(j)) : lo(j) + u(gen) * (hi(j) - lo(j));
      const Point v = point_at(p, lambda);
      if (status == PivotStatus::NotPositive) {
        // Proven: some leading minor is ≤ 0 at every member of the box.
        CHECK(v.status != StStatus::Exists);
        continue;
      }
      if (status != PivotStatus::Positive) continue;
      REQUIRE(v.status == StStatus::Exists);
      const double slack = 1e-12;
      for (int i = 0; i < n; ++i)
        for (int k = i + 1; k < n; ++k) {
          const Interval t = affine.T(i, k);
          CHECK(t.lo <= v.T(i, k) + slack);
          CHECK(t.hi >= v.T(i, k) - slack);
        }
      double smallest = 1.0;
      for (const AffinePiece& f : affine.pieces()) {
        const double value = piece_value(f, v.T);
        CHECK(f.value.lo <= value + slack);
        CHECK(f.value.hi >= value - slack);
        CHECK(f.remainder >= 0.0);
        smallest = std::min(smallest, value);
      }
      // The pieces give ε: min(1, min_i m_i) with m_i = 1 − Σ_k |T_ik|.
      double epsilon = 1.0;
      for (int i = 0; i + 1 < n; ++i) {
        double margin = 1.0;
        for (int k = i + 1; k < n; ++k) margin -= std::fabs(v.T(i, k));
        epsilon = std::min(epsilon, margin);
      }
      CHECK(smallest == Approx(epsilon).margin(1e-12));
      ++checked;
    }
  }
  CHECK(boxes > 100);
  CHECK(checked > 4000);
}

TEST_CASE("on wide boxes around a pseudo-inverse allocation the affine bound of epsilon is the tighter one",
          "[interval_ldu_affine]") {
  // Why the dominance bounder uses it (solvers/interval_ldu_affine.hpp): X(λ) varies almost
  // symmetrically, T stays near I, and interval arithmetic loses that cancellation.
  std::mt19937_64 gen(77);
  int compared = 0, tighter = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 4, m = std::min(kMaxIntervalParameters, n + 4 + trial % 9);
    const Problem p = random_problem(gen, n, m, false);
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(m, 0.8), hi = Eigen::VectorXd::Constant(m, 1.2);
    IntervalLdu ldu(p.B, p.K);
    ldu.enclose_dominance_pieces(true);
    const LduBoxEnclosure& e = ldu.enclose(lo.data(), hi.data(), SInverse::Skip);
    AffineLdu affine(p.B, p.K);
    if (e.pivots != PivotStatus::Positive || affine.enclose(lo.data(), hi.data()) != PivotStatus::Positive) continue;
    double interval_lower = 1.0, affine_lower = 1.0;
    for (const DominancePiece& f : ldu.dominance_pieces()) interval_lower = std::min(interval_lower, f.value.lo);
    for (const AffinePiece& f : affine.pieces()) affine_lower = std::min(affine_lower, f.value.lo);
    ++compared;
    if (affine_lower > interval_lower) ++tighter;
  }
  CHECK(compared > 40);
  CHECK(tighter >= compared * 9 / 10);
}

TEST_CASE("AffineLdu refuses sizes beyond its capacity", "[interval_ldu_affine]") {
  CHECK_THROWS_AS(AffineLdu(Eigen::MatrixXd::Ones(2, 3), Eigen::MatrixXd::Ones(2, 2)), std::invalid_argument);
  CHECK_THROWS_AS(AffineLdu(Eigen::MatrixXd::Ones(kMaxIntervalStates + 1, 8), Eigen::MatrixXd::Ones(8, kMaxIntervalStates + 1)),
                  std::invalid_argument);
  CHECK_THROWS_AS(AffineLdu(Eigen::MatrixXd::Ones(2, kMaxIntervalParameters + 1), Eigen::MatrixXd::Ones(kMaxIntervalParameters + 1, 2)),
                  std::invalid_argument);
}
