#pragma once
/// Work that is announced and bounded: before a command starts, its cost is estimated from the
/// counts it was given (cases, steps, samples, evaluations, scales, directions) and the sizes the
/// analysis reports; a run over kAnnounceSeconds or kAnnounceBytes is announced on stderr with
/// the option that reduces it, and one over the memory budget is refused (exit 2) before any
/// work.  Each command fills a WorkEstimate next to its wiring (cli/cmd_*.cpp); the figures
/// below are the only costs assumed.
///
/// The memory budget is SJACERT_MEMORY_BUDGET (bytes, or with a suffix K, M, G or T in powers
/// of 1000, e.g. 16G), kDefaultMemoryBudget when unset.

#include <string>
#include <string_view>

namespace sjacert::cli {

/// Announce a run estimated above 10 s of wall time or 1 GB of memory.
inline constexpr double kAnnounceSeconds = 10.0;
inline constexpr double kAnnounceBytes = 1e9;
/// Refuse a run estimated above this memory, unless SJACERT_MEMORY_BUDGET says otherwise.
inline constexpr double kDefaultMemoryBudget = 4e9;

/// Costs per unit on one core, measured on the development machine (README "Speed"; a faster
/// machine finishes sooner, the estimate is an order of magnitude):
/// one case and RK4 step of the batched kernel as montecarlo runs it (16.8 ns, rounded up);
inline constexpr double kCaseStepSeconds = 20e-9;
/// one envelope sample (leading minors, ε and β_required at a uniform point of the box);
inline constexpr double kEnvelopeSampleSeconds = 15e-6;
/// one objective evaluation of design's allocation search (a vertex p* estimate; serial);
inline constexpr double kDesignEvaluationSeconds = 4e-3;
/// the certificates of one region scale at one box sample (the (46) and W tests; 0.11 s per
/// scale on two cores with the 256 samples and vertices of bantam);
inline constexpr double kRegionBoxPointSeconds = 8e-4;
/// one line of a CSV file written at full precision (bench-data);
inline constexpr double kCsvLineSeconds = 1e-6;
/// runs of one basin direction search (README: 231 runs for 16 directions).
inline constexpr double kRunsPerBasinSearch = 15.0;
/// One bench sample line "j,v,u,w" at full precision.
inline constexpr double kCsvBytesPerBenchSample = 64.0;
/// Bytes of the batched kernel's input table per RK4 step (analysis/simulation/batch_simulation.hpp: six
/// doubles); region keeps one per scale for the analysis point and one for the worst box point,
/// and half-step ones for the confirmations (counted as half a table more each).
inline constexpr double kInputTableBytesPerStep = 48.0;

/// What a run will cost, and how to make it cheaper.
struct WorkEstimate {
  double seconds = 0.0;  ///< wall time on the run's cores
  double bytes = 0.0;    ///< memory the run keeps at its peak
  std::string what;      ///< the work in words, e.g. "10000000 cases x 20000 RK4 steps on 2 cores"
  std::string option;    ///< the option a refusal names, e.g. "--cases"
  std::string reduce;    ///< what reduces it, e.g. "fewer --cases, or shards (--shard K/S)"
};

/// The memory budget in bytes (SJACERT_MEMORY_BUDGET or the default); a value that is not a
/// positive size is bad input naming the variable.
double memory_budget();

/// The cores a run uses: `threads` per process (0: every hardware thread) times the processes.
double run_cores(int threads);

/// Refuses (InputError naming w.option) a run above the memory budget; announces on stderr
/// (rank 0) one above kAnnounceSeconds or kAnnounceBytes.  Call before any work is done.
void check_work(std::string_view command, const WorkEstimate& w);

}  // namespace sjacert::cli
