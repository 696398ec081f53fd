// Run under `mpirun -np 3`: rank 1 fails while computing its slice; every rank must receive a
// RankFailure naming rank 1 with its message (kind BadInput for an InputError, Internal
// otherwise), and a computation without failure must give every rank every slice in rank
// order.  Exit 0 when all of that holds on this rank.
#include <cstdio>
#include <stdexcept>
#include <string>

#include "analysis/simulation/distributed_items.hpp"
#include "model/input_error.hpp"
#include "solvers/distributed.hpp"

int main(int argc, char** argv) {
  sjacert::ProcessGroupSession session(&argc, &argv);
  const int rank = sjacert::process_rank();
  int failures = 0;
  auto check = [&](bool ok, const char* what) {
    if (!ok) {
      std::fprintf(stderr, "rank %d: %s\n", rank, what);
      ++failures;
    }
  };
  check(sjacert::process_count() == 3, "expected 3 processes");

  // Items 0..9 over 3 ranks: slices 0..3, 4..6, 7..9; every rank gets all of them.
  const auto slices = sjacert::compute_across_processes(10, [](std::int64_t first, std::int64_t count) {
    std::string s;
    for (std::int64_t i = first; i < first + count; ++i) s += static_cast<char>('a' + i);
    return s;
  });
  std::string joined;
  for (const std::string& s : slices) joined += s;
  check(slices.size() == 3 && joined == "abcdefghij" && slices[0] == "abcd", "slices not in rank order");

  for (const bool input : {true, false}) {
    try {
      sjacert::compute_across_processes(10, [&](std::int64_t, std::int64_t) -> std::string {
        if (rank != 1) return "ok";
        if (input) throw sjacert::InputError("key", "bad value");
        throw std::runtime_error("broken");
      });
      check(false, "no exception reached this rank");
    } catch (const sjacert::RankFailure& e) {
      check(e.rank() == 1, "the failure does not name rank 1");
      check(e.kind() == (input ? sjacert::RankFailureKind::BadInput : sjacert::RankFailureKind::Internal),
            "wrong failure kind");
      check(std::string(e.what()).find(input ? "key: bad value" : "broken") != std::string::npos,
            "the message of rank 1 is lost");
    }
  }
  return failures == 0 ? 0 : 1;
}
