#pragma once
/// The one parallel loop of sjacert: an index range shared by a pool of threads.
///
/// Determinism is the caller's: `body(index, worker)` must write its result to a slot chosen
/// by `index` (never by arrival order), and draw random numbers from a stream chosen by the
/// index (solvers/random_stream.hpp).  Then results are identical for any thread count.
/// `worker` (0 ≤ worker < threads, the calling thread is worker 0) selects per-thread
/// workspaces.

#include <cstdint>
#include <functional>

namespace sjacert {

/// Threads to use for a request: `requested` when positive, else every hardware thread.
int resolve_threads(int requested);

struct ParallelForOptions {
  int threads = 0;  ///< 0: every hardware thread (resolve_threads)
  /// Called with (finished, count) after each index; from any worker, never concurrently.
  std::function<void(std::int64_t, std::int64_t)> progress;

  /// Throws std::invalid_argument naming the first field out of its range.
  void validate() const;
};

/// Calls body(index, worker) for every index in [0, count).  When a body throws, the
/// remaining indices are skipped and, once every worker has stopped, the exception of the
/// smallest failing index is rethrown in the caller (so which error is reported does not
/// depend on scheduling).  Returns the number of threads used.
int parallel_for(std::int64_t count, const std::function<void(std::int64_t index, int worker)>& body,
                 const ParallelForOptions& options = {});

}  // namespace sjacert
