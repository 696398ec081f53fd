#pragma once
/// Fixed-step simulation (RK4, or the exponential integrator ETD2RK of the high-gain loop) of many
/// cases of one scenario at once: one case per SIMD lane,
/// structure of arrays (analysis/simulation/batch_kernel_impl.hpp), groups of lanes spread over threads.
///
/// A case differs from the others only by its true SJA parameters θ1*, θ2* (a Monte Carlo
/// draw); everything else (plant, reference, gust, gains, allocation, initial state) is the
/// scenario's.  Each case's summary is the one simulate() reports with the same integrator and
/// the same horizon, step, divergence bound and tail fraction, to the bit: both paths perform the
/// same floating-point operations in the same order (u of (2) in the division-free form of
/// sja_deflection_through_inverse, no fused multiply-adds).  With `recording`, each case also
/// keeps the time series simulate() records (the same samples, the same bits).
///
/// Guarantees: a case's numbers depend on the case alone, not on the batch size, its position
/// in the batch, the thread count or the instruction set used (AVX-512, AVX2 or the baseline);
/// a batch of one (simulate_batched) reproduces any case of a larger batch.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "analysis/simulation/batch_closed_loop.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Instruction set of the batched kernel.  All give the same numbers; Auto picks the widest the
/// processor supports (8 lanes per register with AVX-512, 4 with AVX2, 2 otherwise).
enum class BatchKernel { Auto, Avx512, Avx2, Generic };
inline constexpr std::array<std::pair<BatchKernel, std::string_view>, 4> kBatchKernelNames{
    {{BatchKernel::Auto, "auto"},
     {BatchKernel::Avx512, "avx512"},
     {BatchKernel::Avx2, "avx2"},
     {BatchKernel::Generic, "generic"}}};
constexpr const auto& enum_names(BatchKernel) { return kBatchKernelNames; }

/// Whether this processor (and this build) can run `kernel` (Auto: always).
bool batch_kernel_supported(BatchKernel kernel);

/// The (n, m) the kernel is compiled for with fixed sizes (faster); every other size runs with
/// run-time sizes and the same numbers.
std::vector<std::pair<int, int>> batch_kernel_sizes();

struct BatchSimulationOptions {
  /// How every case is integrated: RK4 or exponential (the batched path's integrators) with its
  /// horizon, step (shortened, as in simulate(), so that a whole number of steps spans the
  /// horizon) and divergence bound, and with `recording` its record_interval.
  SimulationSettings simulation;
  /// Record: every case keeps its time series, as simulate() records it.
  SeriesRecording recording = SeriesRecording::Off;
  /// summary.tail_max_error is over t ≥ (1 − tail_fraction)·T.
  double tail_fraction = ConvergenceCriterion{}.tail_fraction;
  int threads = 0;  ///< 0: every hardware thread
  BatchKernel kernel = BatchKernel::Auto;
  /// false: the run-time-size code even for the sizes compiled with fixed sizes
  /// (batch_kernel_sizes()); the same numbers, slower (for tests and benchmarks).
  bool fixed_sizes = true;
  /// Called with (finished cases, total) after each group of lanes; from any worker, never
  /// concurrently.
  std::function<void(std::int64_t, std::int64_t)> progress;

  /// Throws InputError naming the field for the first violated constraint (the settings'
  /// own constraints, an integrator other than RK4 and exponential, a tail fraction outside (0, 1], negative
  /// threads, a kernel this processor or build cannot run).
  void validate() const;
};

struct BatchCaseResult {
  SimulationStatus status = SimulationStatus::Completed;
  SimulationSummary summary;  ///< as SimulationResult::summary
  TimeSeries series;          ///< as SimulationResult::series (empty without recording)
};

