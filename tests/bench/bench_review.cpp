// Cost of the design review (`sjacert review`, the analysis without the report's rendering) on
// the embedded default, full and quick, all cores.
#include <benchmark/benchmark.h>

#include "analysis/review/review.hpp"
#include "model/scenario_io.hpp"

using namespace sjacert;

namespace {

void BM_Review(benchmark::State& state) {
  const Configuration c = load_preset_configuration("bantam");
  ReviewOptions o;
  o.depth = state.range(0) != 0 ? ReviewDepth::Full : ReviewDepth::Quick;
  double cpu_stages = 0.0;
  for (auto _ : state) {
    const ReviewResult r = run_review(c, o);
    cpu_stages = 0.0;
    for (const StageTiming& t : r.timings) cpu_stages += t.seconds;
    benchmark::DoNotOptimize(r.verdicts.size());
  }
  // The stages' own wall times added up (what they would take one after the other, roughly).
  state.counters["stages_s"] = cpu_stages;
}
BENCHMARK(BM_Review)->ArgName("full")->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
