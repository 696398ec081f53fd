#include "solvers/distributed.hpp"

#include <algorithm>
#include <cassert>
#include <cstdlib>
#include <limits>

#ifdef SJACERT_HAVE_MPI
#include <mpi.h>
#endif

namespace sjacert {

namespace {

struct GroupState {
  bool mpi = false;
  int rank = 0;
  int size = 1;
  int local = 1;
};
GroupState group;

#ifdef SJACERT_HAVE_MPI
/// Set by Open MPI's mpirun, by PMIx (Open MPI, Slurm) and by PMI (MPICH, Slurm's srun).
bool started_by_launcher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(name)) return true;
  return false;
}

/// MPI counts are int: move large buffers in pieces of at most 1 GiB.
constexpr std::size_t kPiece = std::size_t{1} << 30;

void broadcast(std::string& bytes, int root) {
  unsigned long long size = bytes.size();
  MPI_Bcast(&size, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
  bytes.resize(static_cast<std::size_t>(size));
  for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
    const int n = static_cast<int>(std::min(kPiece, bytes.size() - at));
    MPI_Bcast(bytes.data() + at, n, MPI_BYTE, root, MPI_COMM_WORLD);
  }
}
#endif

}  // namespace

ProcessGroupSession::ProcessGroupSession([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv) {
#ifdef SJACERT_HAVE_MPI
  if (!started_by_launcher()) return;
  // Worker threads (parallel_for) never call MPI; the main thread alone does: FUNNELED.
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  group.mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &group.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &group.size);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &group.local);
  MPI_Comm_free(&node);
#endif
}

ProcessGroupSession::~ProcessGroupSession() {
#ifdef SJACERT_HAVE_MPI
  if (group.mpi) MPI_Finalize();
  group = GroupState{};
#endif
}

bool distributed_build() {
#ifdef SJACERT_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void abort_process_group([[maybe_unused]] int code) {
#ifdef SJACERT_HAVE_MPI
  if (group.mpi && group.size > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
}

int process_rank() { return group.rank; }
int process_count() { return group.size; }
int processes_on_this_node() { return group.local; }

std::pair<std::int64_t, std::int64_t> rank_slice(std::int64_t n, int rank, int ranks) {
  assert(n >= 0 && ranks > 0 && rank >= 0 && rank < ranks);
  const std::int64_t base = n / ranks, extra = n % ranks;
  const std::int64_t first = rank * base + std::min<std::int64_t>(rank, extra);
  return {first, base + (rank < extra ? 1 : 0)};
}

std::vector<std::string> all_gather(const std::string& mine) {
  std::vector<std::string> all(static_cast<std::size_t>(group.size));
#ifdef SJACERT_HAVE_MPI
  if (group.mpi) {
    for (int r = 0; r < group.size; ++r) {
      std::string& bytes = all[static_cast<std::size_t>(r)];
      if (r == group.rank) bytes = mine;
      broadcast(bytes, r);
    }
    return all;
  }
#endif
  all[0] = mine;
  return all;
}

}  // namespace sjacert
