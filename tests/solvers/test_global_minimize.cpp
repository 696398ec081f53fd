// The NLopt wrapper: finds known minima, keeps stopping criteria, rethrows the objective's own
// exception type.
#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "model/enum_names.hpp"
#include "solvers/global_minimize.hpp"

using namespace sjacert;

namespace {
struct CustomError : std::runtime_error {
  CustomError() : std::runtime_error("custom") {}
};
}  // namespace

TEST_CASE("DIRECT-L plus polish finds the global minimum of a multimodal function", "[global_minimize]") {
  // Two wells; the deeper one at x = (0.7, −0.4) with value −2.
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const double a = (x - Eigen::Vector2d(-0.5, 0.5)).squaredNorm();
    const double b = (x - Eigen::Vector2d(0.7, -0.4)).squaredNorm();
    return -std::exp(-10 * a) - 2.0 * std::exp(-10 * b);
  };
  int calls = 0;
  auto counted = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    ++calls;
    return f(x);
  };
  const GlobalMinimizeOptions o;
  const auto r = global_minimize(counted, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), o);
  CHECK(r.status != GlobalMinimizeStatus::Failed);
  CHECK(r.f == Approx(-2.0).epsilon(1e-6));
  CHECK(r.x(0) == Approx(0.7).margin(1e-4));
  CHECK(r.x(1) == Approx(-0.4).margin(1e-4));
  // The reported count is the objective's, and the budgets bound it (NLopt sets none itself).
  CHECK(r.evaluations == calls);
  CHECK(calls <= o.global_max_evaluations + o.local_max_evaluations);
}

TEST_CASE("the minimum on the boundary of the box is found", "[global_minimize]") {
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return x.sum(); };
  const auto r = global_minimize(f, Eigen::Vector3d(0, 1, 2), Eigen::Vector3d(1, 2, 3));
  CHECK(r.f == Approx(3.0).epsilon(1e-9));
}

TEST_CASE("zero-width sides are fixed, a point box is evaluated once", "[global_minimize]") {
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return (x(0) - 0.2) * (x(0) - 0.2) + x(1); };
  const auto r = global_minimize(f, Eigen::Vector2d(-1, 5), Eigen::Vector2d(1, 5));
  CHECK(r.x(1) == 5.0);
  CHECK(r.x(0) == Approx(0.2).margin(1e-5));
  const auto p = global_minimize(f, Eigen::Vector2d(1, 5), Eigen::Vector2d(1, 5));
  CHECK(p.evaluations == 1);
  CHECK(p.f == Approx(5.64));
}

TEST_CASE("an exception thrown by the objective is rethrown with its own type", "[global_minimize]") {
  int calls = 0;
  auto f = [&](const Eigen::Ref<const Eigen::VectorXd>& x) -> double {
    if (++calls == 10) throw CustomError();
    return x.squaredNorm();
  };
  CHECK_THROWS_AS(global_minimize(f, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1)), CustomError);
}

TEST_CASE("MLSL is available as the global phase", "[global_minimize]") {
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return (x.array() - 0.25).square().sum(); };
  GlobalMinimizeOptions o;
  o.global = GlobalAlgorithm::MlslLds;
  o.global_max_evaluations = 2000;
  const auto r = global_minimize(f, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), o);
  CHECK(r.f == Approx(0.0).margin(1e-10));
}

// --- inequality constraints -------------------------------------------------------------------
// min (x − 2)² + (y − 1)²  s.t.  x + y ≤ 1: the projection of (2, 1) on the half-plane is (1, 0)
// (KKT: the gradient 2(x − 2, y − 1) = −μ(1, 1) gives x − 2 = y − 1, with x + y = 1), f = 2.
namespace {
ConstrainedValue projection_problem(const Eigen::Ref<const Eigen::VectorXd>& x) {
  ConstrainedValue v;
  v.f = (x(0) - 2.0) * (x(0) - 2.0) + (x(1) - 1.0) * (x(1) - 1.0);
  v.c = Eigen::VectorXd::Constant(1, x(0) + x(1) - 1.0);
  return v;
}
}  // namespace

