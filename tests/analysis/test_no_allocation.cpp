// Counts heap allocations in the simulation hot loop: the closed-loop right-hand side and the
// integrator steps must not allocate once constructed.  (This executable replaces the global
// operator new, so it is kept apart from the other tests.)
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "analysis/closed_loop.hpp"
#include "solvers/ode.hpp"
#include "support/scenarios.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace sjacert;

TEST_CASE("the closed-loop right-hand side and the steppers do not allocate", "[analysis][alloc]") {
  const Scenario s = testing::bantam();
  ClosedLoop loop(s, s.theta_hat);
  Eigen::VectorXd y = loop.initial_state(), k1(y.size());
  Rk4Stepper rk4(y.size());
  DormandPrince54Stepper dp(y.size(), {});
  const long before = g_allocations.load();
  double t = 0.0;
  for (int k = 0; k < 2000; ++k, t += 1e-3) {
    loop.derivative(t, y, k1);
    if (k % 2) rk4.step(loop, t, 1e-3, k1, y);
    else dp.step(loop, t, 1e-3, t + 1e-3, k1, y);
  }
  CHECK(g_allocations.load() - before == 0);
  CHECK(y.allFinite());
}
