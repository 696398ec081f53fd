// Interval LDU: enclosures contain the point factorization's values at random members of the
// box and at a point, enclosures shrink with the box, Cauchy–Binet minima match the vertices.
#include <cstdint>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include "solvers/interval_ldu.hpp"
#include "solvers/st_decomposition.hpp"
#include "support/ldu_problem.hpp"

using namespace sjacert;

namespace {

Eigen::MatrixXd product(const Eigen::MatrixXd& B, const Eigen::VectorXd& lambda, const Eigen::MatrixXd& K) {
  return B * lambda.asDiagonal() * K;
}

using Problem = testing::LduProblem;

/// B near a well-conditioned matrix, K = B⁺: X(1) = I.
Problem random_problem(std::mt19937_64& gen, int n, int m) { return testing::random_ldu_problem(gen, n, m); }

/// Point values by the point factorization (StWorkspace), margins (21) from its T.
struct PointValues {
  StStatus status = StStatus::NonPositiveMinor;
  Eigen::VectorXd D, minors, margins;
  Eigen::MatrixXd T, S_inv;
  double epsilon = 0.0;
};
PointValues point_values(const Problem& p, const Eigen::VectorXd& lambda) {
  const Eigen::Index n = p.B.rows();
  StWorkspace ws(n);
  PointValues v;
  v.status = ws.factor(product(p.B, lambda, p.K));
  v.D = ws.D();
  v.minors = ws.minors();
  v.T = ws.T();
  v.S_inv = ws.S_inv();
  v.margins = Eigen::VectorXd::Ones(std::max<Eigen::Index>(0, n - 1));
  for (Eigen::Index i = 0; i + 1 < n; ++i)
    for (Eigen::Index k = i + 1; k < n; ++k) v.margins(i) -= std::fabs(v.T(i, k));
  v.epsilon = n > 1 ? v.margins.minCoeff() : INFINITY;
  return v;
}

/// A random box near λ = 1: centres in [0.9, 1.1], half-widths up to half = base + spread·U.
void random_box(std::mt19937_64& gen, int m, double base, double spread, Eigen::VectorXd& lo, Eigen::VectorXd& hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  lo.resize(m);
  hi.resize(m);
  const double half = base + spread * u(gen);
  for (int j = 0; j < m; ++j) {
    const double c = 0.9 + 0.2 * u(gen);
    lo(j) = c - half * u(gen);
    hi(j) = c + half * u(gen);
  }
}

/// One trial of the box tests: a random problem, its evaluator, a random box (random_box) and the
/// enclosure over it, drawn in that order.  `ok` is false when the pivots are not proven
/// positive on the box (the tests then skip the trial).
struct BoxTrial {
  Problem p;
  IntervalLdu ldu;
  Eigen::VectorXd lo, hi;
  LduBoxEnclosure box;
  bool ok = false;
  BoxTrial(std::mt19937_64& gen, int n, int m, double base, double spread, SInverse s_inverse, bool pieces = false)
      : p(random_problem(gen, n, m)), ldu(p.B, p.K) {
    ldu.enclose_dominance_pieces(pieces);
    random_box(gen, m, base, spread, lo, hi);
    box = ldu.enclose(lo.data(), hi.data(), s_inverse);
    ok = box.pivots == PivotStatus::Positive;
  }
};

}  // namespace

