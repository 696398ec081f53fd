// Counts heap allocations in the simulation hot loop: the closed-loop right-hand side and the
// integrator steps must not allocate once constructed.  (The test_no_allocation executable
// counts allocations with a replaced global operator new, tests/support/allocation_counter.cpp.)
#include <catch2/catch.hpp>

#include "support/allocation_counter.hpp"

#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/closed_loop.hpp"
#include "analysis/simulation/linear_split.hpp"
#include "solvers/exponential_integrator.hpp"
#include "solvers/ode.hpp"
#include "support/scenarios.hpp"


using namespace sjacert;

TEST_CASE("the closed-loop right-hand side and the steppers do not allocate", "[analysis][alloc]") {
  const Scenario s = testing::bantam();
  ClosedLoop loop(s, s.theta_hat);
  Eigen::VectorXd y = loop.initial_state(), k1(y.size());
  Rk4Stepper rk4(y.size());
  DormandPrince54Stepper dp(y.size(), {});
  const long before = heap_allocations();
  double t = 0.0;
  for (int k = 0; k < 2000; ++k, t += 1e-3) {
    loop.derivative(t, y, k1);
    if (k % 2) rk4.step(loop, t, 1e-3, k1, y);
    else dp.step(loop, t, 1e-3, t + 1e-3, k1, y);
  }
  CHECK(heap_allocations() - before == 0);
  CHECK(y.allFinite());
}

TEST_CASE("the exponential stepping of the closed loop does not allocate", "[analysis][alloc][exponential]") {
  // A guard pattern's step matrices are formed once, at its first occurrence; after that the
  // right-hand side, the pattern lookup and the ETD2RK step allocate nothing.
  const Scenario s = testing::bantam();
  ClosedLoop loop(s, s.theta_hat);
  ClosedLoopLinearSplit split(s, s.theta_hat, 1e-3);
  Eigen::VectorXd y = loop.initial_state(), k1(y.size());
  Etd2rkStepper stepper(y.size());
  auto run = [&](int steps) {
    for (int k = 0; k < steps; ++k) {
      const double t = 1e-3 * k;
      loop.derivative(t, y, k1);
      const PatternSplit& part = split.split(loop.signals().clipped);
      stepper.step(loop, t, part.L, part.step, k1, y);
    }
  };
  run(10);
  REQUIRE(split.patterns() == 1);
  const long before = heap_allocations();
  run(2000);
  CHECK(heap_allocations() - before == 0);
  CHECK(split.patterns() == 1);
  CHECK(y.allFinite());
}

TEST_CASE("the batched kernel does not allocate per step", "[analysis][alloc][batch]") {
  // A run allocates its inputs, results and threads, a fixed number for a given case count; the
  // stepping itself allocates nothing, so doubling the horizon leaves the count unchanged.  For
  // the sizes without compile-time specialization each group of lanes allocates its workspace
  // once, which the same comparison covers.
  for (const Scenario& s : {testing::bantam(), testing::unstable_scalar().scenario}) {
    const std::vector<SjaParameters> cases(10, s.theta_hat);
    auto allocations = [&](double horizon) {
      BatchSimulationOptions o;
      o.simulation.horizon = horizon;
      o.threads = 1;
      const BatchSimulator sim(s, o);
      const long before = heap_allocations();
      const BatchSimulationResult r = sim.run(cases);
      const long count = heap_allocations() - before;
      CHECK(r.cases.size() == cases.size());
      return count;
    };
    CHECK(allocations(0.5) == allocations(1.0));
  }
}
