// Counts heap allocations in the fast point path used by the box analysis: PointEvaluator's
// evaluate() and beta_required() must not allocate once constructed (and warmed up with the
// samples).  This executable replaces the global operator new, so it is kept apart.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "analysis/certification.hpp"
#include "analysis/point_evaluator.hpp"
#include "model/scenario_io.hpp"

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

TEST_CASE("the point evaluator and its beta bound do not allocate", "[analysis][alloc][fast]") {
  const Scenario s = load_preset("bantam");
  const DisturbanceSamples samples = sample_disturbances(s);
  PointEvaluator ev(s);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> d(0.8, 1.2);
  Eigen::VectorXd lambda = Eigen::VectorXd::Ones(s.m());
  ev.evaluate(lambda);
  ev.beta_required(samples);  // first use with these samples sizes the buffer
  double sink = 0.0;
  const long before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) {
    for (Eigen::Index j = 0; j < lambda.size(); ++j) lambda(j) = d(rng);
    const PointAnalysis& p = ev.evaluate(lambda);
    sink += p.epsilon;
    if (k % 10 == 0) sink += ev.beta_required(samples);
  }
  CHECK(g_allocations.load() - before == 0);
  CHECK(std::isfinite(sink));
}
