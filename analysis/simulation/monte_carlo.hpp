#pragma once
/// Monte Carlo over the uncertain SJA parameters (the paper's 20-case study, section 4).
///
/// Case k draws, per array i, θ1_i* = θ̂1_i·r1_i and θ2_i* = θ̂2_i·r2_i with each ratio r
/// uniform on its relative bounds [1 − minus_i, 1 + plus_i] (the box of the scenario, or the
/// one given), from RandomStream(seed, k) alone: results are bit-identical for any thread count
/// and scheduling, and any case can be replayed alone (draw_case).  The same holds for any
/// split of the study: a slice of it (CaseRange, a shard) or its distribution over the ranks
/// of an MPI run gives every case the numbers the whole run gives it.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/simulation/failure_probability.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/configuration.hpp"
#include "model/scenario.hpp"
#include "solvers/byte_codec.hpp"

namespace sjacert {

/// The parameter box a study draws from.
struct DeviationBox {
  RelativeBounds theta1, theta2;
};

/// The box of a scenario's [uncertainty] section.
DeviationBox scenario_deviation_box(const Scenario& scenario);

/// Cases [first, first + count) of a study.
struct CaseRange {
  std::int64_t first = 0;
  std::int64_t count = 0;
};

/// Shard `shard` of `shards` of a study of `cases` cases: contiguous, in shard order, sizes
/// differing by at most one (0 ≤ shard < shards).
CaseRange shard_cases(std::int64_t cases, std::int64_t shard, std::int64_t shards);

/// Where the cases of one run are computed.
enum class CaseDistribution {
  AcrossProcesses,  ///< shared by the ranks of an MPI run (solvers/distributed.hpp); alone: here
  ThisProcess,      ///< all here, even under MPI (a computation that is itself distributed)
};
inline constexpr std::array<std::pair<CaseDistribution, std::string_view>, 2> kCaseDistributionNames{
    {{CaseDistribution::AcrossProcesses, "across_processes"}, {CaseDistribution::ThisProcess, "this_process"}}};
constexpr const auto& enum_names(CaseDistribution) { return kCaseDistributionNames; }

struct MonteCarloCase;

struct MonteCarloOptions {
  MonteCarloSettings settings;        ///< cases, seed, convergence criterion
  SimulationSettings simulation;      ///< how each case is integrated
  std::optional<DeviationBox> box;    ///< nullopt: the scenario's uncertainty box
  /// Only these cases of the study of settings.cases (a shard); nullopt: every case.
  std::optional<CaseRange> range;
  CaseDistribution distribution = CaseDistribution::AcrossProcesses;
  /// 0: every hardware thread, shared by the ranks of an MPI run on the same machine
  int threads = 0;
  SeriesRecording recording = SeriesRecording::Off;  ///< keep each case's time series (figures, CSV)
  /// With recording == Record, where the series go instead of the result.  Set: the study runs
  /// in consecutive slices of at most stream_chunk_cases() cases (each slice over every thread
  /// and rank), the cases of each slice are handed to the sink with their time series, in case
  /// order, on the calling thread (every rank of an MPI run), and the result keeps the summaries only.
  /// The series in memory are then those of one slice, whatever the number of cases; the
  /// numbers are the same bits as without a sink.  Empty: every case keeps its series.
  std::function<void(std::span<const MonteCarloCase>)> series_sink;
  /// The cases of a slice, streamed or without series (0: stream_chunk_cases(), from the bytes of
  /// a case's series, or kSummarySliceCases).
  std::int64_t slice_cases = 0;
  /// Called after each finished case with (finished, total); from any worker, never concurrently.
  std::function<void(std::int64_t, std::int64_t)> progress;