TEST_CASE("every algorithm pair solves a problem with an active inequality constraint", "[global_minimize]") {
  struct Pair {
    GlobalAlgorithm global;
    LocalAlgorithm local;
    const char* handling;  // of the local phase
  };
  for (const Pair& p : {Pair{GlobalAlgorithm::None, LocalAlgorithm::Cobyla, "native (COBYLA)"},
                        Pair{GlobalAlgorithm::DirectL, LocalAlgorithm::Bobyqa, "augmented Lagrangian around BOBYQA"},
                        Pair{GlobalAlgorithm::Crs2, LocalAlgorithm::Sbplx, "augmented Lagrangian around Sbplx"},
                        Pair{GlobalAlgorithm::Isres, LocalAlgorithm::Cobyla, "native (COBYLA)"}}) {
    GlobalMinimizeOptions o;
    o.global = p.global;
    o.local = p.local;
    o.global_max_evaluations = 400;
    o.local_max_evaluations = 2000;
    o.local_xtol_rel = 1e-10;
    o.constraint_tolerance = 1e-9;
    o.initial_points = {Eigen::Vector2d(-2.0, -2.0)};
    const auto r = constrained_minimize(projection_problem, 1, Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), o);
    INFO(to_string(p.global) << " + " << to_string(p.local) << ": " << r.message);
    CHECK(r.status != GlobalMinimizeStatus::Infeasible);
    CHECK(r.status != GlobalMinimizeStatus::Failed);
    CHECK(r.x(0) == Approx(1.0).margin(1e-3));
    CHECK(r.x(1) == Approx(0.0).margin(1e-3));
    CHECK(r.f == Approx(2.0).margin(1e-3));
    CHECK(r.max_violation <= 1e-9);
    CHECK(r.c.size() == 1);
    CHECK(r.local_constraint_handling == p.handling);
    CHECK(r.evaluations <= 1 + (p.global == GlobalAlgorithm::None ? 0 : 400) + 2000);
  }
}

TEST_CASE("an infeasible problem is reported as such with the least-violating point", "[global_minimize]") {
  // c = 1 + x² > 0 everywhere; the least violation is at x = 0.
  auto g = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return ConstrainedValue{x(0), Eigen::VectorXd::Constant(1, 1.0 + x(0) * x(0))};
  };
  GlobalMinimizeOptions o;
  o.global_max_evaluations = 200;
  o.local = LocalAlgorithm::Cobyla;
  o.local_max_evaluations = 200;
  const auto r = constrained_minimize(g, 1, Eigen::VectorXd::Constant(1, -1.0), Eigen::VectorXd::Constant(1, 2.0), o);
  CHECK(r.status == GlobalMinimizeStatus::Infeasible);
  // The least violation among the evaluated points, whose objective pulls towards x = −1.
  CHECK(r.max_violation == Approx(1.0 + r.x(0) * r.x(0)));
  CHECK(r.x(0) == Approx(0.0).margin(0.05));
}

TEST_CASE("the objective's own exception is rethrown through the augmented Lagrangian", "[global_minimize]") {
  int calls = 0;
  auto g = [&](const Eigen::Ref<const Eigen::VectorXd>& x) -> ConstrainedValue {
    if (++calls == 30) throw CustomError();
    return projection_problem(x);
  };
  GlobalMinimizeOptions o;
  o.local = LocalAlgorithm::Bobyqa;
  CHECK_THROWS_AS(constrained_minimize(g, 1, Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), o), CustomError);
  CHECK(calls == 30);  // nothing is evaluated after the failure
}

TEST_CASE("a wrong number of constraint values is an invalid argument", "[global_minimize]") {
  auto g = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return ConstrainedValue{x(0), Eigen::VectorXd::Zero(2)}; };
  CHECK_THROWS_AS(constrained_minimize(g, 1, Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 1.0)),
                  std::invalid_argument);
}

TEST_CASE("seeded stochastic runs repeat bit for bit; progress sees every evaluation", "[global_minimize]") {
  GlobalMinimizeOptions o;
  o.global = GlobalAlgorithm::Crs2;
  o.global_max_evaluations = 150;
  o.global_population = 12;
  o.local = LocalAlgorithm::Cobyla;
  o.local_max_evaluations = 100;
  o.seed = 42;
  o.reuse_evaluations = true;
  int reported = 0;
  o.progress = [&](const MinimizeProgress& p) {
    ++reported;
    CHECK(p.evaluations == reported);
    CHECK(p.evaluations <= p.budget);
  };
  const auto a = constrained_minimize(projection_problem, 1, Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), o);
  CHECK(reported == a.evaluations);
  o.progress = nullptr;
  const auto b = constrained_minimize(projection_problem, 1, Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), o);
  CHECK(a.x(0) == b.x(0));
  CHECK(a.x(1) == b.x(1));
  CHECK(a.evaluations == b.evaluations);
}

TEST_CASE("a polish without a global phase starts from the best initial point", "[global_minimize]") {
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return (x(0) - 0.3) * (x(0) - 0.3); };
  GlobalMinimizeOptions o;
  o.global = GlobalAlgorithm::None;
  o.local = LocalAlgorithm::Bobyqa;
  o.local_initial_step = 0.05;
  o.initial_points = {Eigen::VectorXd::Constant(1, 0.9), Eigen::VectorXd::Constant(1, 0.25)};
  const auto r = global_minimize(f, Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 1.0), o);
  CHECK(r.x(0) == Approx(0.3).margin(1e-6));
  CHECK(r.global_result == "none");
}

