// Cost of one point of the attraction-region sweep (the certified radius, the basin with 16
// directions) and of the whole 13-scale sweep, on bantam without the gust (with the gust the
// guard is reached by the gust alone and there is no certified set to compute).
#include <benchmark/benchmark.h>

#include <thread>

#include "analysis/region/attraction_region.hpp"
#include "analysis/region/basin.hpp"
#include "analysis/region/region_sweep.hpp"
#include "model/scenario_io.hpp"

using namespace sjacert;

namespace {

Configuration bantam_without_gust() {
  Configuration c = load_preset_configuration("bantam");
  c.scenario.gust.enabled = false;
  return c;
}

int all_threads() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

/// The k_s-independent certificate (S·T, ζ, guard bound, V(0), radius) and both tests at one k_s.
void BM_CertifiedRadiusPoint(benchmark::State& state) {
  const Configuration c = bantam_without_gust();
  const Scenario& s = c.scenario;
  const AttractionRegionAnalyzer analyzer(s);
  const Eigen::VectorXd beta = Eigen::VectorXd::Constant(s.n(), 1.1 * analyzer.certificate(s.theta_hat).beta_required);
  const Eigen::VectorXd k_s = 1e5 * s.gains.k_s;
  for (auto _ : state) {
    const RegionPoint p = analyzer.prepare(s.theta_hat, beta);
    const CertifiedSet paper = analyzer.certified_set(p, k_s, LyapunovTest::Paper);
    const CertifiedSet W = analyzer.certified_set(p, k_s, LyapunovTest::W);
    benchmark::DoNotOptimize(paper.radius + W.radius);
  }
}
BENCHMARK(BM_CertifiedRadiusPoint)->Unit(benchmark::kMicrosecond);

/// The basin with 16 directions at the configured k_s (c = 1), all cores: batched:0 runs one
/// simulate() per run (the reference path), batched:1 advances the 16 searches together on the
/// batched kernel (the default).  Same results (tests/analysis/test_basin.cpp).
void BM_Basin16Directions(benchmark::State& state) {
  const Configuration c = bantam_without_gust();
  Scenario s = c.scenario;
  const AttractionRegionAnalyzer analyzer(s);
  s.gains.beta.setConstant(1.1 * analyzer.certificate(s.theta_hat).beta_required);
  BasinOptions o = basin_options(c.run);
  o.directions = 16;
  o.threads = all_threads();
  o.batched = state.range(0) != 0;
  std::int64_t simulations = 0, case_steps = 0;
  for (auto _ : state) {
    const BasinResult r = simulated_basin(s, s.theta_hat, o);
    simulations = r.simulations;
    // Runs × RK4 steps per run (every run at the chosen step unless a confirmation halved it).
    case_steps = 0;
    for (const BasinDirection& d : r.directions) case_steps += d.simulations * run_steps(o.simulation, d.step);
    benchmark::DoNotOptimize(r.min_radius);
  }
  state.counters["simulations"] = static_cast<double>(simulations);
  // Wall time per run and RK4 step (both cores).
  state.counters["case_step"] = benchmark::Counter(static_cast<double>(case_steps),
                                                   benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}
BENCHMARK(BM_Basin16Directions)->ArgName("batched")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The default sweep: 13 scales 1..1e6, box analysis, 16 directions at the analysis point and at
/// the box's worst point, the guard-clip searches, all cores.  batched:0 runs one simulate() per
/// run (the reference path, and the sweep as it ran before the exponential integrator had a
/// batched kernel); batched:1 advances every search on the batched kernel, RK4 and ETD2RK alike.
/// Same results (tests/analysis/test_basin.cpp).
void BM_RegionSweep13Scales(benchmark::State& state) {
  const Configuration c = bantam_without_gust();
  RegionSweepOptions o = region_sweep_options(c.run);
  o.beta_margin = 1.1;
  o.threads = all_threads();
  o.batched = state.range(0) != 0;
  for (auto _ : state) {
    const RegionSweepResult r = sweep_region(c.scenario, o);
    benchmark::DoNotOptimize(r.best_basin_min);
  }
}
BENCHMARK(BM_RegionSweep13Scales)->ArgName("batched")->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

/// `sjacert region` on the embedded default (bantam, gust on, the paper's β): 13 scales, the six
/// above c = 1000 with the exponential integrator.
void BM_RegionSweepDefault(benchmark::State& state) {
  const Configuration c = load_preset_configuration("bantam");
  RegionSweepOptions o = region_sweep_options(c.run);
  o.threads = all_threads();
  o.batched = state.range(0) != 0;
  for (auto _ : state) {
    const RegionSweepResult r = sweep_region(c.scenario, o);
    benchmark::DoNotOptimize(r.best_basin_min);
  }
}
BENCHMARK(BM_RegionSweepDefault)->ArgName("batched")->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
