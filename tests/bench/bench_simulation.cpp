// Cost of the closed-loop simulation of bantam (RK4, the preset's 20 s horizon and 1 ms step):
// the scalar simulate(), the batched kernel (one case per SIMD lane), the 20-case study both
// ways, and the reference kernel (a bare fixed-size Eigen RK4 loop of the same equations, the
// yardstick of ../shared/bench/kernel.cpp) measured in the same run.
//
// `case_step` is the time per case and RK4 step (4 right-hand sides); per case = case_step ×
// 20000.  Single-threaded benchmarks count CPU time; the threaded ones real time.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "reports/simulation_figures.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/allocation.hpp"
#include "model/enum_names.hpp"
#include "model/configuration.hpp"
#include "model/scenario_io.hpp"
#include "solvers/parallel_for.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

const Configuration& bantam_configuration() {
  static const Configuration c = load_preset_configuration("bantam");
  return c;
}
const Scenario& bantam() { return bantam_configuration().scenario; }
const RunSettings& bantam_run() { return bantam_configuration().run; }

double steps_per_case() { return std::ceil(bantam_run().simulation.horizon / bantam_run().simulation.step - 1e-9); }

std::vector<SjaParameters> draws(int count) {
  std::vector<SjaParameters> cases;
  for (int k = 0; k < count; ++k)
    cases.push_back(draw_case(bantam(), scenario_deviation_box(bantam()), bantam_run().montecarlo.seed,
                              static_cast<std::uint64_t>(k)));
  return cases;
}

