// One input of the CSV-reader fuzzer: any text must either parse or be rejected with
// InputError (never another exception, a crash or a hang); a table that parses is then read as
// bench data (6 arrays) and as a flight log (3 states, 6 arrays), each of which may again only
// be rejected with InputError, and bench data that loads must be written and read back to the
// same text.
#include "fuzz/harness.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "model/bench_data.hpp"
#include "model/csv_table.hpp"
#include "model/flight_log.hpp"
#include "model/input_error.hpp"

namespace sjacert::fuzz {

int csv_readers_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  CsvTable table;
  try {
    table = parse_csv_table(text, "fuzz.csv");
  } catch (const InputError&) {
    return 0;
  }
  try {
    (void)flight_log_from_table(table, 3, 6);
  } catch (const InputError&) {
  }
  BenchData bench;
  try {
    bench = bench_data_from_table(table, 6);
  } catch (const InputError&) {
    return 0;
  }
  const std::string once = bench_data_csv(bench);
  try {
    const std::string again = bench_data_csv(bench_data_from_table(parse_csv_table(once, "fuzz.csv"), 6));
    if (again != once) {
      std::fprintf(stderr, "writing the bench data twice gives different texts\n");
      std::abort();
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "the written bench data does not load again: %s\n", e.what());
    std::abort();
  }
  return 0;
}

}  // namespace sjacert::fuzz
