#pragma once
/// The processes of one run: a plain run is one process; under an MPI launcher (`mpirun -np R`)
/// the run is R processes (ranks) that execute the same program on the same input (SPMD).
///
/// sjacert distributes work by index, never by arrival: a study of N items gives rank r the
/// contiguous slice rank_slice(N, r, R), every rank computes its slice, and all_gather hands
/// every rank every slice in rank order.  Each rank then holds the whole, identical result and
/// makes the same decisions from it (an optimizer's next step, a bisection's next point), so
/// the ranks stay in lockstep and the result does not depend on R.  Rank 0 alone writes output.
///
/// MPI is initialized only when the process was started by an MPI launcher (its environment
/// says so); otherwise, or in a build without MPI, the run is one process and no MPI call is
/// made.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sjacert {

/// Starts the process group for the lifetime of the object (MPI_Init / MPI_Finalize under an
/// MPI launcher, nothing otherwise).  Create exactly one, first thing in main.
class ProcessGroupSession {
 public:
  ProcessGroupSession(int* argc, char*** argv);
  ~ProcessGroupSession();
  ProcessGroupSession(const ProcessGroupSession&) = delete;
  ProcessGroupSession& operator=(const ProcessGroupSession&) = delete;
};

/// Whether this build can run under MPI.
bool distributed_build();
/// This process's rank (0 when alone) and the number of processes (1 when alone).
int process_rank();
int process_count();
/// The processes of this run on this machine (1 when alone): the share of the cores one rank
/// should use is hardware threads / processes_on_this_node().
int processes_on_this_node();

/// [first, first + count) of items [0, n) for rank `rank` of `ranks`: contiguous, in rank
/// order, sizes differing by at most one.
std::pair<std::int64_t, std::int64_t> rank_slice(std::int64_t n, int rank, int ranks);

/// Every process passes its bytes; every process receives every process's bytes, in rank
/// order (itself included).  Collective: every process must call it, the same number of times,
/// from its main thread (never inside a parallel_for body: MPI runs FUNNELED).
std::vector<std::string> all_gather(const std::string& mine);

/// Ends every process of the run at once with `code` (MPI_Abort): for a failure that the other
/// ranks do not know of, which would leave them waiting in a collective.  Alone, it returns.
void abort_process_group(int code);

/// What stopped a rank: its input (the same on every rank) or something else.
enum class RankFailureKind { BadInput, Internal };

/// A failure on one rank of a distributed computation, known to every rank (each throws it).
class RankFailure : public std::runtime_error {
 public:
  RankFailure(int rank, RankFailureKind kind, const std::string& what)
      : std::runtime_error(what), rank_(rank), kind_(kind) {}
  int rank() const { return rank_; }
  RankFailureKind kind() const { return kind_; }

 private:
  int rank_;
  RankFailureKind kind_;
};

}  // namespace sjacert