void count_case_steps(benchmark::State& state, int cases) {
  state.counters["case_step"] = benchmark::Counter(static_cast<double>(cases) * steps_per_case(),
                                                   benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}

BatchSimulationOptions batch_options() {
  BatchSimulationOptions o;
  o.simulation = bantam_run().simulation;
  o.tail_fraction = bantam_run().montecarlo.criterion.tail_fraction;
  return o;
}

// --- The reference kernel: ../shared/bench/kernel.cpp's loop, its matrices filled from the
// preset instead of typed in.  Fixed-size Eigen, RK4, std::sin and std::cos in every evaluation,
// the division form of (5) and (2).
using M3 = Eigen::Matrix3d;
using V3 = Eigen::Vector3d;
using V6 = Eigen::Matrix<double, 6, 1>;
using M36 = Eigen::Matrix<double, 3, 6>;
using M63 = Eigen::Matrix<double, 6, 3>;
using S12 = Eigen::Matrix<double, 12, 1>;

struct ReferenceKernel {
  M3 A, Am;
  M36 B;
  M63 K;
  V3 Bm, ks, beta, g, x0, xm0;
  V6 th1n, th2n;
  double gam, epsat, Uds, H, V0, tg, T, dt, deviation;

  ReferenceKernel(const Scenario& s, const RunSettings& run)
      : A(s.A), Am(s.reference.A_m), B(s.B), K(allocation_matrix(s)), Bm(s.reference.B_m), ks(s.gains.k_s),
        beta(s.gains.beta), g(s.gust.direction), x0(s.x0), xm0(s.xm0), th1n(s.theta_hat.theta1),
        th2n(s.theta_hat.theta2), gam(s.gains.gamma), epsat(s.controller.epsilon_sat), Uds(s.gust.U_ds),
        H(s.gust.H), V0(s.gust.V0), tg(s.gust.onset), T(run.simulation.horizon), dt(run.simulation.step),
        deviation(s.uncertainty.theta1.max_deviation()) {}

  /// One case; returns ‖e(T)‖.
  double simulate(const V6& th1, const V6& th2) const {
    S12 st;
    st << x0, xm0, V3::Zero(), V3::Zero();
    const V3 e0 = x0 - xm0;
    auto rhs = [&](double t, const S12& y) {
      V3 x = y.segment<3>(0), xm = y.segment<3>(3), ie = y.segment<3>(6), mu1 = y.segment<3>(9);
      V3 e = x - xm;
      V3 mu0 = -((ks.array() + 1.0) * (e - e0 + gam * ie).array()).matrix();
      V6 ud = (K * (mu0 - mu1)).cwiseMin(th2n - V6::Constant(epsat));
      V6 v = th1n.cwiseQuotient(th2n - ud);
      V6 u = th2 - th1.cwiseQuotient(v);
      double sg = V0 * (t - tg);
      V3 f = V3::Zero();
      if (sg >= 0 && sg <= 2 * H) f = g / V0 * (Uds / 2) * (1 - std::cos(std::numbers::pi * sg / H));
      S12 d;
      d.segment<3>(0) = A * x + B * u + f;
      d.segment<3>(3) = Am * xm + Bm * std::sin(t);
      d.segment<3>(6) = e;
      d.segment<3>(9) = (beta.array() * e.array().sign()).matrix();
      return d;
    };
    const int n = int(T / dt + 0.5);
    for (int k = 0; k < n; ++k) {
      double t = k * dt;
      S12 k1 = rhs(t, st), k2 = rhs(t + dt / 2, st + dt / 2 * k1), k3 = rhs(t + dt / 2, st + dt / 2 * k2),
          k4 = rhs(t + dt, st + dt * k3);
      st += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return (st.segment<3>(0) - st.segment<3>(3)).norm();
  }
};

void BM_ReferenceKernel(benchmark::State& state) {
  const ReferenceKernel ref(bantam(), bantam_run());
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-ref.deviation, ref.deviation);
  for (auto _ : state) {
    V6 th1, th2;
    for (int i = 0; i < 6; ++i) {
      th1[i] = ref.th1n[i] * (1 + U(rng));
      th2[i] = ref.th2n[i] * (1 + U(rng));
    }
    benchmark::DoNotOptimize(ref.simulate(th1, th2));
  }
  count_case_steps(state, 1);
}
BENCHMARK(BM_ReferenceKernel)->Unit(benchmark::kMillisecond);

// --- sjacert, scalar: simulate() for one case, with and without the time series.
void BM_ScalarOneCase(benchmark::State& state) {
  const SjaParameters theta = draws(1).front();
  SimulationOptions o;
  o.settings = bantam_run().simulation;
  o.tail_fraction = bantam_run().montecarlo.criterion.tail_fraction;
  o.recording = state.range(0) != 0 ? SeriesRecording::Record : SeriesRecording::Off;
  for (auto _ : state) {
    SimulationResult r = simulate(bantam(), theta, o);
    benchmark::DoNotOptimize(r.summary.final_error);
  }
  count_case_steps(state, 1);
}
BENCHMARK(BM_ScalarOneCase)->Arg(0)->Arg(1)->ArgName("record")->Unit(benchmark::kMillisecond);

// --- sjacert, batched: one case replayed alone (simulate_batched: the simulator, its input
// table and a group of lanes for one case), and a batch of `cases` on one thread with the
// simulator built once (the kernel alone), for each instruction set.
void BM_BatchedOneCase(benchmark::State& state) {
  const SjaParameters theta = draws(1).front();
  for (auto _ : state) {
    SimulationResult r = simulate_batched(bantam(), theta, batch_options());
    benchmark::DoNotOptimize(r.summary.final_error);
  }
  count_case_steps(state, 1);
}
BENCHMARK(BM_BatchedOneCase)->Unit(benchmark::kMillisecond);

void BM_BatchedKernel(benchmark::State& state) {
  const auto kernel = static_cast<BatchKernel>(state.range(0));
  const int cases = static_cast<int>(state.range(1));
  if (!batch_kernel_supported(kernel)) {
    state.SkipWithError("instruction set not supported here");
    return;
  }
  BatchSimulationOptions o = batch_options();
  o.kernel = kernel;
  o.threads = 1;
  const BatchSimulator sim(bantam(), o);
  const std::vector<SjaParameters> thetas = draws(cases);
  for (auto _ : state) {
    BatchSimulationResult r = sim.run(thetas);
    benchmark::DoNotOptimize(r.cases.front().summary.final_error);
  }
  state.SetLabel(std::string(to_string(kernel)));
  count_case_steps(state, cases);
}
BENCHMARK(BM_BatchedKernel)
    ->ArgsProduct({{static_cast<int>(BatchKernel::Avx512), static_cast<int>(BatchKernel::Avx2),
                    static_cast<int>(BatchKernel::Generic)},
                   {8, 64}})
    ->ArgNames({"kernel", "cases"})
    ->Unit(benchmark::kMillisecond);

// The exponential integrator (ETD2RK) on the batched kernel, one thread, the widest kernel, on the
// high-gain loop (bantam without the gust, k_s × 1e4, θ̂): the region's basin runs.  shared:1 —
// 8 lanes from small initial errors that never clip, so every lane has the same step matrices
// (one broadcast coefficient each); shared:0 — the initial errors of a basin bisection, where
// lanes clip at their own times and the products are formed per distinct set.
void BM_BatchedExponential(benchmark::State& state) {
  Scenario s = bantam();
  s.gust.enabled = false;
  s.gains.k_s *= 1e4;
  BatchSimulationOptions o = batch_options();
  o.simulation.integrator = Integrator::Exponential;
  o.threads = 1;
  const BatchSimulator sim(s, o);
  const std::vector<SjaParameters> thetas(8, s.theta_hat);
  std::vector<Eigen::VectorXd> x0;
  for (int c = 0; c < 8; ++c) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(3);
    e(c % 3) = (c % 2 == 0 ? 1.0 : -1.0) * (state.range(0) != 0 ? 1e-3 : 0.05 * (c + 1));
    x0.push_back(s.xm0 + e);
  }
  double clipped = 0.0;
  for (auto _ : state) {
    BatchSimulationResult r = sim.run(thetas, x0);
    clipped = 0.0;
    for (const BatchCaseResult& c : r.cases) clipped += c.summary.clipped_time > 0.0 ? 1.0 : 0.0;
    benchmark::DoNotOptimize(r.cases.front().summary.final_error);
  }
  state.counters["clipping_lanes"] = clipped;
  count_case_steps(state, 8);
}
BENCHMARK(BM_BatchedExponential)->ArgName("shared")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// The batched kernel at other shapes, one thread, the widest kernel: the fixed-size code
// (fixed:1) against the run-time-size code (fixed:0) for sizes of batch_kernel_sizes().
void BM_BatchedKernelShape(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const Scenario s = testing::shaped_loop(n, m);
  BatchSimulationOptions o = batch_options();
  o.threads = 1;
  o.fixed_sizes = state.range(2) != 0;
  const BatchSimulator sim(s, o);
  std::vector<SjaParameters> thetas;
  for (int k = 0; k < 64; ++k)
    thetas.push_back(draw_case(s, scenario_deviation_box(s), 1, static_cast<std::uint64_t>(k)));
  for (auto _ : state) {
    BatchSimulationResult r = sim.run(thetas);
    benchmark::DoNotOptimize(r.cases.front().summary.final_error);
  }
  state.SetLabel(std::string(to_string(sim.kernel())));
  count_case_steps(state, 64);
}
BENCHMARK(BM_BatchedKernelShape)
    ->ArgsProduct({{3}, {8, 12, 16}, {0, 1}})
    ->ArgsProduct({{6}, {6, 12}, {0, 1}})
    ->ArgNames({"n", "m", "fixed"})
    ->Unit(benchmark::kMillisecond);

