// Cost of the certification pieces for bantam: the point analysis without ζ (what the box
// analysis calls millions of times), β_required at a point from precomputed samples, the
// per-scenario ζ sampling, and the full certification of one point.
#include <benchmark/benchmark.h>

#include <random>

#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/zeta.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "model/scenario_io.hpp"

using namespace sjacert;

namespace {

std::vector<Eigen::VectorXd> random_lambdas(const Scenario& s, double deviation, int count) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> d(1.0 - deviation, 1.0 + deviation);
  std::vector<Eigen::VectorXd> v;
  for (int k = 0; k < count; ++k) v.push_back(Eigen::VectorXd::NullaryExpr(s.m(), [&] { return d(rng); }));
  return v;
}

/// X = Ω K, S·T, margins, ε at one point (no ζ).  Arg: relative deviation in percent.
void BM_PointAnalysisNoZeta(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  PointEvaluator ev(s);
  const auto lambdas = random_lambdas(s, state.range(0) / 100.0, 1024);
  std::size_t k = 0;
  for (auto _ : state) {
    const PointAnalysis& p = ev.evaluate(lambdas[k++ & 1023]);
    benchmark::DoNotOptimize(p.epsilon);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PointAnalysisNoZeta)->Arg(0)->Arg(10)->ArgName("dev_pct")->Unit(benchmark::kNanosecond);

/// β_required at a point from the precomputed N_d samples (O(#samples)).
void BM_BetaRequiredAtPoint(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  const ZetaBlocks samples(sample_disturbances(s));
  PointEvaluator ev(s);
  const auto lambdas = random_lambdas(s, 0.05, 64);
  std::size_t k = 0;
  for (auto _ : state) {
    ev.evaluate(lambdas[k++ & 63]);
    benchmark::DoNotOptimize(ev.beta_required(samples));
  }
  state.counters["samples"] = static_cast<double>(samples.samples());
}
BENCHMARK(BM_BetaRequiredAtPoint)->Unit(benchmark::kMicrosecond);

/// The per-scenario ζ sampling (gust on).
void BM_ZetaSampling(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  for (auto _ : state) {
    DisturbanceSamples samples = sample_disturbances(s);
    benchmark::DoNotOptimize(samples.horizon);
  }
}
BENCHMARK(BM_ZetaSampling)->Unit(benchmark::kMillisecond);

/// One full certification with a prebuilt Certifier (ζ reused; includes the k_s scalings).
void BM_CertifyPoint(benchmark::State& state) {
  const Scenario s = load_preset("bantam");
  const Certifier c(s);
  const SjaParameters theta = nominal_point(s);
  for (auto _ : state) {
    CertificationResult r = c.analyze(theta);
    benchmark::DoNotOptimize(r.certified());
  }
}
BENCHMARK(BM_CertifyPoint)->Unit(benchmark::kMillisecond);

}  // namespace
