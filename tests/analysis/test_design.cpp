// Designs: orderings agree with analysing the permuted scenario, null-space allocations are
// right inverses, the cheap p* is an upper estimate of the rigorous one, and the searches find
// the optimum of problems whose optimum is known in closed form.
#include <numeric>
#include <random>

#include <catch2/catch.hpp>

#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "model/scenario_template.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "model/input_error.hpp"
#include "model/allocation.hpp"
#include "solvers/interval_ldu.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

TEST_CASE("ordering search returns the p* of the permuted scenario analysed directly", "[design]") {
  const Scenario s = load_preset("bantam");
  DesignOptions o;
  o.allocation = false;
  o.validate = false;
  const DesignResult r = design(s, o);
  REQUIRE(r.orderings.size() == 6);
  for (const OrderingResult& ord : r.orderings) {
    const Scenario t = permute_scenario(s, ord.order);
    const PStarResult direct = EnvelopeAnalyzer(t).p_star(BoxCondition::Dominance, o.p_star);
    if (ord.proven) {
      CHECK(direct.p_star == ord.p_star.p_star);
      CHECK(direct.p_fail == ord.p_star.p_fail);
    } else {
      CHECK(direct.p_star < ord.p_star_bound);
    }
  }
}

TEST_CASE("the orderings proven best-first give the best ordering of an exhaustive search, and every bound holds",
          "[design]") {
  // Second method: the rigorous p* of every ordering, each computed directly on the permuted
  // scenario; n = 1 (one ordering) to 4 (24 orderings), random B.
  std::mt19937_64 gen(404);
  std::normal_distribution<double> z(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 1 + trial % 4, m = n + 1 + trial % 3;
    Scenario s = testing::shaped_loop(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) s.B(i, j) = (j % n == i ? 1.0 : 0.0) + 0.45 * z(gen);
    s.B_hat = s.B;
    validate_scenario(s);
    DesignOptions o;
    o.allocation = false;
    o.validate = false;
    const DesignResult r = design(s, o);
    INFO("trial " << trial << ", n = " << n << ", m = " << m);
    REQUIRE(!r.orderings.empty());
    CHECK_FALSE(r.orderings_budget_exhausted);
    double best = -1.0;
    int best_index = -1;
    for (std::size_t k = 0; k < r.orderings.size(); ++k) {
      const OrderingResult& ord = r.orderings[k];
      const PStarResult direct = EnvelopeAnalyzer(permute_scenario(s, ord.order)).p_star(BoxCondition::Dominance);
      const double v = direct.status == PStarStatus::FailsAtNominal ? 0.0 : direct.p_star;
      if (v > best) {
        best = v;
        best_index = static_cast<int>(k);
      }
      CHECK(v < ord.p_star_bound);  // the bound is proven
      if (ord.proven) CHECK(ord.p_star.p_star == direct.p_star);
    }
    CHECK(r.best_ordering == best_index);
    CHECK(r.orderings[static_cast<std::size_t>(r.best_ordering)].proven);
    // Every ordering left unproven has a bound at most the best: it cannot win.
    for (const OrderingResult& ord : r.orderings)
      if (!ord.proven) CHECK(ord.p_star_bound <= best);
    // A budget of one proof: the best proven of one, flagged when others could still win.
    o.max_ordering_proofs = 1;
    const DesignResult one = design(s, o);
    CHECK(one.orderings_proven == 1);
    const OrderingResult& first = one.orderings[static_cast<std::size_t>(one.best_ordering)];
    REQUIRE(first.proven);
    const double first_value = first.p_star.status == PStarStatus::FailsAtNominal ? 0.0 : first.p_star.p_star;
    bool could_win = false;
    for (const OrderingResult& ord : one.orderings)
      if (!ord.proven && ord.p_star_bound > first_value) could_win = true;
    CHECK(one.orderings_budget_exhausted == could_win);
    if (could_win) CHECK_THAT(one.orderings_message, Catch::Contains("budget of 1 proofs ran out"));
  }
}