// The input table alone (built by every BatchSimulator, once).
void BM_BatchedInputTable(benchmark::State& state) {
  BatchSimulationOptions o = batch_options();
  o.threads = 1;
  for (auto _ : state) {
    BatchSimulator sim(bantam(), o);
    benchmark::DoNotOptimize(sim.steps());
  }
}
BENCHMARK(BM_BatchedInputTable)->Unit(benchmark::kMillisecond);

// --- The 20-case study (the paper's Monte Carlo), scalar and batched, on 1 and every thread.
// Draws included.  Scalar: one simulate() per case, cases over threads; batched: simulate_batch.
int hardware_threads() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

void BM_Study20Scalar(benchmark::State& state) {
  SimulationOptions o;
  o.settings = bantam_run().simulation;
  o.tail_fraction = bantam_run().montecarlo.criterion.tail_fraction;
  o.recording = SeriesRecording::Off;
  for (auto _ : state) {
    std::vector<double> final_error(20);
    parallel_for(
        20,
        [&](std::int64_t k, int) {
          const SjaParameters theta = draw_case(bantam(), scenario_deviation_box(bantam()),
                                                bantam_run().montecarlo.seed, static_cast<std::uint64_t>(k));
          final_error[static_cast<std::size_t>(k)] = simulate(bantam(), theta, o).summary.final_error;
        },
        {.threads = static_cast<int>(state.range(0)), .progress = {}});
    benchmark::DoNotOptimize(final_error.data());
  }
}
BENCHMARK(BM_Study20Scalar)->Arg(1)->Arg(hardware_threads())->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Study20Batched(benchmark::State& state) {
  BatchSimulationOptions o = batch_options();
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    BatchSimulationResult r = simulate_batch(bantam(), draws(20), o);
    benchmark::DoNotOptimize(r.cases.front().summary.final_error);
  }
}
BENCHMARK(BM_Study20Batched)->Arg(1)->Arg(hardware_threads())->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