TEST_CASE("with the cap, CRS2 stops at its budget where NLopt's own check would let it run on", "[global_minimize]") {
  // NLopt's CRS2 checks maxeval only after a trial that fails to replace the worst point; on a
  // convex bowl most trials succeed, so without the wrapper's cap a run goes past its budget
  // (with NLopt 2.7, 1-D, population 3: 46 calls on a budget of 44, 70 on 61).  Every budget
  // from the population up to 200 must hold, and the phase then reports maxeval_reached.
  bool overshoots = false;  // without the cap, some budget of the loop below is exceeded
  auto bowl = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return x.squaredNorm(); };
  for (int d = 1; d <= 3; ++d) {
    for (int budget = d + 3; budget <= 200; budget += 7) {
      int calls = 0;
      auto counted = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
        ++calls;
        return bowl(x);
      };
      GlobalMinimizeOptions o;
      o.global = GlobalAlgorithm::Crs2;
      o.global_max_evaluations = budget;
      o.global_population = d + 2;
      o.local = LocalAlgorithm::None;
      o.seed = 7;
      o.global_start = Eigen::VectorXd::Constant(d, 1.5);
      const auto free_run = global_minimize(bowl, Eigen::VectorXd::Constant(d, -1.0), Eigen::VectorXd::Constant(d, 2.0), o);
      overshoots = overshoots || free_run.evaluations > budget;
      o.cap_crs2_evaluations = true;
      const auto r = global_minimize(counted, Eigen::VectorXd::Constant(d, -1.0), Eigen::VectorXd::Constant(d, 2.0), o);
      INFO("d = " << d << ", budget " << budget);
      CHECK(calls <= budget);
      CHECK(r.evaluations == calls);
      CHECK(r.status != GlobalMinimizeStatus::Failed);
      if (calls == budget) CHECK(r.global_result == "maxeval_reached");
    }
  }
  CHECK(overshoots);  // the cap is needed (NLopt 2.7)
  // The same cap holds for CRS2 inside the augmented Lagrangian (a constrained run).
  for (int budget = 10; budget <= 120; budget += 11) {
    int calls = 0;
    auto g = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
      ++calls;
      return projection_problem(x);
    };
    GlobalMinimizeOptions o;
    o.global = GlobalAlgorithm::Crs2;
    o.global_max_evaluations = budget;
    o.global_population = 4;
    o.local = LocalAlgorithm::None;
    o.seed = 3;
    o.cap_crs2_evaluations = true;
    const auto r = constrained_minimize(g, 1, Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), o);
    INFO("constrained, budget " << budget);
    CHECK(calls <= budget);
    CHECK(r.evaluations == calls);
  }
}

TEST_CASE("the search budget: the phases share it, CRS2 and ISRES populations fit half the global phase",
          "[global_minimize]") {
  // The rule stated in global_minimize.hpp, checked as its properties over a grid.
  for (const GlobalAlgorithm g : {GlobalAlgorithm::DirectL, GlobalAlgorithm::MlslLds, GlobalAlgorithm::Crs2,
                                  GlobalAlgorithm::Isres, GlobalAlgorithm::None})
    for (const LocalAlgorithm l : {LocalAlgorithm::NelderMead, LocalAlgorithm::Cobyla, LocalAlgorithm::None})
      for (int d = 1; d <= 9; d += 4)
        for (int budget : {3, 10, 41, 200, 5000})
          for (double share : {0.25, 0.5, 0.8}) {
            INFO(to_string(g) << " + " << to_string(l) << ", d = " << d << ", budget " << budget << ", share " << share);
            const SearchBudget b = search_budget(g, l, d, budget, share);
            const int after_start = budget - 1;
            CHECK(b.global_max_evaluations >= 1);
            if (l == LocalAlgorithm::None) {
              CHECK(b.local_max_evaluations == 0);
              CHECK(b.global_max_evaluations == after_start);
            } else if (g == GlobalAlgorithm::None) {
              CHECK(b.global_max_evaluations == 1);
              CHECK(b.local_max_evaluations == after_start);
            } else {
              // round(share · budget) evaluations up to the end of the global phase, the start included.
              const int global_end = static_cast<int>(std::floor(share * budget + 0.5));
              CHECK(b.global_max_evaluations == std::max(1, global_end - 1));
              CHECK(b.local_max_evaluations >= 1);
              if (global_end - 1 >= 1 && global_end < budget)
                CHECK(b.global_max_evaluations + b.local_max_evaluations == after_start);
            }
            const int own = g == GlobalAlgorithm::Crs2 ? 10 * (d + 1) : g == GlobalAlgorithm::Isres ? 20 * (d + 1) : 0;
            CHECK(default_population(g, d) == own);
            if (own == 0 || own <= b.global_max_evaluations / 2) {
              CHECK(b.global_population == 0);  // NLopt's own population fits
            } else {
              CHECK(b.global_population >= d + 2);  // a simplex and one point to reflect
              CHECK(b.global_population == std::max(d + 2, b.global_max_evaluations / 2));
              CHECK(b.global_population < own);
            }
          }
  // Another start count moves the split by as much.
  const SearchBudget one = search_budget(GlobalAlgorithm::Crs2, LocalAlgorithm::Bobyqa, 3, 400, 0.5);
  const SearchBudget three = search_budget(GlobalAlgorithm::Crs2, LocalAlgorithm::Bobyqa, 3, 400, 0.5, 3);
  CHECK(one.global_max_evaluations == three.global_max_evaluations + 2);
  CHECK(one.local_max_evaluations == three.local_max_evaluations);
}
