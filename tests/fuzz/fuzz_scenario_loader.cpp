// libFuzzer target for the scenario loader (see tests/fuzz/harness.hpp).
#include "fuzz/harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sjacert::fuzz::scenario_loader_one(data, size);
}
