// One input of the CSV-reader fuzzer: any text must either parse or be rejected with
// InputError (never another exception, a crash or a hang); a table that parses is then read as
// bench data (6 arrays) and as a flight log (3 states, 6 arrays), each of which may again only
// be rejected with InputError, and bench data that loads must be written and read back to the
// same text.  Every rejection's message is one printable line, whole as a C string (a NUL or a
// control byte of the input never reaches it), and every value read is within the cap of 1e12.
#include "fuzz/harness.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "model/bench_data.hpp"
#include "model/csv_table.hpp"
#include "model/flight_log.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert::fuzz {

namespace {

/// Aborts unless the message is one printable line that a C string carries whole.
void check_message(const InputError& e) {
  const std::string what = e.what();
  for (const char c : what) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      std::fprintf(stderr, "a message contains the control byte 0x%02x: %s\n", byte, what.c_str());
      std::abort();
    }
  }
}

}  // namespace

int csv_readers_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  CsvTable table;
  try {
    table = parse_csv_table(text, "fuzz.csv");
  } catch (const InputError& e) {
    check_message(e);
    return 0;
  }
  if (table.values.size() > 0 && !(table.values.cwiseAbs().maxCoeff() <= kMaxInputMagnitude)) {
    std::fprintf(stderr, "a value beyond the cap %g was read\n", kMaxInputMagnitude);
    std::abort();
  }
  try {
    const FlightLog log = flight_log_from_table(table, 3, 6);
    if (!(log.v.minCoeff() >= 1.0 / kMaxInputMagnitude)) {
      std::fprintf(stderr, "a flight log with v below 1e-12 was read\n");
      std::abort();
    }
  } catch (const InputError& e) {
    check_message(e);
  }
  BenchData bench;
  try {
    bench = bench_data_from_table(table, 6);
  } catch (const InputError& e) {
    check_message(e);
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