TEST_CASE("the ordering search finds the ordering of a closed-form optimum", "[design]") {
  // B = I, K = [[1, 0], [c, 1]]: X = diag(λ) K is lower triangular, T12 = −c λ2/λ1 and
  // ε = 1 − c (1+p)/(1−p) at the worst corner, so p* = (1 − c)/(1 + c) as given.  In the
  // order (1, 0), X' = P X Pᵀ is upper triangular with T'12 = c: ε = 1 − c for every λ, so the
  // reordered p* reaches the search limit.
  const double c = 0.5;
  Scenario s = testing::small_2x4();
  s.B = s.B_hat = Eigen::Matrix2d::Identity();
  s.theta_hat.theta1 = Eigen::Vector2d(10.0, 11.0);
  s.theta_hat.theta2 = Eigen::Vector2d(5.0, 5.0);
  s.theta_true = s.theta_hat;
  s.uncertainty.theta1 = s.uncertainty.theta2 = RelativeBounds::symmetric(Eigen::Vector2d::Constant(0.1));
  s.controller.allocation = (Eigen::MatrixXd(2, 2) << 1.0, 0.0, c, 1.0).finished();
  validate_scenario(s);
  DesignOptions o;
  o.allocation = false;
  o.validate = false;
  const DesignResult r = design(s, o);
  const double exact = (1.0 - c) / (1.0 + c);
  CHECK(r.nominal_p_star <= exact);
  CHECK(r.nominal_p_star >= exact - o.p_star.tolerance);
  CHECK(r.best_kind == DesignKind::Ordering);
  CHECK(r.best_order == std::vector<int>{1, 0});
  CHECK(r.best_p_star == o.p_star.max_deviation);
  CHECK(r.status == DesignStatus::Improved);
}

TEST_CASE("permuting the states conjugates X by P and leaves epsilon-free quantities alone", "[design]") {
  const Scenario s = load_preset("bantam");
  const std::vector<int> order{2, 0, 1};
  const Eigen::MatrixXd P = permutation_matrix(order);
  const Scenario t = permute_scenario(s, order);
  PointEvaluator a(s), b(t);
  const Eigen::VectorXd lambda = Eigen::VectorXd::LinSpaced(s.m(), 0.8, 1.2);
  a.evaluate(lambda);
  b.evaluate(lambda);
  CHECK((b.X() - P * a.X() * P.transpose()).norm() < 1e-12);
  CHECK((t.gains.k_s - P * s.gains.k_s).norm() == 0.0);
  CHECK((t.gains.beta - P * s.gains.beta).norm() == 0.0);
  CHECK(permute_scenario(t, {1, 2, 0}).A.isApprox(s.A));  // the inverse permutation restores it
  CHECK_THROWS_AS(permutation_matrix({0, 0, 1}), InputError);
}

TEST_CASE("K = pinv(B_hat) + N Z is a right inverse of B_hat for every Z", "[design]") {
  const Scenario s = load_preset("bantam");
  const Eigen::MatrixXd N = null_space_basis(s.B_hat);
  REQUIRE(N.cols() == s.m() - s.n());
  CHECK((s.B_hat * N).norm() < 1e-12);
  CHECK((N.transpose() * N - Eigen::MatrixXd::Identity(N.cols(), N.cols())).norm() < 1e-12);
  std::mt19937_64 gen(1);
  std::normal_distribution<double> z(0.0, 1.0);
  const Eigen::MatrixXd Z = Eigen::MatrixXd::NullaryExpr(N.cols(), s.n(), [&] { return z(gen); });
  const Eigen::MatrixXd K = allocation_matrix(s) + N * Z;
  CHECK((s.B_hat * K - Eigen::MatrixXd::Identity(s.n(), s.n())).norm() < 1e-10);
}

TEST_CASE("the vertex p* never falls below the rigorous p* (it is optimistic)", "[design]") {
  const Scenario s = load_preset("bantam");
  const Eigen::MatrixXd K = allocation_matrix(s);
  PStarOptions po;
  const double tol = 1e-3;
  const double cheap = vertex_p_star(s.B, K, po.max_deviation, tol);
  const PStarResult rig = p_star_dominance(s.B, K, po);
  CHECK(rig.p_star <= cheap + tol);
}