TEST_CASE("a point enclosure contains the point factorization's values", "[interval_ldu]") {
  // The same recurrence in two arithmetics: the thin enclosure (lo = hi) must contain the
  // double results up to their rounding, and the minors must be the leading determinants.
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(0.8, 1.2);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial % 3, m = n + trial % 4;
    const Problem p = random_problem(gen, n, m);
    IntervalLdu ldu(p.B, p.K);
    Eigen::VectorXd lambda(m);
    for (int j = 0; j < m; ++j) lambda(j) = u(gen);
    const Eigen::MatrixXd X = product(p.B, lambda, p.K);
    const PointValues v = point_values(p, lambda);
    REQUIRE(v.status == StStatus::Exists);
    const LduBoxEnclosure& e = ldu.enclose(lambda.data(), lambda.data(), SInverse::Enclose);
    REQUIRE(e.pivots == PivotStatus::Positive);
    const double slack = 1e-13;
    for (int k = 0; k < n; ++k) {
      CHECK(e.minors[static_cast<std::size_t>(k)].mid() == Approx(X.topLeftCorner(k + 1, k + 1).determinant()).epsilon(1e-10));
      CHECK(e.D[static_cast<std::size_t>(k)].lo <= v.D(k) + slack);
      CHECK(e.D[static_cast<std::size_t>(k)].hi >= v.D(k) - slack);
    }
    for (int i = 0; i < n; ++i)
      for (int k = i + 1; k < n; ++k) {
        CHECK(e.T_at(i, k).lo <= v.T(i, k) + slack);
        CHECK(e.T_at(i, k).hi >= v.T(i, k) - slack);
      }
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        CHECK(e.S_inv_at(a, b).lo <= v.S_inv(a, b) + slack);
        CHECK(e.S_inv_at(a, b).hi >= v.S_inv(a, b) - slack);
      }
    CHECK(e.epsilon.lo <= v.epsilon + slack);
    CHECK(e.epsilon.hi >= v.epsilon - slack);
  }
}

