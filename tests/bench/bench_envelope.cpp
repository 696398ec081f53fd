// Cost of the uncertainty envelope for bantam: p* by the rigorous method (one core), the
// verified worst ε over the preset box, one interval LDU enclosure, and the envelope sweep with
// 10⁵ samples per level (all cores).
#include <benchmark/benchmark.h>

#include <string>

#include "analysis/box/envelope.hpp"
#include "model/allocation.hpp"
#include "model/scenario_io.hpp"
#include "solvers/interval_ldu.hpp"

using namespace sjacert;

namespace {

/// p* (minors and ε) by bisection with the rigorous branch and bound; one thread.
void BM_PStarRigorousBantam(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  const EnvelopeAnalyzer an(s);
  double p = 0.0;
  long boxes = 0;
  for (auto _ : state) {
    const PStarResult r = an.p_star(BoxCondition::Dominance);
    benchmark::DoNotOptimize(r.boxes);
    p = r.p_star;
    boxes = r.boxes;
  }
  state.SetLabel("p*=" + std::to_string(p) + " boxes=" + std::to_string(boxes));
}
BENCHMARK(BM_PStarRigorousBantam)->Unit(benchmark::kMillisecond);

/// The three methods over the preset box (corners, NLopt, verified; with β).
void BM_BoxAnalysisBantam(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  const EnvelopeAnalyzer an(s);
  for (auto _ : state) benchmark::DoNotOptimize(an.analyze(scenario_box(s)));
}
BENCHMARK(BM_BoxAnalysisBantam)->Unit(benchmark::kMillisecond);

/// One centred-form interval enclosure of D, T, margins and S⁻¹ over a box.
void BM_IntervalLduEnclosure(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  IntervalLdu ldu(s.B, allocation_matrix(s));
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(s.m(), 0.95), hi = Eigen::VectorXd::Constant(s.m(), 1.05);
  for (auto _ : state) benchmark::DoNotOptimize(ldu.enclose(lo.data(), hi.data(), SInverse::Enclose).epsilon.lo);
}
BENCHMARK(BM_IntervalLduEnclosure)->Unit(benchmark::kMicrosecond);

/// The sweep: 13 levels × 10⁵ uniform samples (minors, ε, β_required each), every core; the
/// verified per-level worst cases and p*, p*_β included when Arg(0) = 1.
void BM_EnvelopeSweepBantam(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  const EnvelopeAnalyzer an(s);
  EnvelopeOptions o;
  o.samples = 100'000;
  o.verified = state.range(0) == 1;
  for (auto _ : state) benchmark::DoNotOptimize(an.sweep(o).levels.size());
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(o.samples) * (o.steps + 1), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_EnvelopeSweepBantam)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
