#pragma once
/// Items of one computation shared by the processes of an MPI run (solvers/distributed.hpp).
///
/// Items [0, n) are split into contiguous slices in rank order; each process computes its
/// slice and encodes it (solvers/byte_codec.hpp); every process receives every slice, so it
/// holds the whole result and goes on exactly as a lone process would.  Alone, the one slice
/// is [0, n) and nothing is exchanged.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sjacert {

/// The worker threads one process should use for a request of `requested` (0 = every
/// hardware thread): when the machine's cores are shared by several ranks, its share.
int threads_per_process(int requested);

/// Calls compute(first, count) for this process's slice and returns the encoded slices of all
/// processes in rank order (their concatenation is items 0..n−1).  An exception on any rank
/// is rethrown on every rank as RankFailure naming it (kind BadInput for an InputError).
/// Collective (solvers/distributed.hpp): call it from the main thread, the same calls in the
/// same order on every rank; `compute` may use parallel_for but must not call it again.
std::vector<std::string> compute_across_processes(
    std::int64_t n, const std::function<std::string(std::int64_t first, std::int64_t count)>& compute);

}  // namespace sjacert
