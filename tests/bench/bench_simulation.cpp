// Cost of one 10 s simulation of bantam at the default step and of the 20-case study.
#include <benchmark/benchmark.h>

#include <thread>

#include "analysis/monte_carlo.hpp"
#include "analysis/simulation.hpp"
#include "model/scenario_io.hpp"

using namespace sjacert;

namespace {

void BM_Simulation10s(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  SimulationOptions o;
  o.settings.horizon = 10.0;
  o.recording = state.range(0) != 0 ? SeriesRecording::Record : SeriesRecording::Off;
  for (auto _ : state) {
    SimulationResult r = simulate(s, s.theta_hat, o);
    benchmark::DoNotOptimize(r.summary.final_error);
  }
  const double steps = o.settings.horizon / o.settings.step;
  state.counters["steps"] = steps;
  state.counters["time_per_step"] = benchmark::Counter(steps, benchmark::Counter::kIsIterationInvariantRate |
                                                                     benchmark::Counter::kInvert);
}
BENCHMARK(BM_Simulation10s)->Arg(0)->Arg(1)->ArgName("record")->Unit(benchmark::kMillisecond);

void BM_MonteCarlo20Cases(benchmark::State& state) {
  const Scenario s = load_preset("bantam");  // the preset's 20 s horizon
  MonteCarloOptions o = monte_carlo_options(load_preset_configuration("bantam").run);
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    MonteCarloResult r = run_monte_carlo(s, o);
    benchmark::DoNotOptimize(r.converged);
  }
}
BENCHMARK(BM_MonteCarlo20Cases)
    ->Arg(1)
    ->Arg(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())))
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
