// Counts heap allocations in the fast point path used by the box analysis: PointEvaluator's
// evaluate() and beta_required() must not allocate once constructed (and warmed up with the
// samples).  Allocations are counted by tests/support/allocation_counter.cpp.
#include <catch2/catch.hpp>

#include "support/allocation_counter.hpp"

#include <random>

#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "model/scenario_io.hpp"
#include "support/scenarios.hpp"


using namespace sjacert;

TEST_CASE("the point evaluator and its beta bound do not allocate", "[analysis][alloc][fast]") {
  // The paper's n = 3 (fixed-size ζ kernel) and n = 2 (dynamic kernel and eigenvalue solver).
  const Scenario s = GENERATE(as<Scenario>{}, load_preset("bantam"), testing::small_2x4());
  INFO(s.name);
  const ZetaBlocks samples(sample_disturbances(s));
  PointEvaluator ev(s);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> d(0.8, 1.2);
  Eigen::VectorXd lambda = Eigen::VectorXd::Ones(s.m());
  ev.evaluate(lambda);
  ev.beta_required(samples);  // first use with these blocks sizes the workspace
  double sink = 0.0;
  const long before = heap_allocations();
  for (int k = 0; k < 1000; ++k) {
    for (Eigen::Index j = 0; j < lambda.size(); ++j) lambda(j) = d(rng);
    const PointAnalysis& p = ev.evaluate(lambda);
    sink += p.epsilon;
    if (k % 10 == 0) sink += ev.beta_required(samples);
  }
  CHECK(heap_allocations() - before == 0);
  CHECK(std::isfinite(sink));
}
