// Cost of one objective evaluation of `sjacert optimize`: the 32-case training study of bantam
// (20 s horizon, RK4 at 1 ms) and its cost, i.e. what each step of the search costs.
#include <benchmark/benchmark.h>

#include <thread>

#include "analysis/optimization/gain_optimization.hpp"
#include "model/scenario_io.hpp"

using namespace sjacert;

namespace {

void BM_GainObjective32Cases(benchmark::State& state) {
  const Configuration c = load_preset_configuration("bantam");
  GainOptimizationOptions o = gain_optimization_options(c.run);
  o.problem.train_cases = 32;
  o.threads = static_cast<int>(state.range(0));
  const Tuning t = scenario_tuning(c.scenario);
  const CostScales scales;  // the cost's arithmetic does not depend on them
  for (auto _ : state) {
    const CaseSetCost cost = training_cost(c.scenario, o, t, scales);
    benchmark::DoNotOptimize(cost.cost);
  }
  state.counters["cases"] = 32;
}
BENCHMARK(BM_GainObjective32Cases)
    ->Arg(1)
    ->Arg(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())))
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