  /// Throws InputError naming the field for the first violated constraint.
  void validate(const Scenario& scenario) const;
};

/// The recorded series a streamed study keeps at a time: 32 MiB of them.
inline constexpr double kStreamSliceBytes = 32.0 * 1024.0 * 1024.0;

/// A study without recorded series runs in slices of this many cases (the kernel's work space of
/// one slice is held at a time, beside the summaries).
inline constexpr std::int64_t kSummarySliceCases = 65536;

/// The bytes of one case's recorded time series (t, x, x_m, e, f, u_d, u, v, the clip flags).
double case_series_bytes(const Scenario& scenario, const SimulationSettings& simulation);

/// The cases of one slice of a streamed study (MonteCarloOptions::series_sink): as many as fit
/// in kStreamSliceBytes of series, at least 64.
std::int64_t stream_chunk_cases(const Scenario& scenario, const SimulationSettings& simulation);

/// Options of the run settings of a configuration.
MonteCarloOptions monte_carlo_options(const RunSettings& run);

/// The true parameters of case `index` (the same draw the Monte Carlo makes).
SjaParameters draw_case(const Scenario& scenario, const DeviationBox& box, std::uint64_t seed,
                        std::uint64_t index);

struct MonteCarloCase {
  std::int64_t index = 0;
  SimulationResult simulation;
  Eigen::VectorXd theta1_ratio;  ///< θ1*/θ̂1 per array
  Eigen::VectorXd theta2_ratio;  ///< θ2*/θ̂2 per array
  double max_relative_deviation = 0.0;  ///< max over arrays of |θ*/θ̂ − 1|
  bool converged = false;  ///< converged(simulation, criterion): never at an unstable step
};

struct MonteCarloResult {
  std::vector<MonteCarloCase> cases;  ///< in index order
  std::int64_t converged = 0;
  std::int64_t diverged = 0;  ///< simulations stopped by the divergence test
  /// Cases run with an RK4 step outside the stability region of their loop
  /// (SimulationResult::step_stability): none of them counts as converged.
  std::int64_t unstable_step = 0;
  std::int64_t total = 0;     ///< the cases held here (the study's, unless a range was asked for)
  std::int64_t study_cases = 0;  ///< the cases of the whole study (settings.cases)
  std::int64_t worst_index = -1;  ///< the case with the largest tail error
  std::uint64_t seed = 0;
  int threads_used = 0;  ///< per process
  int processes = 1;     ///< the ranks that computed the cases
  DeviationBox box;
  ConvergenceCriterion criterion;
  SimulationSettings simulation;  ///< how every case was integrated

  /// The Clopper–Pearson bound on the failure probability from this study's unconverged cases
  /// (analysis/simulation/failure_probability.hpp; sampled): what `montecarlo`, `merge` and the
  /// review report.
  FailureProbability failure_probability(const FailureProbabilityOptions& options = {}) const;
};

/// What is wrong with `c` as a case of `study` (its seed, box, criterion and integration), or
/// nullopt: sizes and finite numbers, θ*/θ̂ inside the study's box and equal to the draw of
/// (seed, index) bit for bit (draw_case), max_relative_deviation recomputed from the ratios,
/// nonnegative errors, times and step counts, an error that is finite when the run completed,
/// no time series (stored cases are summaries), and the verdict recomputed by converged() (analysis/simulation/simulation.hpp).
/// How a reader of stored cases (a shard file) checks each one: a case that passes is one the
/// study could have produced, though only a rerun shows it did.
std::optional<std::string> case_inconsistency(const Scenario& scenario, const MonteCarloResult& study,
                                              const MonteCarloCase& c);

/// Runs the study (or options.range of it) in parallel, over the ranks of an MPI run too:
/// every rank returns the whole result.  Throws InputError for invalid options; a failure on
/// any rank is rethrown on every rank as a RankFailure naming the rank.  Under MPI it is
/// collective (analysis/simulation/distributed_items.hpp): call it from the main thread only.
MonteCarloResult run_monte_carlo(const Scenario& scenario, const MonteCarloOptions& options);

/// Recounts converged, diverged, unstable_step, total and the worst case from result.cases (in index order;
/// the first of equal tail errors is the worst): how the result of merged slices is completed.
void tally_cases(MonteCarloResult& result);

/// A simulation's status, message and summary bit for bit (not θ, settings or series).
void put_simulation_outcome(ByteWriter& writer, const SimulationResult& result);
/// Reads what put_simulation_outcome wrote into `result`.  Throws ByteCodecError.
void get_simulation_outcome(ByteReader& reader, SimulationResult& result);

/// The cases bit for bit (solvers/byte_codec.hpp), for exchange between ranks and shard files.
std::string encode_cases(const std::vector<MonteCarloCase>& cases);
/// The inverse of encode_cases; each case's simulation settings become `settings` (one study
/// integrates every case alike).  Throws ByteCodecError on malformed bytes.
std::vector<MonteCarloCase> decode_cases(std::string_view bytes, const SimulationSettings& settings);

/// Everything about a study but its cases (seed, box, criterion, integration), bit for bit.
std::string encode_study(const MonteCarloResult& result);
/// A result with no cases from encode_study's bytes.  Throws ByteCodecError on malformed bytes.
MonteCarloResult decode_study(std::string_view bytes);

/// What a study will cost, known before it runs: the integration steps over all cases (fixed
/// steps for RK4; the initial-step count, a nominal figure, for DP5(4)), the bytes of the
/// recorded time series that are kept in memory (0 unless options.recording == Record; one
/// slice of them with a series_sink) and
/// the bytes of the case summaries at their peak (the result, with the drawn parameters and
/// the kernel's results while it is assembled).
struct MonteCarloWork {
  double case_steps = 0.0;
  double series_bytes = 0.0;
  double result_bytes = 0.0;
};
MonteCarloWork estimate_work(const Scenario& scenario, const MonteCarloOptions& options);

}  // namespace sjacert