TEST_CASE("the allocation search reaches the closed-form optimum and verifies it", "[design]") {
  // B = [[1, 0, .5, .2], [0, 1, −.5, .1]]: K = [[1, 0], [0, 1], [0, 0], [0, 0]] is a right inverse
  // of B̂ = B with X(λ) = diag(λ1, λ2), T = I and ε = 1 on every box, so the optimum p* is the
  // search limit; the pseudoinverse K = B̂⁺ stays below it.
  const Scenario s = testing::small_2x4();
  DesignOptions o;
  o.orderings = false;
  o.validate = false;
  o.optimizer.global_max_evaluations = 150;
  o.optimizer.local_max_evaluations = 50;
  const DesignResult r = design(s, o);
  REQUIRE(r.allocation);
  const AllocationResult& a = *r.allocation;
  // The reported K is a right inverse of B̂ and its p* is the rigorous one.
  CHECK((s.B_hat * a.K - Eigen::MatrixXd::Identity(s.n(), s.n())).norm() < 1e-10);
  CHECK(a.p_star.p_star == p_star_dominance(s.B, a.K, o.p_star).p_star);
  CHECK(r.nominal_p_star < o.p_star.max_deviation);
  CHECK(a.p_star.status == PStarStatus::BeyondMaximum);
  CHECK(r.best_p_star == o.p_star.max_deviation);
  CHECK(r.best_kind == DesignKind::Allocation);
  // Independently of the interval proof: ε > 0 at random points of the box at the optimum.
  PointEvaluator ev(s.B, a.K);
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(1.0 - r.best_p_star, 1.0 + r.best_p_star);
  int failed = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::VectorXd lambda = Eigen::VectorXd::NullaryExpr(s.m(), [&] { return u(gen); });
    if (!ev.evaluate(lambda).dominance_passed()) ++failed;
  }
  CHECK(failed == 0);
}

TEST_CASE("a scenario beyond the interval analysis's size is bad input before any work, naming plant.B",
          "[design][box]") {
  // 33 arrays: one more than the interval LDU and the branch and bound take.
  const int beyond = kMaxIntervalParameters + 1;
  const Scenario wide = scenario_template(3, beyond).scenario;
  REQUIRE(wide.m() == beyond);
  CHECK_THROWS_AS(require_box_analysis_size(wide), InputError);
  CHECK_THROWS_WITH(design(wide, DesignOptions{}), Catch::Contains("plant.B") && Catch::Contains("33 arrays") &&
                                                     Catch::Contains("m <= 32"));
  CHECK_THROWS_WITH(EnvelopeAnalyzer{wide}, Catch::Contains("plant.B"));
  // 32 arrays and 6 states are inside.
  CHECK_NOTHROW(require_box_analysis_size(scenario_template(6, kMaxIntervalParameters).scenario));
  CHECK_THROWS_AS(require_box_analysis_size(scenario_template(7, 16).scenario), InputError);
}

TEST_CASE("design of a wide aircraft (17 arrays): vertex bounds from a descent, every p* proven", "[design][box]") {
  // Beyond 12 arrays the vertex bounds and the search's estimate use the vertex a descent finds
  // (2^17 vertices per test would be too many); the reported p* are proven as always.
  Scenario s = testing::shaped_loop(3, 17);
  DesignOptions o;
  o.validate = false;
  o.optimizer.global_max_evaluations = 40;
  o.optimizer.local_max_evaluations = 20;
  o.p_star.tolerance = 1e-2;
  o.max_ordering_proofs = 3;
  const DesignResult r = design(s, o);
  REQUIRE(r.orderings.size() == 6);
  CHECK(r.orderings_proven >= 1);
  CHECK(r.orderings_proven <= 3);
  CHECK_THAT(r.orderings_message, Catch::Contains("descent"));
  // Second method: the certification of the scenario as given proves the same nominal p*.
  const EnvelopeAnalyzer analyzer(s);
  const PStarResult direct = analyzer.p_star(BoxCondition::Dominance, o.p_star);
  CHECK(r.nominal_p_star == direct.p_star);
  // A bound is proven: no ordering's proven p* reaches its bound.
  for (const OrderingResult& ord : r.orderings)
    if (ord.proven && ord.p_star.status == PStarStatus::Bracketed) CHECK(ord.p_star.p_star < ord.p_star_bound);
  CHECK(r.best_p_star >= r.nominal_p_star);
}