// --- run_monte_carlo as the montecarlo command runs it (no series), and a larger study where
// the 8-lane groups divide evenly among the threads.
void BM_MonteCarlo(benchmark::State& state) {
  MonteCarloOptions o = monte_carlo_options(bantam_run());
  o.settings.cases = state.range(0);
  o.threads = static_cast<int>(state.range(1));
  o.recording = SeriesRecording::Off;
  for (auto _ : state) {
    MonteCarloResult r = run_monte_carlo(bantam(), o);
    benchmark::DoNotOptimize(r.converged);
  }
}
BENCHMARK(BM_MonteCarlo)
    ->ArgsProduct({{20, 160}, {1, hardware_threads()}})
    ->ArgNames({"cases", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// --- montecarlo --out without the files: the study streamed slice by slice through the figures
// (analysis/simulation/monte_carlo.hpp series_sink, reports/simulation_figures.hpp), then the
// figures and the band table rendered.  Memory stays bounded (one slice of series, the quantile
// sample); the time grows with the cases.
void BM_MonteCarloOut(benchmark::State& state) {
  const Scenario s = bantam();
  MonteCarloOptions o = monte_carlo_options(bantam_run());
  o.settings.cases = state.range(0);
  o.recording = SeriesRecording::Record;
  for (auto _ : state) {
    MonteCarloFigureStream figures(s);
    o.series_sink = [&figures](std::span<const MonteCarloCase> slice) { figures.add(slice); };
    MonteCarloResult r = run_monte_carlo(s, o);
    const Figures svg = figures.figures(r.simulation.horizon);
    const std::string bands = figures.bands_csv();
    benchmark::DoNotOptimize(svg.size() + bands.size());
    state.counters["MB_held"] = figures.bytes() / 1e6;
  }
}
BENCHMARK(BM_MonteCarloOut)->Arg(10000)->ArgName("cases")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MonteCarloOut)->Arg(1000000)->ArgName("cases")->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

#if defined(__x86_64__)
/// The speed of the arithmetic on one core: independent 512-bit multiplies and adds (8 chains
/// of each, no fused multiply-add, as the batched kernel is compiled), counted per lane.  The
/// batched kernel performs about 740 such operations per case and RK4 step for n = 3, m = 6
/// (README, Speed), so `lane_op` × 740 is the floor of its case_step.
#if defined(__clang__)
#define SJACERT_NO_INTERPROCEDURAL_ANALYSIS [[gnu::noinline]]
#else
#define SJACERT_NO_INTERPROCEDURAL_ANALYSIS [[gnu::noipa]]
#endif
[[gnu::target("avx512f")]] SJACERT_NO_INTERPROCEDURAL_ANALYSIS double independent_adds_and_multiplies(std::int64_t rounds) {
  typedef double Pack __attribute__((vector_size(64)));
  Pack a[8], b[8];
  for (int i = 0; i < 8; ++i) {
    a[i] = Pack{} + (1.0 + i * 1e-9);
    b[i] = Pack{} + (1.0 - i * 1e-9);
  }
  const Pack factor = Pack{} + 0.9999999, increment = Pack{} + 1e-12;
  for (std::int64_t k = 0; k < rounds; ++k)
    for (int i = 0; i < 8; ++i) {
      a[i] = a[i] * factor;
      b[i] = b[i] + increment;
    }
  double sum = 0.0;
  for (int i = 0; i < 8; ++i)
    for (int l = 0; l < 8; ++l) sum += a[i][l] + b[i][l];
  return sum;
}

void BM_ArithmeticPeak(benchmark::State& state) {
  if (!__builtin_cpu_supports("avx512f")) {
    state.SkipWithError("no AVX-512 on this processor");
    return;
  }
  constexpr std::int64_t kRounds = 1 << 20;
  for (auto _ : state) benchmark::DoNotOptimize(independent_adds_and_multiplies(kRounds));
  state.counters["lane_op"] = benchmark::Counter(static_cast<double>(kRounds) * 16 * 8,
                                                 benchmark::Counter::kIsIterationInvariantRate |
                                                     benchmark::Counter::kInvert);
}
BENCHMARK(BM_ArithmeticPeak)->Unit(benchmark::kMillisecond);
#endif

BENCHMARK_MAIN();
