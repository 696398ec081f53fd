// Cost of the uncertainty envelope for bantam: p* by the rigorous method (one core), the
// verified worst ε over the preset box, one interval LDU enclosure, and the envelope sweep with
// 10⁵ samples per level (all cores).
#include <benchmark/benchmark.h>

#include <string>

#include "analysis/box/certify_box.hpp"
#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "model/allocation.hpp"
#include "model/scenario_io.hpp"
#include "solvers/interval_ldu.hpp"
#include "support/scenarios.hpp"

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


// --- How the box certificate grows with the number of arrays (testing::shaped_loop(n, m)).

/// `sjacert certify` on the scenario's box: the analysis by three methods and the three p*.
void BM_CertifyShaped(benchmark::State& state) {
  const Scenario s = testing::shaped_loop(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    const BoxCertification r = certify(EnvelopeAnalyzer(s), {});
    benchmark::DoNotOptimize(r.p_star.p_star);
    state.counters["p_star"] = r.p_star.p_star;
    state.counters["boxes"] = static_cast<double>(r.p_star.boxes);
  }
}
BENCHMARK(BM_CertifyShaped)
    ->ArgsProduct({{3}, {6, 8, 10, 12, 16, 24}})
    ->ArgsProduct({{6}, {6, 8, 10, 12}})
    ->ArgNames({"n", "m"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

/// The rigorous vertex minimum of every leading minor (2^m vertices, m·2^m operations each).
void BM_MinorVertexMinimum(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const Scenario s = testing::shaped_loop(n, m);
  const Eigen::MatrixXd K = allocation_matrix(s);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(m, 0.7), hi = Eigen::VectorXd::Constant(m, 1.3);
  for (auto _ : state) benchmark::DoNotOptimize(leading_minor_box_minimum(s.B, K, lo, hi).minimum.front().lo);
}
BENCHMARK(BM_MinorVertexMinimum)
    ->ArgsProduct({{3, 6}, {10, 16, 20}})
    ->ArgNames({"n", "m"})
    ->Unit(benchmark::kMillisecond);

/// `sjacert design --orderings --no-validate`: n! orderings, a vertex bound each, a few proofs.
void BM_DesignOrderings(benchmark::State& state) {
  const Scenario s = testing::shaped_loop(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  DesignOptions o;
  o.allocation = false;
  o.validate = false;
  for (auto _ : state) {
    const DesignResult r = design(s, o);
    state.counters["proven"] = r.orderings_proven;
    state.counters["orderings"] = static_cast<double>(r.orderings.size());
  }
}
BENCHMARK(BM_DesignOrderings)
    ->Args({3, 6})
    ->Args({5, 6})
    ->Args({6, 6})
    ->ArgNames({"n", "m"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