struct BatchSimulationResult {
  std::vector<BatchCaseResult> cases;  ///< in the order of the input cases
  int diverged = 0;
  BatchKernel kernel = BatchKernel::Auto;  ///< the instruction set used (never Auto)
  int threads_used = 0;
  std::string message;  ///< e.g. "20 cases, 0 diverged (RK4, 20000 steps of 0.001 s, avx512)"
};

/// The constant part of a batched run: the closed loop in the kernel's layout and δ(t), φ(t)
/// sampled on the step grid (6 doubles per step, built once; 20 s at 1 ms: 0.96 MB).  Build
/// it once and run() it on any number of case sets, from any number of threads.
class BatchSimulator {
 public:
  /// Throws InputError for invalid options (BatchSimulationOptions::validate).
  BatchSimulator(const Scenario& scenario, const BatchSimulationOptions& options);

  /// Simulates every case.  Throws InputError when a case's parameter vectors do not have
  /// one entry per SJA array.
  BatchSimulationResult run(std::span<const SjaParameters> cases) const;
  /// The same with case c starting at x(0) = initial_states[c] (one per case, n entries each)
  /// instead of the scenario's x0, the reference model and controller states as configured:
  /// each case's numbers are those of simulate() on the scenario with x0 replaced.  An empty
  /// span: the scenario's x0 for every case.  Throws InputError when the counts or sizes differ.
  BatchSimulationResult run(std::span<const SjaParameters> cases,
                            std::span<const Eigen::VectorXd> initial_states) const;

  ~BatchSimulator();
  BatchSimulator(BatchSimulator&&) noexcept;

  BatchKernel kernel() const { return kernel_; }
  std::int64_t steps() const { return steps_; }
  double step() const { return h_; }  ///< the step actually used, T/steps

 private:
  BatchClosedLoop loop_;
  BatchSimulationOptions options_;
  BatchKernel kernel_;
  std::int64_t steps_;
  double h_;
  std::vector<double> inputs_;  // δ, φ at t_k, t_k + h/2, t_k + h, for every step k
  double final_delta_ = 0.0, final_phi_ = 0.0;  // δ, φ at T, for the final sample of a series
  class PatternCache;
  std::unique_ptr<PatternCache> patterns_;  // ETD2RK's step matrices (null with RK4)
};

/// BatchSimulator(scenario, options).run(cases).
BatchSimulationResult simulate_batch(const Scenario& scenario, std::span<const SjaParameters> cases,
                                     const BatchSimulationOptions& options);

/// One case as a SimulationResult (status, simulate()'s message, theta, settings, summary, the
/// series when recorded (pass the result as an rvalue to move it), and `step_stability`, the
/// case's RunStepCheck).
SimulationResult to_simulation_result(BatchCaseResult result, const SjaParameters& theta,
                                      const SimulationSettings& settings, StepStability step_stability);

/// Replays one case through the batched kernel (a batch of one): the same numbers as that case
/// in any batch, e.g. case K of a Monte Carlo study for `simulate --case K`.
SimulationResult simulate_batched(const Scenario& scenario, const SjaParameters& theta,
                                  const BatchSimulationOptions& options);

/// Whether a run of `scenario` with `integrator` (resolved: never auto) goes through the batched
/// kernel: fixed-step RK4, or exponential up to 64 arrays, of the continuous controller.  The one
/// place this is decided (simulate_case, the Monte Carlo study, the region's basins and reference runs).
bool runs_on_batched_kernel(const Scenario& scenario, Integrator integrator);

/// One run as `sjacert simulate` makes it, the choice made here once: the integrator resolved
/// for the scenario (auto: RK4 where its step is stable over the theta1 box, else the
/// exponential integrator), and a fixed-step run of the continuous controller, with or
/// without its time series, through the batched kernel (a batch of one), so that a replayed
/// Monte Carlo case gives that case's numbers bit for bit; every other run through simulate().
SimulationResult simulate_case(const Scenario& scenario, const SjaParameters& theta, SimulationOptions options);

}  // namespace sjacert
