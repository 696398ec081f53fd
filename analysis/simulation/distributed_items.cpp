#include "analysis/simulation/distributed_items.hpp"

#include <algorithm>
#include <fmt/format.h>

#include "model/input_error.hpp"
#include "solvers/distributed.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {
/// Exchange tags: a rank's slice, or the failure that stopped it.
constexpr char kSliceTag = 'S', kInputErrorTag = 'I', kFailureTag = 'F';
}  // namespace

int threads_per_process(int requested) {
  if (requested > 0 || processes_on_this_node() <= 1) return requested;
  return std::max(1, resolve_threads(0) / processes_on_this_node());
}

std::vector<std::string> compute_across_processes(
    std::int64_t n, const std::function<std::string(std::int64_t, std::int64_t)>& compute) {
  const int ranks = process_count();
  if (ranks == 1) return {compute(0, n)};
  const auto [first, count] = rank_slice(n, process_rank(), ranks);
  std::string mine;
  try {
    mine = kSliceTag + compute(first, count);
  } catch (const InputError& e) {
    mine = kInputErrorTag + std::string(e.what());
  } catch (const std::exception& e) {
    mine = kFailureTag + std::string(e.what());
  }
  std::vector<std::string> all = all_gather(mine);
  for (int r = 0; r < ranks; ++r) {
    const std::string& bytes = all[static_cast<std::size_t>(r)];
    const std::string what = fmt::format("rank {} of {}: {}", r, ranks, bytes.empty() ? "no result" : bytes.substr(1));
    if (bytes.empty() || bytes[0] == kFailureTag) throw RankFailure(r, RankFailureKind::Internal, what);
    if (bytes[0] == kInputErrorTag) throw RankFailure(r, RankFailureKind::BadInput, what);
  }
  for (std::string& bytes : all) bytes.erase(0, 1);
  return all;
}

}  // namespace sjacert
