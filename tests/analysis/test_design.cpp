// Designs: orderings agree with analysing the permuted scenario, null-space allocations are
// right inverses, the cheap p* is an upper estimate of the rigorous one.
#include <numeric>
#include <random>

#include <catch2/catch.hpp>

#include "analysis/design.hpp"
#include "analysis/point_evaluator.hpp"
#include "model/input_error.hpp"
#include "model/allocation.hpp"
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
    CHECK(direct.p_star == ord.p_star.p_star);
    CHECK(direct.p_fail == ord.p_star.p_fail);
  }
  // The identity ordering is the scenario as given.
  CHECK(r.orderings.front().p_star.p_star == r.nominal_p_star);
  CHECK(r.best_p_star >= r.nominal_p_star);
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

TEST_CASE("the allocation search verifies its design and never reports a worse one", "[design]") {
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
  CHECK(r.best_p_star >= r.nominal_p_star);
}