TEST_CASE("box enclosures contain the values at random members of the box", "[interval_ldu]") {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 3, m = n + trial % 4;
    BoxTrial trial_box(gen, n, m, 0.02, 0.15, SInverse::Enclose);
    if (!trial_box.ok) continue;
    const Problem& p = trial_box.p;
    const Eigen::VectorXd &lo = trial_box.lo, &hi = trial_box.hi;
    const LduBoxEnclosure& box = trial_box.box;
    for (int s = 0; s < 200; ++s) {
      Eigen::VectorXd lambda(m);
      for (int j = 0; j < m; ++j) lambda(j) = lo(j) + u(gen) * (hi(j) - lo(j));
      if (s == 0) lambda = lo;  // a vertex
      const PointValues v = point_values(p, lambda);
      REQUIRE(v.status == StStatus::Exists);
      // The point values carry rounding errors of ~1e-15; the enclosure must contain them up
      // to that level (the exact values are contained by construction).
      const double slack = 1e-12;
      for (int k = 0; k < n; ++k) {
        CHECK(box.D[static_cast<std::size_t>(k)].lo <= v.D(k) + slack);
        CHECK(box.D[static_cast<std::size_t>(k)].hi >= v.D(k) - slack);
        CHECK(box.minors[static_cast<std::size_t>(k)].lo <= v.minors(k) + slack);
        CHECK(box.minors[static_cast<std::size_t>(k)].hi >= v.minors(k) - slack);
      }
      for (int i = 0; i + 1 < n; ++i) {
        CHECK(box.margins[static_cast<std::size_t>(i)].lo <= v.margins(i) + slack);
        CHECK(box.margins[static_cast<std::size_t>(i)].hi >= v.margins(i) - slack);
      }
      CHECK(box.epsilon.lo <= v.epsilon + slack);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          CHECK(box.S_inv_at(a, b).lo <= v.S_inv(a, b) + slack);
          CHECK(box.S_inv_at(a, b).hi >= v.S_inv(a, b) - slack);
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
    const LduBoxEnclosure& box = ldu.enclose(lo.data(), hi.data(), SInverse::Skip);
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
  const LduBoxEnclosure box = ldu.enclose(lambda.data(), lambda.data(), SInverse::Skip);
  const PointValues v = point_values(p, lambda);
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
  const LduBoxEnclosure& box = ldu.enclose(lo, hi, SInverse::Skip);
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

TEST_CASE("the vertex minimum of every leading minor equals a brute-force minimum over all vertices",
          "[interval_ldu]") {
  // Second method: each of the 2^m vertices' k×k determinant by Eigen's LU, n = 1 included,
  // boxes of unequal widths, m up to 11.
  std::mt19937_64 gen(2026);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 4, m = n + trial % 8;
    const Problem p = random_problem(gen, n, m);
    Eigen::VectorXd lo(m), hi(m);
    for (int j = 0; j < m; ++j) {
      lo(j) = 0.2 + 0.7 * u(gen);
      hi(j) = lo(j) + 0.8 * u(gen);
    }
    const MinorBoxMinimum mm = leading_minor_box_minimum(p.B, p.K, lo, hi);
    for (int k = 1; k <= n; ++k) {
      double brute = std::numeric_limits<double>::infinity(), scale = 0.0;
      for (std::uint32_t v = 0; v < (1u << m); ++v) {
        Eigen::VectorXd lambda(m);
        for (int j = 0; j < m; ++j) lambda(j) = (v & (1u << j)) ? hi(j) : lo(j);
        const double d = product(p.B, lambda, p.K).topLeftCorner(k, k).determinant();
        brute = std::min(brute, d);
        scale = std::max(scale, std::abs(d));
      }
      const Interval bound = mm.minimum[static_cast<std::size_t>(k - 1)];
      const double tol = 1e-12 * std::max(1.0, scale);
      CHECK(bound.lo <= brute + tol);
      CHECK(bound.hi >= brute - tol);
      CHECK(bound.hi - bound.lo <= tol);
    }
  }
}

TEST_CASE("the pieces of epsilon: their minimum is the margin, their enclosures contain values and slopes",
          "[interval_ldu]") {
  // Second method: the point factorization's T at members of the box; the slopes by central
  // differences of the point values.  n = 1 (no piece) to 6, m up to 3 more than n.
  std::mt19937_64 gen(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 48; ++trial) {
    const int n = 1 + trial % 6, m = n + trial % 4;
    BoxTrial trial_box(gen, n, m, 0.01, 0.1, SInverse::Skip, true);
    if (!trial_box.ok) continue;
    const Problem& p = trial_box.p;
    const IntervalLdu& ldu = trial_box.ldu;
    const Eigen::VectorXd &lo = trial_box.lo, &hi = trial_box.hi;
    const LduBoxEnclosure& box = trial_box.box;
    const std::vector<DominancePiece> pieces = ldu.dominance_pieces();
    INFO("trial " << trial << ", n = " << n << ", m = " << m);
    // Every sign pattern of every row, less those T's proven signs exclude.
    std::size_t expected = 0;
    for (int i = 0; i + 1 < n; ++i) {
      std::size_t patterns = 1;
      for (int k = i + 1; k < n; ++k) {
        const Interval& t = box.T_at(i, k);
        patterns *= (t.lo > 0.0 || t.hi < 0.0) ? 1 : 2;
      }
      expected += patterns;
    }
    CHECK(pieces.size() == expected);
    auto piece_at = [&](const DominancePiece& f, const Eigen::VectorXd& lambda) {
      const PointValues v = point_values(p, lambda);
      double value = 1.0;
      for (int k = f.row + 1; k < n; ++k) value -= (((f.negative >> (k - f.row - 1)) & 1u) ? -1.0 : 1.0) * v.T(f.row, k);
      return value;
    };
    for (int s = 0; s < 50; ++s) {
      Eigen::VectorXd lambda(m);
      for (int j = 0; j < m; ++j) lambda(j) = lo(j) + u(gen) * (hi(j) - lo(j));
      const PointValues v = point_values(p, lambda);
      REQUIRE(v.status == StStatus::Exists);
      const double slack = 1e-12;
      // min over the pieces of row i is m_i: the excluded patterns never attain it.
      for (int i = 0; i + 1 < n; ++i) {
        double smallest = INFINITY;
        for (const DominancePiece& f : pieces)
          if (f.row == i) smallest = std::min(smallest, piece_at(f, lambda));
        CHECK(smallest == Approx(v.margins(i)).margin(1e-12));
      }
      for (const DominancePiece& f : pieces) {
        const double value = piece_at(f, lambda);
        CHECK(f.value.lo <= value + slack);
        CHECK(f.value.hi >= value - slack);
        // The slope along λ_j lies in the gradient enclosure (a small step inside the box).
        for (int j = 0; j < m; ++j) {
          const double h = 1e-6 * (hi(j) - lo(j));
          if (!(h > 0.0) || lambda(j) - h < lo(j) || lambda(j) + h > hi(j)) continue;
          Eigen::VectorXd a = lambda, b = lambda;
          a(j) -= h;
          b(j) += h;
          const double slope = (piece_at(f, b) - piece_at(f, a)) / (2.0 * h);
          const Interval& g = f.gradient[static_cast<std::size_t>(j)];
          CHECK(g.lo <= slope + 1e-5 * (1.0 + std::fabs(slope)));
          CHECK(g.hi >= slope - 1e-5 * (1.0 + std::fabs(slope)));
        }
      }
      ++checked;
    }
  }
  CHECK(checked > 1000);
}

TEST_CASE("centred scalars and the minors of a matrix built from T and S^-1 contain the point values",
          "[interval_ldu]") {
  // Second method: Y(λ) = c·I + G ∘ (S⁻¹ + S⁻¹ T + Tᵀ S⁻¹) (symmetric; G a fixed symmetric
  // weight, ∘ entrywise) from the point factorization at members of the box; its leading
  // minors by Eigen's determinant.  A proven positive status implies Y ≻ 0 at every member.
  std::mt19937_64 gen(57);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0, proven = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 4, m = n + trial % 3;
    BoxTrial trial_box(gen, n, m, 0.01, 0.1, SInverse::Enclose);
    if (!trial_box.ok) continue;
    const Problem& p = trial_box.p;
    const IntervalLdu& ldu = trial_box.ldu;
    const Eigen::VectorXd &lo = trial_box.lo, &hi = trial_box.hi;
    Eigen::MatrixXd G = Eigen::MatrixXd::NullaryExpr(n, n, [&](Eigen::Index, Eigen::Index) { return u(gen) - 0.5; });
    G = (G + G.transpose()).eval();
    const double shift = trial % 2 == 0 ? 2.0 : 0.1;
    auto point_Y = [&](const Eigen::MatrixXd& S, const Eigen::MatrixXd& T) {
      const Eigen::MatrixXd inner = S + S * T + T.transpose() * S;
      return Eigen::MatrixXd(shift * Eigen::MatrixXd::Identity(n, n) + G.cwiseProduct(inner));
    };
    std::vector<CentredScalar> Y(static_cast<std::size_t>(n * n), ldu.constant(Interval(0.0)));
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        CentredScalar inner = ldu.S_inv_scalar(a, b);
        for (int q = 0; q < n; ++q)
          inner = inner + ldu.S_inv_scalar(a, q) * ldu.T_scalar(q, b) + ldu.T_scalar(q, a) * ldu.S_inv_scalar(q, b);
        Y[static_cast<std::size_t>(a * n + b)] =
            ldu.constant(Interval(a == b ? shift : 0.0)) + ldu.constant(Interval(G(a, b))) * inner;
      }
    std::vector<CentredScalar> minors;
    const PivotStatus status = ldu.minors_of(Y, n, minors);
    INFO("trial " << trial << ", n = " << n << ", m = " << m);
    REQUIRE(!minors.empty());
    if (status == PivotStatus::Positive) ++proven;
    for (int s = 0; s < 40; ++s) {
      Eigen::VectorXd lambda(m);
      for (int j = 0; j < m; ++j) lambda(j) = s == 0 ? lo(j) : lo(j) + u(gen) * (hi(j) - lo(j));
      const PointValues v = point_values(p, lambda);
      REQUIRE(v.status == StStatus::Exists);
      Eigen::MatrixXd T = v.T;
      T.diagonal().setOnes();
      T.triangularView<Eigen::StrictlyLower>().setZero();
      const Eigen::MatrixXd y = point_Y(v.S_inv, T);
      for (std::size_t k = 0; k < minors.size(); ++k) {
        const auto kk = static_cast<Eigen::Index>(k + 1);
        const double det = y.topLeftCorner(kk, kk).determinant();
        const double slack = 1e-10 * (1.0 + std::fabs(det));
        CHECK(minors[k].value().lo <= det + slack);
        CHECK(minors[k].value().hi >= det - slack);
      }
      if (status == PivotStatus::Positive)
        CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(y, Eigen::EigenvaluesOnly).eigenvalues()(0) > 0.0);
      ++checked;
    }
  }
  CHECK(checked > 600);
  CHECK(proven > 5);
}
