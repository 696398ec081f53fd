// libFuzzer target for the CSV readers: bench data and flight logs (see tests/fuzz/harness.hpp).
#include "fuzz/harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sjacert::fuzz::csv_readers_one(data, size);
}
